// Real-time clock mode: every process on its own wall-clock period. Runs alone
// (RUN_SERIAL): it measures wall time and shares no CPU with other tests.
#include "harness.hpp"

namespace hil::test {
namespace {

const std::string kScenario = source("scenarios/gcmg_roll90.yaml");

TEST(Realtime, WallClockRunEndsNearTheLockstepResult) {
  TempDir dir;
  TestDomain domain;
  const auto t0 = std::chrono::steady_clock::now();
  const auto rt = run(dir, {bin("hil"), "run", kScenario, "--clock", "realtime", "--domain", domain.str(), "--out", dir / "rt"}, 110, "rt");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(rt.code, 0) << rt.err;
  EXPECT_NE(rt.out.find("realtime, 3 processes"), std::string::npos);
  EXPECT_GE(wall, 19.5);  // it cannot run faster than the wall clock
  const auto ls = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--out", dir / "ls"}, 60, "ls");
  ASSERT_EQ(ls.code, 0);
  const auto a = summary(dir / "rt"), b = summary(dir / "ls");
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(num(a, "final_euler_error_deg", i), num(b, "final_euler_error_deg", i), 0.5) << "axis " << i;
  EXPECT_NEAR(num(a, "final_theta_z_deg"), num(b, "final_theta_z_deg"), 0.5);
}

}  // namespace
}  // namespace hil::test
