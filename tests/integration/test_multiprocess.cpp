// The spine end to end: plant, controller and gateway as three processes over DDS.
#include "bus_probe.hpp"
#include "harness.hpp"

#include <cerrno>
#include <regex>
#include <signal.h>

namespace hil::test {
namespace {

const std::string kScenario = source("scenarios/gcmg_roll90.yaml");




// What a test started and left running (an ASSERT returned early) ends with the test,
// one that ignores SIGTERM too; a process the test already reaped is left alone.
TEST(Harness, ProcessesATestLeftRunningEndWithIt) {
  TempDir dir;
  auto polite = start(dir, {"/bin/sleep", "60"}, "polite");
  auto stubborn = start(dir, {"/bin/sh", "-c", "trap '' TERM; sleep 60"}, "stubborn");
  auto reaped = run(dir, {"/bin/true"}, 5, "reaped");
  EXPECT_EQ(reaped.code, 0);
  ASSERT_EQ(::waitpid(polite.pid, nullptr, WNOHANG), 0) << "running before the test's end";
  detail::EndLeftoverProcesses().OnTestEnd(*::testing::UnitTest::GetInstance()->current_test_info());
  for (pid_t p : {polite.pid, stubborn.pid}) {
    errno = 0;
    EXPECT_EQ(::waitpid(p, nullptr, WNOHANG), -1) << "pid " << p << " still a child of the test";
    EXPECT_EQ(errno, ECHILD);
  }
}

TEST(Lockstep, ThreeProcessesReproduceP1AndEqualTheInProcessRun) {
  TempDir dir;
  TestDomain domain;
  const auto dist = run(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--out", dir / "dist"}, 90, "dist");
  ASSERT_EQ(dist.code, 0) << dist.err;
  EXPECT_NE(dist.out.find("Result: gcmg_roll90 (lockstep, 3 processes"), std::string::npos) << dist.out;
  const auto inproc = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--out", dir / "inproc"}, 60, "in");
  ASSERT_EQ(inproc.code, 0) << inproc.err;

  // Distribution changes nothing: the same numbers to the last digit.
  const std::string a = read_file(dir / "dist/timeseries.csv"), b = read_file(dir / "inproc/timeseries.csv");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "timeseries.csv differs between 3 processes and in-process";

  // P1 GCMG figures (Figure 7/8 text; tolerances of the spine issue).
  const auto s = summary(dir / "dist");
  EXPECT_NEAR(num(s, "max_abs_omega_deg_s", 0), 18.7, 0.3);
  EXPECT_NEAR(num(s, "final_euler_error_deg", 0), 0.55, 0.05);
  EXPECT_GT(num(s, "settle_1deg_s"), 17.0);
  EXPECT_LT(num(s, "settle_1deg_s"), 18.6);
  const double paper_gimbals[4] = {2.3, 4.9, 128.5, -54.0};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(num(s, "final_gimbal_deg", i), paper_gimbals[i], 1.0) << "gimbal " << i + 1;
  EXPECT_NEAR(num(s, "final_theta_z_deg"), -90.0, 0.2);
  EXPECT_NEAR(num(s, "min_manipulability_R"), 0.466, 0.005);
  EXPECT_NEAR(num(s, "min_manipulability_R_t_s"), 2.15, 0.02);
  EXPECT_EQ(s["steps"].as<int>(), 2000);
}

TEST(Lockstep, P2Example1WithTorqueDrivenGimbalsPassesItsCheckAndEqualsTheInProcessRun) {
  // The P2 path end to end: constant L_r, SDA with SR as reference, eq. 57 torques on the
  // wire (ActuatorCommand.gimbal_torque_cmd_Nm, ActuatorState.gimbal_torque_Nm) to the
  // torque-driven full-order plant.
  TempDir dir;
  TestDomain domain;
  const std::string p2 = source("scenarios/p2_example1.yaml");
  const auto dist = run(dir, {bin("hil"), "run", p2, "--domain", domain.str(), "--out", dir / "dist"}, 90, "dist");
  ASSERT_EQ(dist.code, 0) << dist.out << dist.err;  // exit 3 if a paper figure missed
  EXPECT_NE(dist.out.find("2 of 2 figures within tolerance"), std::string::npos) << dist.out;
  const auto inproc = run(dir, {bin("hil"), "run", p2, "--in-process", "--out", dir / "inproc"}, 60, "in");
  ASSERT_EQ(inproc.code, 0) << inproc.err;
  const std::string a = read_file(dir / "dist/timeseries.csv"), b = read_file(dir / "inproc/timeseries.csv");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "timeseries.csv differs between 3 processes and in-process";
  EXPECT_NE(a.find("gimbal_torque_cmd_1_Nm"), std::string::npos);
  EXPECT_EQ(summary(dir / "dist")["steps"].as<int>(), 2000);
}

TEST(Lockstep, StartOrderDoesNotChangeTheResult) {
  TempDir dir;
  TestDomain domain;
  const auto rev = run(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--reverse-start", "--out", dir / "rev"}, 90);
  ASSERT_EQ(rev.code, 0) << rev.err;
  const auto inproc = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--out", dir / "in"}, 60, "in");
  ASSERT_EQ(inproc.code, 0);
  EXPECT_TRUE(read_file(dir / "rev/timeseries.csv") == read_file(dir / "in/timeseries.csv"));
}

TEST(Lockstep, ProcessesStartedByHandFindEachOther) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  // One after the other, each joining a bus where the earlier ones already run.
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto gw = start(dir, {bin("hil-gateway"), "--config", kScenario}, "gw");
  ASSERT_TRUE(probe.heard("gateway")) << read_file(dir / "gw.err");
  auto pl = start(dir, {bin("hil-plant"), "--config", kScenario}, "pl");
  ASSERT_TRUE(probe.heard("plant")) << read_file(dir / "pl.err");
  auto ct = start(dir, {bin("hil-controller"), "--config", kScenario}, "ct");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rp = wait(dir, pl, "pl", 60), rc = wait(dir, ct, "ct", 20), rg = wait(dir, gw, "gw", 20);
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(rc.code, 0) << rc.err;
  EXPECT_EQ(rg.code, 0) << rg.err;
}

// How a bench replaces one process: each is started with a file of only its own sections.
TEST(Lockstep, EachProcessRunsFromItsOwnFile) {
  TempDir dir;
  TestDomain domain;
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto ct = start(dir, {bin("hil-controller"), "--config", source("scenarios/split/controller.yaml")}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", source("scenarios/split/gateway.yaml")}, "gw");
  auto pl = start(dir, {bin("hil-plant"), "--config", source("scenarios/split/plant.yaml")}, "pl");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rp = wait(dir, pl, "pl", 60), rc = wait(dir, ct, "ct", 20), rg = wait(dir, gw, "gw", 20);
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(rc.code, 0) << rc.err;
  EXPECT_EQ(rg.code, 0) << rg.err;
}

// A process that stops answering in lockstep is named in a clear error.
void silent_peer(const std::string& victim) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  const auto file = write_scenario(dir, "long.yaml",
                                   {{"duration_s: 20.0", "duration_s: 600.0"}, {"step_timeout_s: 5.0", "step_timeout_s: 2.0"}});
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file}, "pl");
  auto ct = start(dir, {bin("hil-controller"), "--config", file}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  // The run is going (60000 steps take far longer than the test).
  ASSERT_TRUE(probe.reached("plant", 100)) << read_file(dir / "pl.err");
  runner::Child& v = victim == "controller" ? ct : gw;
  ASSERT_FALSE(runner::poll(v)) << victim << " ended early";
  ::kill(v.pid, SIGSTOP);
  const auto rp = wait(dir, pl, "pl", 20);
  ::kill(v.pid, SIGCONT);
  EXPECT_EQ(rp.code, 2) << rp.err;
  EXPECT_NE(rp.err.find(victim + " did not answer step"), std::string::npos) << rp.err;
  EXPECT_NE(rp.err.find("within 2 s"), std::string::npos) << rp.err;
  // The survivors see the plant's failure and end too.
  const auto rc = wait(dir, ct, "ct", 20), rg = wait(dir, gw, "gw", 20);
  EXPECT_FALSE(rc.timed_out);
  EXPECT_FALSE(rg.timed_out);
}

TEST(Lockstep, SilentControllerIsNamed) { silent_peer("controller"); }
TEST(Lockstep, SilentGatewayIsNamed) { silent_peer("gateway"); }

TEST(HilRun, InterruptEndsEveryProcess) {
  TempDir dir;
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"}});
  TestDomain domain;
  BusProbe probe(domain.id(), "hilrun");
  auto c = start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--partition", "hilrun", "--out", dir / "out"}, "run");
  const auto pids = wait_for_children(dir, "run");
  ASSERT_EQ(pids.size(), 3u);
  ASSERT_TRUE(probe.reached("plant", 10)) << read_file(dir / "run.err");
  ::kill(c.pid, SIGINT);
  const auto r = wait(dir, c, "run", 15);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.code, 130) << r.err;
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "orphan pid " << p;
  // What ran is kept, and marked for what it is.
  const auto s = summary(dir / "out");
  EXPECT_EQ(s["verdict"]["status"].as<std::string>(), "interrupted");
  EXPECT_FALSE(s["verdict"]["complete"].as<bool>());
  EXPECT_GE(s["steps"].as<int>(), 10);
  EXPECT_GE(csv_rows(dir / "out/timeseries.csv"), 11u);
}

TEST(HilRun, DeadControllerStopsTheRun) {
  TempDir dir;
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"}});
  TestDomain domain;
  BusProbe probe(domain.id(), "hilrun");
  auto c = start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--partition", "hilrun", "--out", dir / "out"}, "run");
  const auto pids = wait_for_children(dir, "run");
  ASSERT_EQ(pids.size(), 3u);
  ASSERT_TRUE(probe.reached("plant", 10)) << read_file(dir / "run.err");
  ::kill(pids[1], SIGKILL);  // started in the order plant, controller, gateway
  const auto r = wait(dir, c, "run", 20);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("hil run: failed: hil-controller (pid " + std::to_string(pids[1]) + ") was killed by SIGKILL"),
            std::string::npos)
      << r.err;
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "orphan pid " << p;
  const auto s = summary(dir / "out");
  EXPECT_EQ(s["verdict"]["status"].as<std::string>(), "failed");
  EXPECT_EQ(s["verdict"]["exit_code"].as<int>(), 2);
  EXPECT_NE(s["verdict"]["reason"].as<std::string>().find("hil-controller"), std::string::npos);
  EXPECT_GE(csv_rows(dir / "out/timeseries.csv"), 11u);
  EXPECT_NE(read_file(dir / "out/logs/hil-plant.log").find("hil-plant: ready"), std::string::npos);
}

}  // namespace
}  // namespace hil::test
