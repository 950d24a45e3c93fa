// loadGatewayParams against the strict config reader and the shipped P1 scenario.
#include "hil/config/config.hpp"
#include "hil/core/cluster.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/gateway.hpp"
#include "hil/gateway/modbus/params.hpp"
#include "hil/gateway/sim_backend.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using hil::config::Document;
using hil::gateway::GatewayParams;
using hil::gateway::GimbalMode;
using hil::gateway::loadGatewayParams;
using hil::gateway::OverLimitPolicy;

namespace {

constexpr double kDeg = hil::gateway::detail::kDeg;
// The run settings the loaders are given (read once from the run section elsewhere).
// A lockstep run at dt 0.01 s, its periods filled in as loadRunConfig does.
const hil::RunConfig kLockstep = [] {
  hil::RunConfig r;
  r.controller_period_s = r.gateway_period_s = r.dt_s;
  return r;
}();

// The gateway's own keys, as a minimal file would hold them.
const char* kMinimal = R"(
cluster:
  count: 4
  wheel_speed_rad_s: 1047.2
initial:
  gimbal_deg: [-70.0, 0.0, 75.0, 0.0]
  stepper_deg: 0.0
gateway:
  backend: sim
  watchdog_s: 0.1
  gimbal:
    rate_max_deg_s: 60.0
    accel_max_deg_s2: 100000.0
  stepper:
    step_angle_deg: 1.8
    microsteps: 256
    rate_max_deg_s: 60.0
    angle_limits_deg: [-180.0, 180.0]
)";

std::vector<std::string> keys(const Document& d) {
  std::vector<std::string> out;
  for (const auto& i : d.issues()) out.push_back(i.key);
  return out;
}

bool has_key(const Document& d, const std::string& key) {
  const auto k = keys(d);
  return std::find(k.begin(), k.end(), key) != k.end();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

}  // namespace

// The gateway reads `initial` through the core's declaration, the one the plant reads:
// the same document gives the same issues, word for word.
TEST(gatewayParamsLoad, InitialIsReadThroughTheCoresDeclaration) {
  const std::string bad = replaced(kMinimal, "[-70.0, 0.0, 75.0, 0.0]", "[-70.0, 0.0, 20000.0, 0.0]");
  const auto gw = Document::parse(bad, "bad.yaml");
  loadGatewayParams(gw.root(), kLockstep);
  const auto core = Document::parse(bad, "bad.yaml");
  hil::core::loadInitialActuators(core.root(), 4);
  std::vector<std::string> from_core, from_gateway;
  for (const auto& i : core.issues())
    if (i.key.rfind("initial", 0) == 0) from_core.push_back(i.str());  // (its other sections are unknown to it)
  for (const auto& i : gw.issues())
    if (i.key.rfind("initial", 0) == 0) from_gateway.push_back(i.str());
  ASSERT_EQ(from_core.size(), 1u) << ::testing::PrintToString(from_core);
  EXPECT_EQ(from_gateway, from_core);
  EXPECT_NE(from_core[0].find("initial.gimbal_deg"), std::string::npos) << from_core[0];
  // A good file gives the angles in radians, as the plant has them.
  const auto good = Document::parse(kMinimal, "min.yaml");
  const GatewayParams q = loadGatewayParams(good.root(), kLockstep);
  const auto same = Document::parse(kMinimal, "min.yaml");
  const auto init = hil::core::loadInitialActuators(same.root(), 4);
  EXPECT_TRUE(q.gimbal_angle_init.isApprox(init.gimbal_angle));
}

TEST(gatewayParamsLoad, ShippedScenario) {
  const auto doc = Document::load(std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), hil::loadRunConfig(doc.root()));
  // The plant's cluster keys and the other processes' sections are not the gateway's.
  for (const auto& i : doc.issues()) {
    const bool mine = i.key.rfind("gateway", 0) == 0 || i.key.rfind("initial", 0) == 0 ||
                      i.key == "cluster.count" || i.key == "cluster.wheel_speed_rad_s";
    EXPECT_FALSE(mine) << i.str();
  }
  EXPECT_EQ(p.count, 4);
  EXPECT_DOUBLE_EQ(p.wheel_speed_nominal, 1047.2);
  ASSERT_EQ(p.gimbal_angle_init.size(), 4);
  EXPECT_DOUBLE_EQ(p.gimbal_angle_init(0), -70 * kDeg);
  EXPECT_DOUBLE_EQ(p.gimbal_angle_init(2), 75 * kDeg);
  EXPECT_DOUBLE_EQ(p.stepper_angle_init, 0.0);
  EXPECT_DOUBLE_EQ(p.watchdog_s, 0.1);
  EXPECT_EQ(p.backend, "sim");
  EXPECT_EQ(p.over_limit, OverLimitPolicy::kReject);
  EXPECT_DOUBLE_EQ(p.gimbal.rate_max, 60 * kDeg);
  EXPECT_DOUBLE_EQ(p.gimbal.accel_max, 1e5 * kDeg);
  EXPECT_EQ(p.gimbal.encoder_counts_per_rev, 0);
  EXPECT_DOUBLE_EQ(p.stepper.step_angle, 1.8 * kDeg);
  EXPECT_EQ(p.stepper.microsteps, 256);
  EXPECT_DOUBLE_EQ(p.stepper.rate_max, 60 * kDeg);
  EXPECT_DOUBLE_EQ(p.stepper.angle_min, -180 * kDeg);
  EXPECT_DOUBLE_EQ(p.stepper.angle_max, 180 * kDeg);
  EXPECT_TRUE(hil::gateway::checkGatewayParams(p).empty());
  EXPECT_NO_THROW(hil::gateway::make_gateway(p));
}

TEST(gatewayParamsLoad, MinimalFileIsCleanAndOptionalKeysDefault) {
  const auto doc = Document::parse(kMinimal, "min.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
  EXPECT_TRUE(doc.issues().empty()) << (doc.issues().empty() ? "" : doc.issues().front().str());
  EXPECT_EQ(p.over_limit, OverLimitPolicy::kReject);
  EXPECT_DOUBLE_EQ(p.stepper.home_offset, 0.0);
  EXPECT_EQ(p.gimbal_mode, GimbalMode::kRate);
  EXPECT_DOUBLE_EQ(p.gimbal.torque_max, 1.0);
}

TEST(gatewayParamsLoad, OptionalKeysAreRead) {
  const std::string text = replaced(kMinimal, "  watchdog_s: 0.1\n",
                                    "  watchdog_s: 0.25\n  over_limit: clamp\n") +
                           "";
  const std::string t2 = replaced(replaced(text, "    accel_max_deg_s2: 100000.0\n",
                                           "    accel_max_deg_s2: 500.0\n    encoder_counts_per_rev: 8192\n"),
                                  "    microsteps: 256\n", "    microsteps: 16\n    home_offset_deg: 1.5\n");
  const auto doc = Document::parse(t2, "opt.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
  EXPECT_TRUE(doc.issues().empty()) << (doc.issues().empty() ? "" : doc.issues().front().str());
  EXPECT_DOUBLE_EQ(p.watchdog_s, 0.25);
  EXPECT_EQ(p.over_limit, OverLimitPolicy::kClamp);
  EXPECT_DOUBLE_EQ(p.gimbal.accel_max, 500 * kDeg);
  EXPECT_EQ(p.drive(0).map.encoder_counts_per_rev, 8192);
  EXPECT_EQ(p.stepper.microsteps, 16);
  EXPECT_DOUBLE_EQ(p.stepper.home_offset, 1.5 * kDeg);
}

TEST(gatewayParamsLoad, BadValuesAreRecordedWithTheirKeys) {
  struct Case {
    const char* from;
    const char* to;
    const char* key;
  };
  const Case cases[] = {
      {"  backend: sim\n", "  backend: modbus\n", "gateway.gimbal.command_lsb"},
      {"  backend: sim\n", "  backend: profibus\n", "gateway.backend"},
      {"    microsteps: 256\n", "    microsteps: 0\n", "gateway.stepper.microsteps"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0\n", "gateway.watchdog_s"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  over_limit: ignore\n", "gateway.over_limit"},
      {"    rate_max_deg_s: 60.0\n    accel", "    rate_max_deg_s: -60.0\n    accel", "gateway.gimbal.rate_max_deg_s"},
      {"[-180.0, 180.0]", "[180.0, -180.0]", "gateway.stepper.angle_limits_deg"},
      {"[-180.0, 180.0]", "[-180.0]", "gateway.stepper.angle_limits_deg"},
      {"  stepper_deg: 0.0\n", "  stepper_deg: 200.0\n", "initial.stepper_deg"},
      {"[-70.0, 0.0, 75.0, 0.0]", "[-70.0, 0.0, 75.0]", "initial.gimbal_deg"},
      {"  count: 4\n", "  count: 0\n", "cluster.count"},
      {"  wheel_speed_rad_s: 1047.2\n", "  wheel_speed_rad_s: 0.0\n", "cluster.wheel_speed_rad_s"},  // the core's range
  };
  for (const auto& c : cases) {
    const auto doc = Document::parse(replaced(kMinimal, c.from, c.to), "bad.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    EXPECT_TRUE(has_key(doc, c.key)) << c.to << ": no issue at " << c.key;
    EXPECT_THROW(doc.finish(), hil::config::ConfigError) << c.to;
  }
}

TEST(gatewayParamsLoad, PerDriveMappingModbusLayoutAndSafetyKeys) {
  const std::string text = replaced(kMinimal, "  backend: sim\n", R"(  backend: modbus
  resume: rearm
  resume_holdoff_s: 0.5
  allowed_sources: [controller, flight-computer]
  gimbal_drives:
    - {cmg: 2, sign: -1, zero_offset_deg: 1.5, gear_ratio: 50, encoder_counts_per_rev: 4096,
       command_unit: rpm, command_lsb: 0.1, feedback_unit: deg_s, feedback_lsb: 0.1, unit_id: 7}
    - {cmg: 1, encoder_counts_per_rev: 4096, command_lsb: 0.01, feedback_lsb: 0.01}
    - {cmg: 3, encoder_counts_per_rev: 4096, command_lsb: 0.01, feedback_lsb: 0.01}
    - {cmg: 4, encoder_counts_per_rev: 4096, command_lsb: 0.01, feedback_lsb: 0.01, rate_max_deg_s: 30}
  modbus:
    port: 15999
    timeout_s: 0.02
    layout:
      word_order: low_first
      target_velocity: {address: 0x2000, words: 2}
      actual_velocity: {address: 8194, words: 2, signed: true}
)") + "";
  const std::string t2 = replaced(text, "    angle_limits_deg: [-180.0, 180.0]\n",
                                  "    angle_limits_deg: [-180.0, 180.0]\n    command_lsb: 0.001\n    gear_ratio: 2\n");
  const auto doc = Document::parse(t2, "drives.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  EXPECT_EQ(p.backend, "modbus");
  EXPECT_EQ(p.resume, hil::gateway::ResumePolicy::kRearm);
  EXPECT_DOUBLE_EQ(p.resume_holdoff_s, 0.5);
  EXPECT_EQ(p.allowed_sources, (std::vector<std::string>{"controller", "flight-computer"}));
  ASSERT_EQ(p.gimbal_drives.size(), 4u);
  const auto d0 = p.drive(0);
  EXPECT_EQ(d0.map.cmg, 1);
  EXPECT_EQ(d0.map.sign, -1);
  EXPECT_DOUBLE_EQ(d0.map.zero_offset, 1.5 * kDeg);
  EXPECT_DOUBLE_EQ(d0.map.gear_ratio, 50.0);
  EXPECT_EQ(d0.map.command_unit, hil::gateway::VelocityUnit::kRpm);
  EXPECT_EQ(d0.map.feedback_unit, hil::gateway::VelocityUnit::kDegS);
  EXPECT_EQ(d0.map.unit_id, 7);
  EXPECT_DOUBLE_EQ(p.drive(3).rate_max, 30 * kDeg);
  EXPECT_DOUBLE_EQ(p.drive(1).rate_max, 60 * kDeg);  // from gateway.gimbal
  EXPECT_EQ(modbus_params(p).port, 15999);
  EXPECT_EQ(modbus_params(p).layout.word_order, hil::gateway::modbus::WordOrder::kLowFirst);
  EXPECT_EQ(modbus_params(p).layout.target_velocity.address, 0x2000);
  EXPECT_EQ(modbus_params(p).layout.actual_velocity.address, 8194);
  EXPECT_EQ(modbus_params(p).layout.controlword.address, 0x6040);  // default
  EXPECT_DOUBLE_EQ(p.stepper.gear_ratio, 2.0);
  EXPECT_DOUBLE_EQ(p.stepper.microstep_angle(), 1.8 * kDeg / 512);
}

TEST(gatewayParamsLoad, DriveMappingRefusalsNameTheDrive) {
  struct Case {
    const char* drives;
    const char* key;
  };
  const Case cases[] = {
      {"[{cmg: 1}, {cmg: 1}, {cmg: 3}, {cmg: 4}]", "gateway.gimbal_drives[1].cmg"},
      {"[{cmg: 1}, {cmg: 2}, {cmg: 3}]", "gateway.gimbal_drives"},
      {"[{cmg: 1, sign: 0}, {cmg: 2}, {cmg: 3}, {cmg: 4}]", "gateway.gimbal_drives[0].sign"},
      {"[{cmg: 1, command_unit: counts_s}, {cmg: 2}, {cmg: 3}, {cmg: 4}]",
       "gateway.gimbal_drives[0].encoder_counts_per_rev"},
      {"[{cmg: 1, command_unit: furlongs}, {cmg: 2}, {cmg: 3}, {cmg: 4}]", "gateway.gimbal_drives[0].command_unit"},
  };
  for (const auto& c : cases) {
    const auto doc = Document::parse(replaced(kMinimal, "  watchdog_s: 0.1\n",
                                              std::string("  watchdog_s: 0.1\n  gimbal_drives: ") + c.drives + "\n"),
                                     "bad.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    EXPECT_TRUE(has_key(doc, c.key)) << c.drives << ": no issue at " << c.key << "; "
                                     << (doc.issues().empty() ? "" : doc.issues().front().str());
  }
  const auto doc = Document::parse(replaced(kMinimal, "  watchdog_s: 0.1\n",
                                            "  watchdog_s: 0.1\n  modbus: {layout: {statusword: {address: 0x1FFFF}}}\n"),
                                   "bad.yaml");
  loadGatewayParams(doc.root(), kLockstep);
  EXPECT_TRUE(has_key(doc, "gateway.modbus.layout.statusword.address"));
}

TEST(gatewayParamsLoad, TorqueModeAndTorqueLimitsAreRead) {
  const std::string text =
      replaced(kMinimal, "    accel_max_deg_s2: 100000.0\n",
               "    accel_max_deg_s2: 100000.0\n    mode: torque\n    torque_max_Nm: 0.25\n") +
      "  gimbal_drives: [{cmg: 1}, {cmg: 2, torque_max_Nm: 0.5}, {cmg: 3}, {cmg: 4}]\n";
  const auto doc = Document::parse(text, "torque.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  EXPECT_EQ(p.gimbal_mode, GimbalMode::kTorque);
  EXPECT_DOUBLE_EQ(p.drive(0).torque_max, 0.25);  // from gateway.gimbal
  EXPECT_DOUBLE_EQ(p.drive(1).torque_max, 0.5);
  EXPECT_NO_THROW(hil::gateway::make_gateway(p));
}

namespace {

// The issue at `key`, or an empty one.
hil::config::Issue issue_at(const Document& d, const std::string& key) {
  for (const auto& i : d.issues())
    if (i.key == key) return i;
  return {};
}

}  // namespace

TEST(gatewayParamsLoad, TorqueModeRefusalsNameTheKey) {
  // Torque mode over Modbus: CiA 402 torques are per mille of the motor's rated torque,
  // so a file without it is refused at load, at the key, and one with it is not.
  const std::string modbus_torque =
      replaced(replaced(kMinimal, "  backend: sim\n", "  backend: modbus\n"), "    accel_max_deg_s2: 100000.0\n",
               "    accel_max_deg_s2: 100000.0\n    mode: torque\n    torque_max_Nm: 2.0\n    gear_ratio: 50\n"
               "    encoder_counts_per_rev: 131072\n    command_unit: counts_s\n    command_lsb: 1.0\n"
               "    feedback_unit: counts_s\n    feedback_lsb: 1.0\n");
  const std::string stepper_lsb = "    angle_limits_deg: [-180.0, 180.0]\n    command_lsb: 0.001\n";
  {
    const auto doc = Document::parse(replaced(modbus_torque, "    angle_limits_deg: [-180.0, 180.0]\n", stepper_lsb), "bad.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    ASSERT_EQ(keys(doc), std::vector<std::string>{"gateway.gimbal.rated_torque_Nm"});
    const auto i = issue_at(doc, "gateway.gimbal.rated_torque_Nm");
    EXPECT_EQ(i.found, "0");
    EXPECT_NE(i.expected.find("the motor's rated torque > 0 N m with gimbal.mode torque and backend modbus"),
              std::string::npos) << i.str();
    EXPECT_EQ(i.file, "bad.yaml");
    EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  }
  {
    // 2 N m at the gimbal through gear 50 is 0.04 N m at the motor: 40 per mille of 1 N m.
    const auto doc = Document::parse(replaced(replaced(modbus_torque, "    angle_limits_deg: [-180.0, 180.0]\n", stepper_lsb),
                                              "    gear_ratio: 50\n", "    gear_ratio: 50\n    rated_torque_Nm: 1.0\n"),
                                     "ok.yaml");
    const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
    EXPECT_TRUE(doc.issues().empty()) << doc.issues().front().str();
    EXPECT_DOUBLE_EQ(p.drive(2).map.rated_torque, 1.0);
  }
  {
    // A rated torque so small that torque_max needs more than INT16 per mille.
    const auto doc = Document::parse(replaced(replaced(modbus_torque, "    angle_limits_deg: [-180.0, 180.0]\n", stepper_lsb),
                                              "    gear_ratio: 50\n", "    gear_ratio: 50\n    rated_torque_Nm: 0.001\n"),
                                     "small.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    const auto i = issue_at(doc, "gateway.gimbal.torque_max_Nm");
    EXPECT_EQ(i.expected, "torque_max within the target-torque register (32767 per mille of 0.001 N m times gear 50)");
    EXPECT_EQ(i.found, "2 N m (40000 per mille)");
  }
  for (const char* rated : {"0.1234", "70"}) {
    // The drive reports whole mN m in one register (65535 at most): neither could match.
    const auto doc = Document::parse(replaced(replaced(modbus_torque, "    angle_limits_deg: [-180.0, 180.0]\n", stepper_lsb),
                                              "    gear_ratio: 50\n", std::string("    gear_ratio: 50\n    rated_torque_Nm: ") + rated + "\n"),
                                     "rated.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    const auto i = issue_at(doc, "gateway.gimbal.rated_torque_Nm");
    EXPECT_EQ(i.expected, "a whole number of mN m within the rated_torque register (65535 mN m; "
                          "gateway.modbus.layout.rated_torque.words: 2 holds more)") << rated;
    EXPECT_EQ(i.found, std::string(rated) + " N m");
  }
  // The same file in rate mode has no problem with the mode (only the missing drive scaling).
  {
    const auto doc = Document::parse(replaced(kMinimal, "  backend: sim\n", "  backend: modbus\n"), "ok.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    EXPECT_FALSE(has_key(doc, "gateway.gimbal.mode"));
    EXPECT_TRUE(has_key(doc, "gateway.gimbal.command_lsb"));
  }
  struct Case {
    const char* to;
    const char* key;
  };
  const Case cases[] = {
      {"    mode: velocity\n", "gateway.gimbal.mode"},
      {"    mode: torque\n    torque_max_Nm: 0\n", "gateway.gimbal.torque_max_Nm"},
      {"    torque_max_Nm: -1.0\n", "gateway.gimbal.torque_max_Nm"},
      {"    torque_max_Nm: .nan\n", "gateway.gimbal.torque_max_Nm"},
  };
  for (const auto& c : cases) {
    const auto doc = Document::parse(
        replaced(kMinimal, "    accel_max_deg_s2: 100000.0\n", std::string("    accel_max_deg_s2: 100000.0\n") + c.to),
        "bad.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    EXPECT_TRUE(has_key(doc, c.key)) << c.to << ": no issue at " << c.key << "; "
                                     << (doc.issues().empty() ? "" : doc.issues().front().str());
    EXPECT_THROW(doc.finish(), hil::config::ConfigError) << c.to;
  }
  // One mode for the cluster: not a per-drive key.
  const auto doc = Document::parse(kMinimal + std::string("  gimbal_drives: [{cmg: 1, mode: torque}, {cmg: 2}, {cmg: 3}, {cmg: 4}]\n"),
                                   "bad.yaml");
  loadGatewayParams(doc.root(), kLockstep);
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  EXPECT_EQ(issue_at(doc, "gateway.gimbal_drives[0].mode").found, "unknown key")
      << (doc.issues().empty() ? "" : doc.issues().front().str());
}

namespace {

// kMinimal on backend modbus with the drives' register scaling.
std::string modbus_minimal(const std::string& modbus_section = "") {
  std::string t = replaced(kMinimal, "  backend: sim\n", "  backend: modbus\n");
  t = replaced(t, "    accel_max_deg_s2: 100000.0\n",
               "    accel_max_deg_s2: 100000.0\n    encoder_counts_per_rev: 4096\n    command_lsb: 0.1\n"
               "    feedback_lsb: 0.1\n");
  t = replaced(t, "    angle_limits_deg: [-180.0, 180.0]\n", "    angle_limits_deg: [-180.0, 180.0]\n    command_lsb: 0.001\n");
  return t + modbus_section;
}

}  // namespace

// The backend is one of the registry's names, and the message lists them.
TEST(gatewayParamsLoad, TheBackendIsOneOfTheRegistry) {
  EXPECT_EQ(hil::gateway::backends().names(), (std::vector<std::string>{"sim", "modbus"}));
  const auto doc = Document::parse(replaced(kMinimal, "  backend: sim\n", "  backend: canopen\n"), "bad.yaml");
  loadGatewayParams(doc.root(), kLockstep);
  const auto i = issue_at(doc, "gateway.backend");
  EXPECT_EQ(i.expected, "one of sim | modbus") << i.str();
  EXPECT_EQ(i.found, "'canopen'") << i.str();
  // Each backend's section is read whichever backend is selected: one file can carry both.
  const auto both = Document::parse(kMinimal + std::string("  modbus: {port: 15999}\n  sim: {faults: {silent_drive: 2}}\n"),
                                    "both.yaml");
  const GatewayParams p = loadGatewayParams(both.root(), kLockstep);
  for (const auto& is : both.issues()) ADD_FAILURE() << is.str();
  EXPECT_EQ(hil::gateway::modbus_params(p).port, 15999);
  EXPECT_EQ(hil::gateway::sim_params(p).faults.silent_drive, 1);
  // The sim backend checks its own section: a fault on a drive that does not exist.
  const auto ghost = Document::parse(kMinimal + std::string("  sim: {faults: {frozen_drive: 7}}\n"), "ghost.yaml");
  loadGatewayParams(ghost.root(), kLockstep);
  EXPECT_NE(issue_at(ghost, "gateway.sim.faults.frozen_drive").expected.find("a gimbal drive in [1, 4]"), std::string::npos);
}

// gateway.modbus.drive_watchdog_s: default 10 gateway periods, 0 only when the file says so,
// never shorter than two periods, and only with a register to write it to.
TEST(gatewayParamsLoad, DriveWatchdogKeys) {
  using hil::gateway::modbus::drive_watchdog;
  {
    const auto doc = Document::parse(modbus_minimal(), "default.yaml");
    GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
    for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
    EXPECT_DOUBLE_EQ(drive_watchdog(hil::gateway::modbus_params(p), p), 0.1);
    p.period_s = 0.002;
    EXPECT_DOUBLE_EQ(drive_watchdog(hil::gateway::modbus_params(p), p), 0.02);
    EXPECT_EQ(hil::gateway::modbus_params(p).abort_connection, hil::cia402::AbortConnection::kFault);
    EXPECT_EQ(hil::gateway::modbus_params(p).layout.comm_timeout.address, 0x100C);
    EXPECT_EQ(hil::gateway::modbus_params(p).layout.abort_connection.address, 0x6007);
  }
  {
    const auto doc = Document::parse(
        modbus_minimal("  modbus:\n    drive_watchdog_s: 0\n    abort_connection: quick_stop\n"
                       "    layout: {comm_timeout: {address: -1}}\n"),
        "off.yaml");
    const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
    for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
    EXPECT_DOUBLE_EQ(drive_watchdog(hil::gateway::modbus_params(p), p), 0.0);
    EXPECT_EQ(hil::gateway::modbus_params(p).abort_connection, hil::cia402::AbortConnection::kQuickStop);
  }
  struct Case {
    const char* section;
    const char* key;
    const char* expected;
  };
  const Case cases[] = {
      {"  modbus: {drive_watchdog_s: 0.015}\n", "gateway.modbus.drive_watchdog_s", "at least two gateway periods"},
      {"  modbus: {drive_watchdog_s: 70}\n", "gateway.modbus.drive_watchdog_s", ""},
      {"  modbus: {layout: {comm_timeout: {address: -1}}}\n", "gateway.modbus.layout.comm_timeout",
       "an address for the drive watchdog of 0.1 s"},
      {"  modbus: {abort_connection: coast}\n", "gateway.modbus.abort_connection", ""},
      {"  modbus: {layout: {limit_max: {address: -1}}}\n", "gateway.modbus.layout", "a consistent register layout"},
  };
  for (const auto& c : cases) {
    const auto doc = Document::parse(modbus_minimal(c.section), "bad.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    const auto i = issue_at(doc, c.key);
    EXPECT_EQ(i.key, c.key) << c.section << (doc.issues().empty() ? "" : doc.issues().front().str());
    EXPECT_NE(i.expected.find(c.expected), std::string::npos) << i.str();
  }
}

// The defaults of a file without the optional keys are the declarations' (the struct's).
TEST(gatewayParamsDeclared, AbsentKeysGiveTheStructDefaults) {
  const auto doc = Document::parse(R"(
cluster: {count: 4, wheel_speed_rad_s: 1047.2}
initial: {gimbal_deg: [0, 0, 0, 0]}
gateway: {}
)",
                                   "defaults.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  const GatewayParams d;
  EXPECT_EQ(p.backend, "sim");
  EXPECT_EQ(p.watchdog_s, d.watchdog_s);
  EXPECT_EQ(p.resume_holdoff_s, d.resume_holdoff_s);
  EXPECT_EQ(p.position_jump, d.position_jump);  // bit for bit: never divided and multiplied back
  EXPECT_EQ(p.gimbal.rate_max, d.gimbal.rate_max);
  EXPECT_EQ(p.gimbal.accel_max, d.gimbal.accel_max);
  EXPECT_EQ(p.gimbal.freeze_check, d.gimbal.freeze_check);
  EXPECT_EQ(p.stepper.step_angle, d.stepper.step_angle);
  EXPECT_EQ(p.stepper.angle_min, d.stepper.angle_min);
  EXPECT_EQ(p.stepper.microsteps, d.stepper.microsteps);
  EXPECT_EQ(p.wheels.map.unit_id, 11);
  EXPECT_EQ(p.wheels.map.command_unit, hil::gateway::VelocityUnit::kRpm);
  EXPECT_TRUE(p.gimbal_drives.empty());
  EXPECT_EQ(p.drive(2).map.cmg, 2);  // drive i moves CMG i
  EXPECT_EQ(p.drive(2).map.unit_id, 3);
  const auto& m = hil::gateway::modbus_params(p);
  EXPECT_EQ(m.layout.target_velocity.address, 0x60FF);
  EXPECT_EQ(m.sync_address, 0x7000);
  EXPECT_FALSE(m.drive_watchdog_s);
  EXPECT_EQ(hil::gateway::sim_params(p).faults.error_code, 0x7500);
  EXPECT_EQ(hil::gateway::sim_params(p).faults.silent_drive, 0);
}

// A value outside its declared range is refused with the file, the key, the range and
// the number as written; a file can give addresses and error codes in hex.
TEST(gatewayParamsDeclared, RangesAreRefusedWithTheNumbers) {
  struct Case {
    const char* from;
    const char* to;
    const char* issue;
  };
  const Case cases[] = {
      {"  watchdog_s: 0.1\n", "  watchdog_s: 5000\n",
       "bad.yaml: gateway.watchdog_s: expected number in [1e-06, 3600] s, found 5000"},
      {"    microsteps: 256\n", "    microsteps: 2000000\n",
       "bad.yaml: gateway.stepper.microsteps: expected integer in [1, 1000000], found 2000000"},
      {"    rate_max_deg_s: 60.0\n    accel", "    rate_max_deg_s: 2e6\n    accel",
       "bad.yaml: gateway.gimbal.rate_max_deg_s: expected number in [1e-09, 1000000] deg/s, found 2e6"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  gimbal_drives: [{cmg: 17}, {}, {}, {}]\n",
       "bad.yaml: gateway.gimbal_drives[0].cmg: expected integer in [1, 16], found 17"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  position_jump_deg: 400\n",
       "bad.yaml: gateway.position_jump_deg: expected number in [1e-06, 360] deg, found 400"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  modbus: {sync_address: 0x10000}\n",
       "bad.yaml: gateway.modbus.sync_address: expected integer in [-1, 65535] (decimal or 0x hex), found 0x10000"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  modbus: {port: 0}\n",
       "bad.yaml: gateway.modbus.port: expected integer in [1, 65535], found 0"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  sim: {faults: {slip_every: 0}}\n",
       "bad.yaml: gateway.sim.faults.slip_every: expected integer in [1, 1000000], found 0"},
      {"  watchdog_s: 0.1\n", "  watchdog_s: 0.1\n  gimbal: {cmg: 1}\n",
       "bad.yaml: gateway.gimbal.cmg: expected a known key, found unknown key"},
  };
  for (const auto& c : cases) {
    const auto doc = Document::parse(replaced(kMinimal, c.from, c.to), "bad.yaml");
    loadGatewayParams(doc.root(), kLockstep);
    std::vector<std::string> all;
    for (const auto& i : doc.issues()) all.push_back(i.str());
    EXPECT_NE(std::find(all.begin(), all.end(), c.issue), all.end())
        << c.to << "\n  wanted " << c.issue << "\n  got " << (all.empty() ? "none" : all.front());
  }
  const auto doc = Document::parse(
      kMinimal + std::string("  sim: {faults: {error_code: 0x8130}}\n  modbus: {layout: {mode: {address: 0x2060}}}\n"),
      "hex.yaml");
  const GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  EXPECT_EQ(hil::gateway::sim_params(p).faults.error_code, 0x8130);
  EXPECT_EQ(hil::gateway::modbus_params(p).layout.mode.address, 0x2060);
}

// Built in code, the same declarations refuse with the key and the number in the key's unit.
TEST(gatewayParamsDeclared, CodeBuiltParamsAreCheckedByTheSameDeclarations) {
  GatewayParams p;
  p.watchdog_s = 5000.0;
  p.position_jump = 400.0 * kDeg;
  hil::gateway::modbus_params(p).port = 0;
  std::vector<std::string> all;
  for (const auto& i : hil::gateway::checkGatewayParams(p, hil::gateway::backends())) all.push_back(i.str());
  EXPECT_EQ(all, (std::vector<std::string>{"expected number in [1e-06, 3600] s, got 5000 (gateway.watchdog_s)",
                                           "expected number in [1e-06, 360] deg, got 400 (gateway.position_jump_deg)",
                                           "expected integer in [1, 65535], got 0 (gateway.modbus.port)"}));
  // Without a registry (the Gateway core) the backend sections are not its to check.
  EXPECT_EQ(hil::gateway::checkGatewayParams(p).size(), 2u);
  try {
    hil::gateway::make_gateway(p);
    ADD_FAILURE() << "accepted";
  } catch (const hil::config::ConfigError& e) {
    EXPECT_EQ(e.issues().size(), 3u);
    EXPECT_EQ(std::string(e.what()).rfind("hil::gateway: 3 problems: expected number in [1e-06, 3600] s", 0), 0u)
        << e.what();
  }
}

// gateway.modbus.connections: drives with Modbus TCP servers of their own. Each unit is one
// of the gateway's drives, in one connection; each server is another than host:port; a
// serial line has none. Loaded only: no address is contacted.
TEST(gatewayParamsLoad, ModbusConnectionsAreTheGatewaysDrivesOnServersOfTheirOwn) {
  std::ifstream in(std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90_modbus.yaml");
  const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto load = [&](const std::string& connections, bool rtu = false) {
    std::string text = replaced(base, "    timeout_s: 0.05\n", "    timeout_s: 0.05\n    connections:\n" + connections);
    if (rtu) text = replaced(text, "    transport: tcp\n", "    transport: rtu\n");
    auto doc = Document::parse(text, "conn.yaml");
    GatewayParams p = loadGatewayParams(doc.root(), kLockstep);
    doc.ignore_sections({"run", "dds", "cluster", "spacecraft", "initial", "plant", "controller", "expect"});
    return std::make_pair(std::move(doc), p);
  };
  {
    auto [doc, p] = load("      - {host: 127.0.0.11, port: 502, units: [1, 2]}\n      - {host: 127.0.0.15, units: [5]}\n");
    EXPECT_TRUE(doc.issues().empty()) << doc.issues().front().str();
    const auto& m = hil::gateway::modbus_params(p);
    EXPECT_EQ(hil::gateway::modbus::connection_of(m, 1), 0);
    EXPECT_EQ(hil::gateway::modbus::connection_of(m, 2), 0);
    EXPECT_EQ(hil::gateway::modbus::connection_of(m, 3), -1);  // host:port
    EXPECT_EQ(hil::gateway::modbus::connection_of(m, 5), 1);
    const auto c = hil::gateway::modbus::connection_params(m, 1);
    EXPECT_EQ(c.host, "127.0.0.15");
    EXPECT_EQ(c.port, 502);  // the default port of a connection
    EXPECT_TRUE(c.connections.empty());
    EXPECT_EQ(hil::gateway::modbus::connection_params(m, -1).port, 1502);
  }
  struct Bad {
    const char* connections;
    const char* key;
    const char* found;
    const char* expected;
    bool rtu = false;
  };
  const Bad bad[] = {
      {"      - {host: 127.0.0.11, units: [9]}\n", "gateway.modbus.connections[0].units", "9",
       "unit ids of this gateway's drives (1, 2, 3, 4, 5)"},
      {"      - {host: 127.0.0.11, units: [1.5]}\n", "gateway.modbus.connections[0].units", "1.5",
       "unit ids of this gateway's drives (1, 2, 3, 4, 5)"},
      {"      - {host: 127.0.0.11, units: [1, 2]}\n      - {host: 127.0.0.12, units: [2]}\n",
       "gateway.modbus.connections[1].units", "unit 2 also in connections[0]", "each unit in one connection"},
      {"      - {host: 127.0.0.1, port: 1502, units: [1]}\n", "gateway.modbus.connections[0].port", "127.0.0.1:1502",
       "a server of its own (not host:port, not another connection's)"},
      {"      - {host: 127.0.0.11}\n", "gateway.modbus.connections[0].units", "none", "the unit ids of the drives it serves"},
      {"      - {host: 127.0.0.11, units: [1]}\n", "gateway.modbus.connections", "1 entries",
       "no connections with transport rtu (one serial line serves every unit)", true},
  };
  for (const Bad& b : bad) {
    auto [doc, p] = load(b.connections, b.rtu);
    SCOPED_TRACE(b.connections);
    ASSERT_EQ(keys(doc), std::vector<std::string>{b.key});
    const auto i = issue_at(doc, b.key);
    EXPECT_EQ(i.found, b.found);
    EXPECT_EQ(i.expected, b.expected);
    EXPECT_EQ(i.file, "conn.yaml");
  }
}
