// The realtime Modbus rehearsal the README recommends: hil-drive-sim on its own clock,
// the three processes in realtime, the gateway on Modbus TCP. Ends near the lockstep sim
// result within the tolerance of the realtime test (test_realtime.cpp). A domain from the
// tests' allocator, port 15144. Runs alone (RUN_SERIAL): it measures wall time.
#include "test_gateway_helpers.hpp"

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

}  // namespace
}  // namespace hil::test
