// loadGatewayParams against the strict config reader and the shipped P1 scenario.
#include "hil/config/config.hpp"
#include "hil/gateway/gateway.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using hil::config::Document;
using hil::gateway::GatewayParams;
using hil::gateway::loadGatewayParams;
using hil::gateway::OverLimitPolicy;

namespace {

constexpr double kDeg = hil::gateway::detail::kDeg;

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

TEST(gatewayParamsLoad, ShippedScenario) {
  const auto doc = Document::load(std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml");
  const GatewayParams p = loadGatewayParams(doc.root());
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
  EXPECT_NO_THROW(hil::gateway::Gateway{p});
}

TEST(gatewayParamsLoad, MinimalFileIsCleanAndOptionalKeysDefault) {
  const auto doc = Document::parse(kMinimal, "min.yaml");
  const GatewayParams p = loadGatewayParams(doc.root());
  EXPECT_TRUE(doc.issues().empty()) << (doc.issues().empty() ? "" : doc.issues().front().str());
  EXPECT_EQ(p.over_limit, OverLimitPolicy::kReject);
  EXPECT_DOUBLE_EQ(p.stepper.home_offset, 0.0);
}

TEST(gatewayParamsLoad, OptionalKeysAreRead) {
  const std::string text = replaced(kMinimal, "  watchdog_s: 0.1\n",
                                    "  watchdog_s: 0.25\n  over_limit: clamp\n") +
                           "";
  const std::string t2 = replaced(replaced(text, "    accel_max_deg_s2: 100000.0\n",
                                           "    accel_max_deg_s2: 500.0\n    encoder_counts_per_rev: 8192\n"),
                                  "    microsteps: 256\n", "    microsteps: 16\n    home_offset_deg: 1.5\n");
  const auto doc = Document::parse(t2, "opt.yaml");
  const GatewayParams p = loadGatewayParams(doc.root());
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
      {"  wheel_speed_rad_s: 1047.2\n", "", "cluster.wheel_speed_rad_s"},
  };
  for (const auto& c : cases) {
    const auto doc = Document::parse(replaced(kMinimal, c.from, c.to), "bad.yaml");
    loadGatewayParams(doc.root());
    EXPECT_TRUE(has_key(doc, c.key)) << c.to << ": no issue at " << c.key;
    EXPECT_THROW(doc.finish(), hil::config::ConfigError) << c.to;
  }
}
