// The realtime Modbus rehearsal the README recommends: hil-drive-sim on its own clock,
// the three processes in realtime, the gateway on Modbus TCP. Ends near the lockstep sim
// result within the tolerance of the realtime test (test_realtime.cpp); and P2 example 1
// on torque drives (cyclic synchronous torque) likewise. Domains from the tests'
// allocator, ports 15144-15145 and 15193-15197. Runs alone (RUN_SERIAL): it measures wall time.
#include "test_modbus_cycle.hpp"

namespace hil::test {
namespace {

TEST(GatewayModbusRealtime, RehearsalEndsNearTheLockstepSimResult) {
  TempDir dir;
  TestDomain domain;
  const auto file = modbus_scenario(dir, "rt.yaml", 15144, {{"clock: lockstep", "clock: realtime"}});
  auto drives = start_drive_sim(dir, file, "realtime");
  const auto rt = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rt"}, 110, "rt");
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  ASSERT_EQ(rt.code, 0) << rt.err;
  EXPECT_NE(rt.out.find("realtime, 3 processes"), std::string::npos);
  // The drives' watchdog never tripped: the gateway wrote every period.
  EXPECT_EQ(ds.err.find("no valid write"), std::string::npos) << ds.err;
  const auto ls = run(dir, {bin("hil"), "run", source("scenarios/gcmg_roll90.yaml"), "--in-process", "--out", dir / "ls"}, 60, "ls");
  ASSERT_EQ(ls.code, 0) << ls.err;
  const auto a = summary(dir / "rt"), b = summary(dir / "ls");
  for (int i = 0; i < 3; ++i) {
    std::printf("final euler error axis %d: realtime modbus %.3f deg, lockstep sim %.3f deg\n", i,
                num(a, "final_euler_error_deg", i), num(b, "final_euler_error_deg", i));
    EXPECT_NEAR(num(a, "final_euler_error_deg", i), num(b, "final_euler_error_deg", i), 0.5) << "axis " << i;
  }
  std::printf("final theta_z: realtime modbus %.3f deg, lockstep sim %.3f deg; max |omega| x %.2f vs %.2f deg/s\n",
              num(a, "final_theta_z_deg"), num(b, "final_theta_z_deg"), num(a, "max_abs_omega_deg_s", 0),
              num(b, "max_abs_omega_deg_s", 0));
  EXPECT_NEAR(num(a, "final_theta_z_deg"), num(b, "final_theta_z_deg"), 0.5);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(num(a, "max_abs_omega_deg_s", i), num(b, "max_abs_omega_deg_s", i), 2.0) << "axis " << i;
}

// Torque-driven gimbals in realtime: hil-drive-sim applies the target torques on its own
// clock, the gateway cycles every 1 ms (the example's drives take one function-23 request
// each per cycle: about 0.5 ms for five), and the plant integrates the torques the drives
// report. It ends where the lockstep sim run ends (0.002 deg apart on this machine; the
// objects at their index with functions 3/16 overrun most periods and end 5 deg off),
// never SAFE, the drives' watchdog quiet.
TEST(GatewayModbusRealtime, TorqueDrivesEndNearTheLockstepSimResult) {
  TempDir dir;
  TestDomain domain;
  const auto file = modbus_scenario(dir, "rt.yaml", 15145, {{"  clock: lockstep", "  clock: realtime"}},
                                    "scenarios/p2_example1_modbus.yaml");
  auto drives = start_drive_sim(dir, file, "realtime");
  const auto rt = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rt"}, 110, "rt");
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  ASSERT_EQ(rt.code, 0) << rt.out << rt.err;
  EXPECT_EQ(ds.err.find("no valid write"), std::string::npos) << ds.err;
  const auto ls = run(dir, {bin("hil"), "run", source("scenarios/p2_example1.yaml"), "--in-process", "--out", dir / "ls"}, 60, "ls");
  ASSERT_EQ(ls.code, 0) << ls.err;
  const auto a = summary(dir / "rt"), b = summary(dir / "ls");
  for (int i = 0; i < 4; ++i) {
    std::printf("final gimbal %d: realtime torque drives %.3f deg, lockstep sim %.3f deg\n", i + 1,
                num(a, "final_gimbal_deg", i), num(b, "final_gimbal_deg", i));
    // The gimbals move 20-90 deg in the run; torques not applied, or of another scale, end far off.
    EXPECT_NEAR(num(a, "final_gimbal_deg", i), num(b, "final_gimbal_deg", i), 0.5) << "gimbal " << i + 1;
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(num(a, "max_abs_omega_deg_s", i), num(b, "max_abs_omega_deg_s", i), 0.05) << "axis " << i;
  EXPECT_EQ(a["health"]["safe_episodes"].size(), 0u);
  // Steps an overrun gateway period does not answer one by one are no loss, nor named as one.
  EXPECT_EQ(num(a["health"], "lost_samples"), 0.0);
  EXPECT_EQ(a["health"]["lost_detail"].as<std::string>(), "");
}

// The same on a bench whose five drives are devices of their own (gateway.modbus.connections,
// one hil-drive-sim each, polled at once) with nothing at host:port: it is never connected
// in realtime when no drive is on it. Ends where the lockstep sim run ends, never SAFE.
TEST(GatewayModbusRealtime, TorqueDrivesOnServersOfTheirOwnEndLikewise) {
  TempDir dir;
  TestDomain domain;
  // The response timeout and drive watchdog long (modbus_variant): five emulators beside the
  // three processes must not trip the example's 20 ms watchdog on a loaded host.
  const auto file = modbus_variant(dir, "rt.yaml", "scenarios/p2_example1_modbus.yaml", 15192, true, true,
                                   [](YAML::Node doc) { own_servers(doc, 15192, true); });
  std::vector<runner::Child> servers;
  for (int k = 1; k <= 5; ++k)
    servers.push_back(start_drive_sim(dir, file, "realtime", "drives" + std::to_string(k), {"--connection", std::to_string(k)}));
  const auto rt = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rt"}, 110, "rt");
  for (std::size_t k = 0; k < servers.size(); ++k) {
    stop_drive_sim(dir, servers[k], "drives" + std::to_string(k + 1));
    EXPECT_EQ(read_file(dir / ("drives" + std::to_string(k + 1) + ".err")).find("no valid write"), std::string::npos)
        << "drive " << k + 1 << "'s watchdog tripped";
    EXPECT_GT(accepted_setpoints(dir / ("drives" + std::to_string(k + 1) + ".csv")), 100u) << "drive " << k + 1;
  }
  ASSERT_EQ(rt.code, 0) << rt.out << rt.err;
  // The gateway says what it polls and how.
  const std::string log = read_file(dir / "rt/logs/hil-gateway.log");
  EXPECT_NE(log.find("ready: backend modbus: modbus tcp 127.0.0.1:15193 (unit 1); modbus tcp 127.0.0.1:15194 (unit 2); "
                     "modbus tcp 127.0.0.1:15195 (unit 3); modbus tcp 127.0.0.1:15196 (unit 4); "
                     "modbus tcp 127.0.0.1:15197 (unit 5); at once"),
            std::string::npos)
      << log;
  const auto ls = run(dir, {bin("hil"), "run", source("scenarios/p2_example1.yaml"), "--in-process", "--out", dir / "ls"}, 60, "ls");
  ASSERT_EQ(ls.code, 0) << ls.err;
  const auto a = summary(dir / "rt"), b = summary(dir / "ls");
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(num(a, "final_gimbal_deg", i), num(b, "final_gimbal_deg", i), 0.5) << "gimbal " << i + 1;
  EXPECT_EQ(a["health"]["safe_episodes"].size(), 0u);
  EXPECT_EQ(num(a["health"], "lost_samples"), 0.0);
}

}  // namespace
}  // namespace hil::test
