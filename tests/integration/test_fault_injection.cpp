// Fault injection at the level a user sees: `hil run` of the P1 scenario while one of its
// processes is killed (SIGKILL) or stopped (SIGSTOP), in lockstep and in realtime. Each case
// asserts the exit code, the one-line reason naming the process, and what was kept (the
// summary's verdict and the rows written before the fault). None may exit 0.
#include "bus_probe.hpp"
#include "harness.hpp"

#include <cerrno>
#include <cstring>
#include <regex>
#include <signal.h>
#include <sys/mount.h>

namespace hil::test {
namespace {




struct Case {
  const char* role;  ///< plant | controller | gateway
  int sig;           ///< SIGKILL | SIGSTOP
  bool realtime;
};

std::string name_of(const ::testing::TestParamInfo<Case>& i) {
  return std::string(i.param.realtime ? "Realtime" : "Lockstep") + "_" + (i.param.sig == SIGKILL ? "Kill" : "Stop") +
         "_" + i.param.role;
}

int index_of(const std::string& role) { return role == "plant" ? 0 : role == "controller" ? 1 : 2; }

class ProcessFault : public ::testing::TestWithParam<Case> {};

TEST_P(ProcessFault, NeverExitsZeroAndNamesTheProcess) {
  const Case c = GetParam();
  TempDir dir;
  // Long enough that the fault lands mid-run; a short step timeout so a stopped peer is
  // noticed within a second in lockstep.
  const auto file = write_scenario(dir, "fault.yaml",
                                   {{"duration_s: 20.0", c.realtime ? "duration_s: 8.0" : "duration_s: 600.0"},
                                    {"step_timeout_s: 5.0", "step_timeout_s: 1.0"}});
  TestDomain domain;
  BusProbe probe(domain.id(), "fault");
  std::vector<std::string> argv = {bin("hil"), "run", file, "--domain", domain.str(), "--partition", "fault",
                                   "--out", dir / "out"};
  if (c.realtime) argv.insert(argv.end(), {"--clock", "realtime"});
  auto run = start(dir, argv, "run");
  const auto pids = wait_for_children(dir, "run");
  ASSERT_EQ(pids.size(), 3u) << read_file(dir / "run.err");
  // Mid-run: the plant has stepped (lockstep: step 50; realtime: 1 s of 8).
  ASSERT_TRUE(probe.reached("plant", c.realtime ? 100 : 50, 30)) << read_file(dir / "run.err");
  const pid_t victim = pids[index_of(c.role)];
  ::kill(victim, c.sig);
  if (c.sig == SIGSTOP && c.realtime) {
    // A stall, not a death: the process comes back after 3 s, as a hung bench computer
    // might. The 3 s are the fault's length, not a wait for an event.
    std::this_thread::sleep_for(std::chrono::seconds(3));
    ::kill(victim, SIGCONT);
  }
  const auto r = wait(dir, run, "run", 60);
  ASSERT_FALSE(r.timed_out) << r.err;
  const std::string exe = std::string("hil-") + c.role;

  // Never 0; the reason names the process that caused it.
  EXPECT_NE(r.code, 0) << r.out << r.err;
  if (c.sig == SIGKILL) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("hil run: failed: " + exe + " (pid " + std::to_string(victim) + ") was killed by SIGKILL"),
              std::string::npos)
        << r.err;
  } else if (!c.realtime) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("hil run: failed: " + exe + " (pid " + std::to_string(victim) + ") stopped responding"),
              std::string::npos)
        << r.err;
  } else {
    // A realtime stall the bench survived is unhealthy (4) or, if a peer gave up, failed (2).
    EXPECT_TRUE(r.code == 4 || r.code == 2) << r.code << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.role), std::string::npos) << r.err;
  }
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "orphan pid " << p;

  // What ran is kept and marked for what it was.
  const auto s = summary(dir / "out");
  const std::string status = s["verdict"]["status"].as<std::string>();
  EXPECT_NE(status, "ok");
  EXPECT_NE(status, "running");
  EXPECT_EQ(s["verdict"]["exit_code"].as<int>(), r.code);
  EXPECT_NE(s["verdict"]["reason"].as<std::string>().find(c.role), std::string::npos) << s["verdict"]["reason"];
  EXPECT_GE(csv_rows(dir / "out/timeseries.csv"), 40u);
}

INSTANTIATE_TEST_SUITE_P(Signals, ProcessFault,
                         ::testing::Values(Case{"plant", SIGKILL, false}, Case{"controller", SIGKILL, false},
                                           Case{"gateway", SIGKILL, false}, Case{"plant", SIGSTOP, false},
                                           Case{"controller", SIGSTOP, false}, Case{"gateway", SIGSTOP, false},
                                           Case{"plant", SIGKILL, true}, Case{"controller", SIGKILL, true},
                                           Case{"gateway", SIGKILL, true}, Case{"plant", SIGSTOP, true},
                                           Case{"controller", SIGSTOP, true}, Case{"gateway", SIGSTOP, true}),
                         name_of);

// A fault-injection scenario declares the episode it expects: it passes only if exactly
// that happens; the same run without the declaration is unhealthy (exit 4), and with
// another expected start it fails naming the episode.
TEST(DeclaredFaults, ADeclaredEpisodePassesOthersAreUnhealthy) {
  TempDir dir;
  const std::string file = source("scenarios/faults/drive_error_at_5s.yaml");
  const std::string text = read_file(file);
  const auto declared = run(dir, {bin("hil"), "run", file, "--in-process", "--out", dir / "declared"}, 60, "declared");
  EXPECT_EQ(declared.code, 0) << declared.out << declared.err;
  EXPECT_NE(declared.out.find("SAFE                              from 5.01 s"), std::string::npos) << declared.out;

  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    std::ofstream(dir / name) << t;
    return run(dir, {bin("hil"), "run", dir / name, "--in-process", "--out", dir / (name + ".run")}, 60, name);
  };
  const auto undeclared = variant("undeclared.yaml", text.substr(text.find("  health:")), "");
  EXPECT_EQ(undeclared.code, 4) << undeclared.err;
  EXPECT_NE(undeclared.err.find("the gateway was SAFE from 5.01 s"), std::string::npos) << undeclared.err;
  EXPECT_NE(undeclared.err.find("gimbal drive 2"), std::string::npos) << undeclared.err;
  EXPECT_EQ(summary(dir / "undeclared.yaml.run")["verdict"]["status"].as<std::string>(), "unhealthy");

  const auto elsewhen = variant("elsewhen.yaml", "from_s: [5.0, 5.02]", "from_s: [7.0, 7.5]");
  EXPECT_EQ(elsewhen.code, 4) << elsewhen.err;
  EXPECT_NE(elsewhen.err.find("was expected to start within [7.00, 7.50] s"), std::string::npos) << elsewhen.err;
}

// A disk that fills during the run: the run says the output is incomplete (6), names the
// file, and keeps what fitted. Needs a tmpfs of its own (root, as in CI).
TEST(OutputFault, AFullDiskIsReportedWithWhatWasKept) {
  TempDir dir;
  const std::string mnt = dir / "small";
  std::filesystem::create_directory(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "): run as root to test a full disk";
  TestDomain domain;
  const auto r = run(dir, {bin("hil"), "run", source("scenarios/gcmg_roll90.yaml"), "--domain", domain.str(), "--out", mnt + "/out"},
                     120, "full");
  EXPECT_EQ(r.code, 6) << r.out << r.err;
  EXPECT_NE(r.err.find(mnt + "/out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  // What fitted is there.
  EXPECT_GT(csv_rows(mnt + "/out/timeseries.csv"), 10u);
  ::umount2(mnt.c_str(), MNT_DETACH);
}

// Two runs given the same partition by hand: the second refuses to start, naming the
// first's process; the first is not disturbed.
TEST(BenchesApart, ASecondRunOnTheSamePartitionIsRefusedNamingTheOther) {
  TempDir dir;
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"}});
  TestDomain domain;
  BusProbe probe(domain.id(), "shared");
  auto first = start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--partition", "shared", "--out", dir / "a"}, "a");
  ASSERT_TRUE(probe.reached("plant", 10, 30)) << read_file(dir / "a.err");
  const auto second =
      run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--partition", "shared", "--out", dir / "b"}, 60, "b");
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_NE(second.err.find("pid"), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("shared"), std::string::npos) << second.err;
  // The first run still steps.
  hil::Heartbeat hb;
  probe.table().poll();
  ASSERT_TRUE(probe.table().get("plant", hb));
  EXPECT_TRUE(probe.reached("plant", hb.last_step() + 20, 10));
  ::kill(first.pid, SIGINT);
  const auto a = wait(dir, first, "a", 20);
  EXPECT_EQ(a.code, 130) << a.err;
}

// Sixteen users on one domain, each with the default partition: every hil run takes a
// partition of its own, all 64 participants start (the discovery peer range is large
// enough) and each result equals its solo run to the last digit. A 3 s P1 keeps the test
// short. (Twenty-four, 96 participants on 2 cores, do not: docs/fastdds.md#many-participants.)
// Leases longer than any run here: no lease check of a peer fires while the 64 come and go
// (Fast DDS 2.9.1 can abort on one that meets the peer's exit: docs/fastdds.md#lease-check-abort).
TEST(BenchesApart, SixteenConcurrentRunsOnOneDomainEachEqualTheSoloRun) {
  TempDir dir;
  // 90 s to start: ctest runs other suites beside this one on the same two cores.
  const auto file = write_scenario(dir, "short.yaml", {{"duration_s: 20.0", "duration_s: 3.0"},
                                                       {"start_timeout_s: 30.0", "start_timeout_s: 90.0"},
                                                       {"  transport: loopback ",
                                                        "  lease_duration_s: 600\n  recorder_lease_s: 600\n  transport: loopback "}});
  TestDomain domain;
  // --no-check: P1's figures are for the 20 s run.
  const auto solo = run(dir, {bin("hil"), "run", file, "--in-process", "--no-check", "--out", dir / "solo"}, 60, "solo");
  ASSERT_EQ(solo.code, 0) << solo.err;
  const std::string want = read_file(dir / "solo/timeseries.csv");
  ASSERT_GT(want.size(), 1000u);
  constexpr int kRuns = 16;
  std::vector<runner::Child> runs;
  for (int i = 0; i < kRuns; ++i) {
    const std::string tag = "r" + std::to_string(i);
    runs.push_back(start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--no-check", "--out", dir / tag}, tag));
  }
  for (int i = 0; i < kRuns; ++i) {
    const std::string tag = "r" + std::to_string(i);
    const auto r = wait(dir, runs[i], tag, 240);
    EXPECT_FALSE(r.timed_out) << tag;
    EXPECT_EQ(r.code, 0) << tag << ": " << r.err;
    EXPECT_TRUE(read_file(dir / (tag + "/timeseries.csv")) == want) << tag << " differs from the solo run";
  }
}

}  // namespace
}  // namespace hil::test
