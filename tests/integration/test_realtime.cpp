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

  // The run reports its own timing: each process's measured period and, at the plant,
  // the closed-loop latency, as distributions (values are not asserted: CI is noisy).
  const auto timing = a["health"]["timing"];
  ASSERT_EQ(timing.size(), 3u);
  for (const auto& t : timing) {
    const std::string who = t["process"].as<std::string>();
    ASSERT_TRUE(t["period"].IsMap()) << who;
    EXPECT_GT(t["period"]["count"].as<double>(), 1000) << who;
    EXPECT_GT(t["period"]["p50_s"].as<double>(), 0.0) << who;
    EXPECT_LE(t["period"]["p50_s"].as<double>(), t["period"]["p99_s"].as<double>()) << who;
    EXPECT_LE(t["period"]["p99_s"].as<double>(), t["period"]["max_s"].as<double>()) << who;
    EXPECT_TRUE(t["missed_deadlines"].IsScalar()) << who;
    if (who == "plant") {
      ASSERT_TRUE(t["closed_loop_latency"].IsMap());
      EXPECT_GT(t["closed_loop_latency"]["count"].as<double>(), 1000);
      EXPECT_GT(t["closed_loop_latency"]["p50_s"].as<double>(), 0.0);
    } else {
      EXPECT_TRUE(t["closed_loop_latency"].IsNull()) << who;
    }
  }
  EXPECT_NE(rt.out.find("closed loop"), std::string::npos) << rt.out;
  // Lockstep has no periods.
  const auto ls3 = run(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--out", dir / "ls3"}, 60, "ls3");
  ASSERT_EQ(ls3.code, 0) << ls3.err;
  for (const auto& t : summary(dir / "ls3")["health"]["timing"]) EXPECT_TRUE(t["period"].IsNull());
}

}  // namespace
}  // namespace hil::test
