// Real-time clock mode: every process on its own wall-clock period. Runs alone
// (RUN_SERIAL): it measures wall time and shares no CPU with other tests.
#include "harness.hpp"

#include <algorithm>
#include <map>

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

// A controller slower than the plant and a gateway slower than the controller keep their
// own periods: their inputs come more than once per period, and the loops act on the
// newest without running at their inputs' rate. Counted periods, not timings: at 50 and
// 25 Hz for 4 s about 200 and 100 (at the inputs' rates they would be 400 and 200).
TEST(Realtime, LoopsSlowerThanTheirInputsKeepTheirPeriods) {
  TempDir dir;
  TestDomain domain;
  const auto file = write_scenario(
      dir, "slow.yaml",
      {{"  clock: lockstep            # lockstep | realtime",
        "  clock: realtime\n  controller_period_s: 0.02\n  gateway_period_s: 0.04"},
       {"duration_s: 20.0 ", "duration_s: 4.0 "}});
  const auto rt = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rt"}, 60, "rt");
  ASSERT_EQ(rt.code, 0) << rt.out << rt.err;
  const auto a = summary(dir / "rt");
  std::map<std::string, double> periods;
  for (const auto& t : a["health"]["timing"]) periods[t["process"].as<std::string>()] = t["period"]["count"].as<double>();
  std::printf("periods in 4 s: plant %.0f, controller %.0f, gateway %.0f\n", periods["plant"], periods["controller"],
              periods["gateway"]);
  EXPECT_GT(periods["plant"], 300);
  EXPECT_LT(periods["controller"], 300) << "the controller ran at the plant's rate";
  EXPECT_GT(periods["controller"], 100);
  EXPECT_LT(periods["gateway"], 150) << "the gateway ran at the controller's rate";
  EXPECT_GT(periods["gateway"], 50);
}

// At 1 kHz states come faster than any wait of the run's recorder: the rows still hold the
// gateway's answers (and the controller's statuses) that came for them. A loop is free to
// drop a period now and then on a busy machine, so most rows, not all (a recorder that took
// states only while they kept coming filled about one row in ten).
TEST(Realtime, AtOneKilohertzTheRowsHoldTheAnswersThatCame) {
  TempDir dir;
  TestDomain domain;
  const auto file = write_scenario(dir, "p2.yaml",
                                   {{"  clock: lockstep", "  clock: realtime"}, {"duration_s: 2.0 ", "duration_s: 1.0 "}},
                                   source("scenarios/p2_example1.yaml"));
  const auto rt = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rt"}, 60, "rt");
  ASSERT_EQ(rt.code, 0) << rt.out << rt.err;
  const auto csv = dir / "rt/timeseries.csv";
  const auto accepted = csv_cells(csv, "commands_accepted"), manip = csv_cells(csv, "manipulability");
  ASSERT_EQ(accepted.size(), 1001u);
  auto filled = [](const std::vector<std::string>& v) {
    return std::count_if(v.begin(), v.end(), [](const std::string& c) { return !c.empty(); });
  };
  std::printf("rows with the gateway's answer: %ld of %zu\n", static_cast<long>(filled(accepted)), accepted.size());
  EXPECT_GT(filled(accepted), 700) << "the gateway's answers were dropped";
  EXPECT_GT(filled(manip), 700) << "the controller's statuses were dropped";
}

// run.time_scale: the plant's clock runs faster or slower than the wall clock and the
// controller and the gateway follow it (hil/clock); the result is the wall-clock one.
TEST(Realtime, ATimeScaleRunsThePlantsClockAndTheOthersFollowIt) {
  TempDir dir;
  TestDomain domain;
  auto scenario = [&](const std::string& name, const std::string& scale, const std::string& duration) {
    return write_scenario(dir, name, {{"  clock: lockstep            # lockstep | realtime", "  clock: realtime\n  time_scale: " + scale},
                                      {"duration_s: 20.0 ", "duration_s: " + duration + " "}});
  };
  const auto fast = run(dir, {bin("hil"), "run", scenario("x4.yaml", "4", "20.0"), "--domain", domain.str(), "--out", dir / "x4"}, 60, "x4");
  ASSERT_EQ(fast.code, 0) << fast.out << fast.err;
  EXPECT_NE(fast.out.find("realtime at 4x, 3 processes"), std::string::npos) << fast.out;
  const auto a = summary(dir / "x4");
  const double wall = num(a["health"]["wall"], "stepping_s");
  EXPECT_GE(wall, 20.0 / 4 * 0.99) << "the plant's clock runs at 4x, not faster";
  EXPECT_LT(wall, 15.0) << "at 4x, 20 s of simulated time is no 20 s of wall time";
  const auto ls = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--out", dir / "ls"}, 60, "ls");
  ASSERT_EQ(ls.code, 0);
  const auto b = summary(dir / "ls");
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(num(a, "final_euler_error_deg", i), num(b, "final_euler_error_deg", i), 0.5) << "axis " << i;
  EXPECT_NEAR(num(a, "final_theta_z_deg"), num(b, "final_theta_z_deg"), 0.5);
  // The followers' periods are the plant's: 2000 of them, a quarter of 10 ms on the wall
  // (a wall schedule would make them 10 ms).
  for (const auto& t : a["health"]["timing"]) {
    const std::string who = t["process"].as<std::string>();
    EXPECT_GT(t["period"]["count"].as<double>(), 1500) << who;
    EXPECT_LT(t["period"]["p50_s"].as<double>(), 0.0075) << who;
  }
  EXPECT_GT(num(a["health"], "commands_accepted"), 1900) << "the periods answered";

  const auto slow = run(dir, {bin("hil"), "run", scenario("half.yaml", "0.5", "1.5"), "--domain", domain.str(), "--out", dir / "half"}, 60, "half");
  ASSERT_EQ(slow.code, 0) << slow.out << slow.err;
  EXPECT_GE(num(summary(dir / "half")["health"]["wall"], "stepping_s"), 1.5 / 0.5 * 0.99);

  // As fast as possible: the plant does not wait for the wall clock; what the others
  // could not follow is reported, never hidden.
  const auto asap = run(dir, {bin("hil"), "run", scenario("asap.yaml", "0", "20.0"), "--domain", domain.str(), "--out", dir / "asap"}, 60, "asap");
  EXPECT_NE(asap.out.find("realtime as fast as possible, 3 processes"), std::string::npos) << asap.out;
  EXPECT_EQ(csv_rows(dir / "asap/timeseries.csv"), 2001u);
  EXPECT_LT(num(summary(dir / "asap")["health"]["wall"], "stepping_s"), 10.0);
  if (asap.code != 0) {
    EXPECT_EQ(asap.code, 4) << asap.out << asap.err;
    EXPECT_NE(asap.out.find("SAFE"), std::string::npos) << asap.out;
  }
}

// Drives on a bus move in wall time: a scaled run with them is refused before anything starts.
TEST(Realtime, ATimeScaleWithDrivesOnABusIsRefused) {
  TempDir dir;
  std::string text = read_file(source("scenarios/gcmg_roll90_modbus.yaml"));
  const std::string from = "  clock: lockstep";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "  time_scale: 2\n  clock: realtime");
  const std::string file = dir / "bus.yaml";
  std::ofstream(file) << text;
  const auto r = run(dir, {bin("hil"), "run", file, "--out", dir / "bus"}, 30, "bus");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("run.time_scale"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gateway.backend modbus"), std::string::npos) << r.err;
}

// run.scheduling with a priority: each process's loop thread at SCHED_FIFO, and its other
// threads (Fast DDS's receive and event threads) one below it, each said on the process's
// line; where the system refuses, a warning names the key instead (never silence).
TEST(Realtime, AScheduledLoopRaisesItsFastDdsThreadsOrSaysWhyNot) {
  TempDir dir;
  TestDomain domain;
  const std::string file =
      write_scenario(dir, "fifo.yaml", {{"  clock: lockstep            # lockstep | realtime",
                                         "  clock: realtime\n  scheduling: {priority: 10}"},
                                        {"duration_s: 20.0 ", "duration_s: 4.0 "}});
  const std::string partition = "fifo" + domain.str();
  auto child = start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--partition", partition, "--out", dir / "fifo",
                           "--no-check"},
                     "fifo");
  // Once every loop has asked (its line or its warning), `hil status` shows what it got.
  auto asked = [&] {
    const std::string err = read_file(dir / "fifo.err");
    int n = 0;
    for (const std::string who : {"plant", "controller", "gateway"})
      n += err.find("hil-" + who + ": realtime loop: ") != std::string::npos ||
           err.find("hil-" + who + ": warning: run.scheduling") != std::string::npos;
    return n == 3;
  };
  for (int i = 0; i < 1000 && !asked() && !runner::poll(child); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const auto status =
      run(dir, {bin("hil"), "status", "--once", "--wait", "1.5", "--domain", domain.str(), "--partition", partition}, 20, "status");
  const auto r = wait(dir, child, "fifo", 60);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  ASSERT_NE(status.out.find("scheduling"), std::string::npos) << status.out << status.err;
  for (const std::string who : {"plant", "controller", "gateway"}) {
    const std::string line = status.out.substr(status.out.rfind("\n" + who + " ") + 1);
    const std::string mine = line.substr(0, line.find('\n'));
    EXPECT_TRUE(mine.find("SCHED_FIFO 10, ") != std::string::npos ||
                mine.find("refused (see the log): run.scheduling.priority 10") != std::string::npos)
        << who << ": " << status.out;
  }
  for (const std::string who : {"plant", "controller", "gateway"}) {
    const std::string line = "hil-" + who + ": realtime loop: SCHED_FIFO 10, ";
    const auto at = r.err.find(line);
    const bool refused = r.err.find("hil-" + who + ": warning: run.scheduling.priority 10: SCHED_FIFO refused") !=
                         std::string::npos;
    ASSERT_TRUE(at != std::string::npos || refused) << who << ":\n" << r.err;
    if (at == std::string::npos) continue;
    // "N other threads SCHED_FIFO 9": Fast DDS started some before the loop asked.
    const std::string rest = r.err.substr(at + line.size(), r.err.find('\n', at) - at - line.size());
    EXPECT_NE(rest.find(" other threads SCHED_FIFO 9"), std::string::npos) << who << ": " << rest;
    EXPECT_GE(std::atoi(rest.c_str()), 2) << who << ": " << rest;
  }
  // The summary says what each loop got (from its heartbeat), the same text or the refusal.
  const auto timing = summary(dir / "fifo")["health"]["timing"];
  ASSERT_EQ(timing.size(), 3u);
  for (const auto& t : timing) {
    const std::string got = t["scheduling"].as<std::string>();
    const bool applied = got.rfind("SCHED_FIFO 10, ", 0) == 0 && got.find(" other threads SCHED_FIFO 9") != std::string::npos;
    const bool refused = got.find("refused (see the log): ") != std::string::npos &&
                         got.find("run.scheduling.priority 10") != std::string::npos;
    EXPECT_TRUE(applied || refused) << t["process"].as<std::string>() << ": " << got;
  }
  EXPECT_NE(r.out.find("  scheduling"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace hil::test
