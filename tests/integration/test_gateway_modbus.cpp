// The gateway's modbus backend for real: Modbus TCP on 127.0.0.1 against hil-drive-sim.
// DDS domains from the tests' allocator, Modbus ports 15120-15129 and 15154-15156.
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


// `file` through `hil run` (three processes, lockstep) on hil-drive-sim's drives, and
// `reference` with the sim backend in process: the two timeseries, compared column by
// column. Each run must succeed and cover `rows` steps.
struct AgainstSim {
  std::map<std::string, std::vector<double>> mb, sim;
  double max_diff(const std::string& col) {
    double m = 0.0;
    for (std::size_t k = 0; k < mb[col].size() && k < sim[col].size(); ++k) m = std::max(m, std::abs(mb[col][k] - sim[col][k]));
    return m;
  }
};

AgainstSim run_against_sim(const TempDir& dir, const std::string& file, const std::string& reference, std::size_t rows) {
  auto drives = start_drive_sim(dir, file);
  TestDomain domain;
  const auto mb = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "mb"}, 120, "mb");
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  EXPECT_EQ(mb.code, 0) << mb.err;
  EXPECT_EQ(ds.code, 0) << ds.err;
  const auto sim = run(dir, {bin("hil"), "run", source(reference), "--in-process", "--out", dir / "sim"}, 60, "sim");
  EXPECT_EQ(sim.code, 0) << sim.err;
  AgainstSim r{csv_columns(dir / "mb/timeseries.csv"), csv_columns(dir / "sim/timeseries.csv")};
  EXPECT_EQ(r.mb["step"].size(), rows);
  EXPECT_EQ(r.sim["step"].size(), rows);
  return r;
}

// The P1 GCMG case, lockstep, three processes, gateway on Modbus TCP drives: the same
// result as the sim backend within the stepper's microstep (and far below it elsewhere).
TEST(GatewayModbus, P1OverModbusTcpReproducesTheSimBackend) {
  TempDir dir;
  // Lockstep does not depend on time: a response timeout a loaded host cannot hit.
  const auto file = modbus_scenario(dir, "mb.yaml", 15120, {{"timeout_s: 0.05", "timeout_s: 2.0"}});
  auto runs = run_against_sim(dir, file, "scenarios/gcmg_roll90.yaml", 2001);
  if (::testing::Test::HasFailure()) return;
  // The stepper: at most one microstep apart at any step (a pulse rate register of
  // 1 mHz can move a tie by one pulse).
  EXPECT_LE(runs.max_diff("theta_z_deg"), kMicrostepDeg * (1 + 1e-9));
  // Attitude and gimbals: the register and encoder quantisation (1e-6 rad) stays far
  // below the microstep.
  for (const char* c : {"roll_deg", "pitch_deg", "yaw_deg", "gimbal_1_deg", "gimbal_2_deg", "gimbal_3_deg", "gimbal_4_deg"})
    EXPECT_LT(runs.max_diff(c), kMicrostepDeg) << c;
  const auto s = summary(dir / "mb"), r = summary(dir / "sim");
  EXPECT_NEAR(num(s, "max_abs_omega_deg_s", 0), num(r, "max_abs_omega_deg_s", 0), 0.01);
  EXPECT_NEAR(num(s, "final_theta_z_deg"), num(r, "final_theta_z_deg"), kMicrostepDeg * (1 + 1e-9));

  // What reached the drives: one cycle write per step, every write accepted, every
  // gimbal velocity within the drive limit.
  const auto p = gateway_params_of(file);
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

// Drives on Modbus TCP servers of their own (gateway.modbus.connections): gimbal drives 1
// and 2 on one, the stepper on another, drives 3 and 4 and the cycle registers on
// host:port; hil-drive-sim serves each on its port. The lockstep P1 run through three
// processes is the single-server run's: within the stepper's microstep of the sim backend,
// every drive enabled, written and stepped.
TEST(GatewayModbus, DrivesOnServersOfTheirOwnReproduceTheSimBackend) {
  TempDir dir;
  const auto file = modbus_scenario(dir, "mb.yaml", 15154,
                                    {{"timeout_s: 0.05", "timeout_s: 2.0"},
                                     {"    transport: tcp\n", "    transport: tcp\n    connections:\n"
                                                             "      - {host: 127.0.0.1, port: 15155, units: [1, 2]}\n"
                                                             "      - {host: 127.0.0.1, port: 15156, units: [5]}\n"}});
  auto runs = run_against_sim(dir, file, "scenarios/gcmg_roll90.yaml", 2001);
  if (::testing::Test::HasFailure()) return;
  EXPECT_NE(read_file(dir / "drives.err").find("127.0.0.1:15154, 127.0.0.1:15155, 127.0.0.1:15156"), std::string::npos)
      << read_file(dir / "drives.err");
  EXPECT_LE(runs.max_diff("theta_z_deg"), kMicrostepDeg * (1 + 1e-9));
  for (const char* c : {"roll_deg", "pitch_deg", "yaw_deg", "gimbal_1_deg", "gimbal_2_deg", "gimbal_3_deg", "gimbal_4_deg"})
    EXPECT_LT(runs.max_diff(c), kMicrostepDeg) << c;
  std::map<int, std::size_t> velocities;
  std::size_t cycles = 0;
  for (const auto& w : drive_log(dir / "drives.csv")) {
    EXPECT_TRUE(w.accepted) << w.object << " " << w.value << " at unit " << w.unit;
    if (w.object == "target_velocity") ++velocities[w.unit];
    if (w.object == "cycle") ++cycles;
  }
  EXPECT_EQ(cycles, 2001u);
  for (int unit = 1; unit <= 5; ++unit) EXPECT_GE(velocities[unit], 2001u) << "unit " << unit;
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

// P2 example 1 with torque-driven gimbals on CiA 402 drives in cyclic synchronous torque
// (scenarios/p2_example1_modbus.yaml, through hil-drive-sim): lockstep, three processes.
// Torques travel as per mille of the rated torque (0.1 mN m per LSB at the gimbal), so
// the result is the sim backend's within what that quantisation does over 2 s, and every
// torque reached the drives in mode 10, within the limit; no velocity went to a gimbal.
TEST(GatewayModbus, P2TorqueDrivesReproduceTheSimBackendWithinTheTorqueQuantum) {
  TempDir dir;
  const auto file = modbus_scenario(dir, "p2mb.yaml", 15124, {{"timeout_s: 0.05", "timeout_s: 2.0"}},
                                    "scenarios/p2_example1_modbus.yaml");
  auto runs = run_against_sim(dir, file, "scenarios/p2_example1.yaml", 2001);
  if (::testing::Test::HasFailure()) return;
  // A torque error of half an LSB (5e-5 N m) on a gimbal of I_g = 0.03 kg m^2 held for the
  // whole 2 s would move it by 0.19 deg; rounding errors do not add up like that (the run:
  // 3e-4 deg). The bounds are 30x what the run shows and far below any real difference
  // (torques of the wrong sign or scale, or none applied, move the gimbals by degrees).
  for (const char* c : {"gimbal_1_deg", "gimbal_2_deg", "gimbal_3_deg", "gimbal_4_deg"}) EXPECT_LT(runs.max_diff(c), 0.01) << c;
  for (const char* c : {"roll_deg", "pitch_deg", "yaw_deg"}) EXPECT_LT(runs.max_diff(c), 0.001) << c;
  for (const char* c : {"gimbal_torque_cmd_1_Nm", "gimbal_torque_cmd_2_Nm", "gimbal_torque_cmd_3_Nm", "gimbal_torque_cmd_4_Nm"})
    EXPECT_LT(runs.max_diff(c), 0.0005) << c;

  const auto p = gateway_params_of(file);
  const gateway::DriveMap m(p.drive(0).map);
  ASSERT_NEAR(m.torque_quantum(), 1e-4, 1e-15);
  std::size_t torques = 0, cycles = 0;
  std::map<int, std::set<long long>> modes;
  double largest = 0.0;
  for (const auto& w : drive_log(dir / "drives.csv")) {
    EXPECT_TRUE(w.accepted) << w.object << " " << w.value << " at cycle " << w.cycle;
    if (w.object == "mode") modes[w.unit].insert(w.value);
    if (w.object == "cycle") ++cycles;
    if (w.unit >= 1 && w.unit <= 4) {
      EXPECT_NE(w.object, "target_velocity") << "unit " << w.unit << " at cycle " << w.cycle;
      if (w.object == "target_torque") {
        ++torques;
        largest = std::max(largest, std::abs(m.register_to_torque(w.value)));
      }
    }
  }
  EXPECT_EQ(cycles, 2001u);
  EXPECT_GE(torques, 4u * 2001u);
  for (int unit = 1; unit <= 4; ++unit) EXPECT_EQ(modes[unit], std::set<long long>{10}) << "unit " << unit;
  EXPECT_EQ(modes[5], std::set<long long>{3}) << "the stepper stays in profile velocity";
  EXPECT_GT(largest, 0.01) << "eq. 57's torques reached the drives";
  EXPECT_LE(largest, p.drive(0).torque_max);
}

// A drive whose rated torque is not the one the gateway scales by is never enabled: the
// gateway is SAFE from step 0 with the drive and both torques named, and the run fails.
TEST(GatewayModbus, ADriveWithAnotherRatedTorqueKeepsTheRunSafeAndFails) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> edits = {{"timeout_s: 0.05", "timeout_s: 2.0"},
                                                                  {"duration_s: 2.0", "duration_s: 0.2"}};
  const auto file = modbus_scenario(dir, "p2mb.yaml", 15125, edits, "scenarios/p2_example1_modbus.yaml");
  auto more = edits;
  more.push_back({"rated_torque_Nm: 0.1", "rated_torque_Nm: 0.2"});
  auto drives = start_drive_sim(dir, modbus_scenario(dir, "emu.yaml", 15125, more, "scenarios/p2_example1_modbus.yaml"));
  TestDomain domain;
  const auto r = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "bad"}, 60, "bad");
  ::kill(drives.pid, SIGTERM);
  wait(dir, drives, "drives", 10);
  EXPECT_EQ(r.code, 4) << r.out << r.err;
  const std::string why = "gimbal drive 1 (unit 1): rated torque (0x6076) 200 mN m, configured 100 mN m; not enabled";
  EXPECT_NE(r.out.find(why), std::string::npos) << r.out;
  EXPECT_NE(read_file(dir / "bad/summary.json").find(why), std::string::npos);
  // No gimbal drive was enabled, and none was sent a torque but the zero of the
  // gateway's leaving.
  for (const auto& w : drive_log(dir / "drives.csv")) {
    if (w.unit < 1 || w.unit > 4) continue;
    if (w.object == "target_torque") {
      EXPECT_EQ(w.value, 0) << "unit " << w.unit << " at cycle " << w.cycle;
    }
    if (w.object == "controlword") {
      EXPECT_NE(w.value, cia402::cw::kEnableOperation) << "unit " << w.unit;
    }
  }
}

}  // namespace
}  // namespace hil::test
