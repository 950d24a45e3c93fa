// The gateway's modbus backend for real: Modbus TCP on 127.0.0.1 against hil-drive-sim.
// DDS domains from the tests' allocator, Modbus ports 15120-15129.
#include "test_gateway_helpers.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/modbus/params.hpp"

#include <cmath>
#include <set>

namespace hil::test {
namespace {

constexpr double kMicrostepDeg = 1.8 / 256.0;

gateway::GatewayParams params_of(const std::string& file) {
  const auto doc = config::Document::load(file);
  return gateway::loadGatewayParams(doc.root(), loadRunConfig(doc.root()));
}

// The P1 GCMG case, lockstep, three processes, gateway on Modbus TCP drives: the same
// result as the sim backend within the stepper's microstep (and far below it elsewhere).
TEST(GatewayModbus, P1OverModbusTcpReproducesTheSimBackend) {
  TempDir dir;
  // Lockstep does not depend on time: a response timeout a loaded host cannot hit.
  const auto file = modbus_scenario(dir, "mb.yaml", 15120, {{"timeout_s: 0.05", "timeout_s: 2.0"}});
  auto drives = start_drive_sim(dir, file);
  TestDomain domain;
  const auto mb = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "mb"}, 60, "mb");
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  ASSERT_EQ(mb.code, 0) << mb.err;
  EXPECT_EQ(ds.code, 0) << ds.err;
  const auto sim = run(dir, {bin("hil"), "run", source("scenarios/gcmg_roll90.yaml"), "--in-process", "--out", dir / "sim"}, 60, "sim");
  ASSERT_EQ(sim.code, 0) << sim.err;

  auto a = csv_columns(dir / "mb/timeseries.csv"), b = csv_columns(dir / "sim/timeseries.csv");
  ASSERT_EQ(a["step"].size(), 2001u);
  ASSERT_EQ(b["step"].size(), 2001u);
  auto max_diff = [&](const std::string& col) {
    double m = 0.0;
    for (std::size_t k = 0; k < a[col].size(); ++k) m = std::max(m, std::abs(a[col][k] - b[col][k]));
    return m;
  };
  // The stepper: at most one microstep apart at any step (a pulse rate register of
  // 1 mHz can move a tie by one pulse).
  EXPECT_LE(max_diff("theta_z_deg"), kMicrostepDeg * (1 + 1e-9));
  // Attitude and gimbals: the register and encoder quantisation (1e-6 rad) stays far
  // below the microstep.
  for (const char* c : {"roll_deg", "pitch_deg", "yaw_deg", "gimbal_1_deg", "gimbal_2_deg", "gimbal_3_deg", "gimbal_4_deg"})
    EXPECT_LT(max_diff(c), kMicrostepDeg) << c;
  const auto s = summary(dir / "mb"), r = summary(dir / "sim");
  EXPECT_NEAR(num(s, "max_abs_omega_deg_s", 0), num(r, "max_abs_omega_deg_s", 0), 0.01);
  EXPECT_NEAR(num(s, "final_theta_z_deg"), num(r, "final_theta_z_deg"), kMicrostepDeg * (1 + 1e-9));

  // What reached the drives: one cycle write per step, every write accepted, every
  // gimbal velocity within the drive limit.
  const auto p = params_of(file);
  const auto log = drive_log(dir / "drives.csv");
  std::size_t cycles = 0, velocities = 0;
  std::map<int, long long> watchdog, reaction;
  for (const auto& w : log) {
    EXPECT_TRUE(w.accepted) << w.object << " " << w.value << " at cycle " << w.cycle;
    if (w.object == "comm_timeout") watchdog[w.unit] = w.value;
    if (w.object == "abort_connection") reaction[w.unit] = w.value;
    if (w.object == "cycle") ++cycles;
    if (w.object == "target_velocity" && w.unit >= 1 && w.unit <= 4) {
      ++velocities;
      const gateway::DriveMap m(p.drive(w.unit - 1).map);
      EXPECT_LE(std::abs(m.command_register_to_velocity(w.value)), p.drive(w.unit - 1).rate_max + 1e-6);
    }
  }
  EXPECT_EQ(cycles, 2001u);  // steps 0..2000: the final state is answered too
  // Every drive got its watchdog at enable: 10 gateway periods of 10 ms, reaction fault.
  for (int unit = 1; unit <= 5; ++unit) {
    EXPECT_EQ(watchdog[unit], 100) << "unit " << unit;
    EXPECT_EQ(reaction[unit], 1) << "unit " << unit;
  }
  EXPECT_GE(velocities, 4u * 2001u);
}

// A drive that stops answering (timeout), a register the drive does not have (Modbus
// exception) and a drive's own error code are faults: SAFE, with the drive named.
TEST(GatewayModbus, TimeoutAndExceptionAreFaultsNeverSilent) {
  struct Case {
    const char* name;
    std::vector<std::pair<std::string, std::string>> edits;
    const char* expect;
    int port;
  };
  const std::vector<Case> cases = {
      {"timeout",
       {{"  allowed_sources: [controller]", "  allowed_sources: [controller]\n  sim:\n    faults: {silent_drive: 3, silent_from_s: 0.1}"}},
       "gimbal drive 3 (unit 3): reading", 15121},
      {"exception", {{"      error_code: {address: 0x603F}", "      error_code: {address: 0x5000}"}}, "Illegal data address", 15122},
      {"drive_error",
       {{"  allowed_sources: [controller]", "  allowed_sources: [controller]\n  sim:\n    faults: {error_drive: 2, error_from_s: 0.1, error_code: 29952}"}},
       "gimbal drive 2 (unit 2): drive fault, error code 0x7500", 15123},
  };
  for (const auto& c : cases) {
    TempDir dir;
    TestDomain domain;
    const auto file = modbus_scenario(dir, "mb.yaml", c.port, c.edits);
    // The emulator's drives do not have 0x5000: it serves the unedited layout.
    const auto emu = std::string(c.name) == "exception" ? modbus_scenario(dir, "emu.yaml", c.port) : file;
    auto drives = start_drive_sim(dir, emu);
    ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
    auto pl = start(dir, {bin("hil-plant"), "--config", file, "--peers", FakeController::kPeers}, "pl");
    auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--peers", FakeController::kPeers}, "gw");
    ::unsetenv("HIL_DOMAIN_ID");
    FakeController ctl(domain.id());
    ASSERT_TRUE(ctl.ready()) << c.name;
    std::uint64_t last_step = 0;
    for (int i = 0; i < 60; ++i) {
      hil::PlantState m;
      ASSERT_TRUE(ctl.states->take(m, std::chrono::seconds(10))) << c.name << ": plant stopped publishing";
      ActuatorCommandData cmd;
      cmd.step = last_step = m.header().step();
      cmd.t_s = m.header().sim_time_s();
      cmd.gimbal_rate_cmd = Eigen::Vector4d(0.1, 0.1, 0.1, 0.1);
      ctl.send(cmd);
    }
    const auto got = ctl.drain();
    ::kill(pl.pid, SIGTERM);
    ::kill(gw.pid, SIGTERM);
    ::kill(drives.pid, SIGTERM);
    wait(dir, pl, "pl", 10);
    wait(dir, gw, "gw", 10);
    wait(dir, drives, "drives", 10);
    ASSERT_EQ(got.size(), 60u) << c.name;
    const auto& last = got.at(30);
    EXPECT_TRUE(last.safe) << c.name;
    EXPECT_TRUE(last.fault_bits & (std::string(c.name) == "drive_error" ? kFaultDriveError : kFaultBackend)) << c.name;
    EXPECT_NE(last.safe_reason.find(c.expect), std::string::npos) << c.name << ": " << last.safe_reason;
    EXPECT_EQ(last_step, 59u);
    // A drive error clears with a fault reset once the hold-off has passed (0.2 s after
    // the command was heard, so at 0.2 s; then 0.2 s of clean readouts): in command
    // again by step 40. A drive that does not answer keeps the gateway SAFE.
    EXPECT_EQ(got.at(59).safe, std::string(c.name) != "drive_error") << c.name << ": " << got.at(59).safe_reason;
  }
}

}  // namespace
}  // namespace hil::test
