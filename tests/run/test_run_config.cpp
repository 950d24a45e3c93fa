// loadDdsConfig and loadRunConfig: the dds and run sections every process reads. No DDS.
#include "hil/config/config.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"

#include <gtest/gtest.h>

#include <sched.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace {

using hil::config::Document;
using hil::config::Issue;

std::optional<Issue> issue_at(const Document& doc, const std::string& key) {
  for (const auto& i : doc.issues())
    if (i.key == key) return i;
  return std::nullopt;
}

std::string all_issues(const Document& doc) {
  std::string s;
  for (const auto& i : doc.issues()) s += i.str() + "\n";
  return s;
}

/// Unsets HIL_DOMAIN_ID for the test and restores it afterwards.
class ddsSection : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("HIL_DOMAIN_ID")) saved_ = v;
    ::unsetenv("HIL_DOMAIN_ID");
  }
  void TearDown() override {
    if (saved_) ::setenv("HIL_DOMAIN_ID", saved_->c_str(), 1);
    else ::unsetenv("HIL_DOMAIN_ID");
  }
  std::optional<std::string> saved_;
};

// ------------------------------------------------------------------ loadDdsConfig

TEST_F(ddsSection, DdsDefaultsWithoutSection) {
  const auto doc = Document::parse("other: 1\n", "defaults.yaml");
  doc.ignore_sections({"other"});
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_EQ(c.domain_id, 42);
  EXPECT_EQ(c.partition, "bench0");
  EXPECT_EQ(c.transport, "loopback");
  EXPECT_TRUE(c.interfaces.empty());
  EXPECT_TRUE(c.peers.empty());
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
}

// With DDS-Security, shared memory beside UDP stalled handshakes in Fast DDS 2.9.1
// (docs/fastdds.md#security-handshake-stall): loopback and network leave it out then.
TEST(ddsTransport, SecuredLoopbackAndNetworkLeaveSharedMemoryOut) {
  hil::dds::DdsConfig c;
  const auto shm = [&](const char* transport, bool secured) {
    c.transport = transport;
    c.security.given = secured;
    return hil::dds::uses_shared_memory(c);
  };
  EXPECT_TRUE(shm("loopback", false));
  EXPECT_FALSE(shm("loopback", true));
  EXPECT_TRUE(shm("network", false));
  EXPECT_FALSE(shm("network", true));
  EXPECT_TRUE(shm("shm", false));
  EXPECT_TRUE(shm("shm", true));  // asked for by name
  EXPECT_FALSE(shm("udp_loopback", false));
  EXPECT_FALSE(shm("udp_loopback", true));
}

TEST_F(ddsSection, DdsSectionIsRead) {
  const auto doc = Document::parse(
      "dds:\n  domain_id: 7\n  partition: rigB\n  transport: network\n"
      "  interfaces: [127.0.0.1]\n  peers: [127.0.0.1]\n  security: off\n",
      "dds.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_EQ(c.domain_id, 7);
  EXPECT_EQ(c.partition, "rigB");
  EXPECT_EQ(c.transport, "network");
  EXPECT_EQ(c.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_EQ(c.peers, std::vector<std::string>{"127.0.0.1"});
  EXPECT_NO_THROW(doc.finish()) << all_issues(doc);
  // Every listed profile is a valid choice.
  for (const char* t : {"loopback", "shm", "udp_loopback"}) {
    const auto d = Document::parse(std::string("dds: {transport: ") + t + "}\n");
    EXPECT_EQ(hil::dds::loadDdsConfig(d.root()).transport, t);
    EXPECT_TRUE(d.issues().empty()) << all_issues(d);
  }
}

TEST_F(ddsSection, DdsBadTransportIsRefused) {
  const auto doc = Document::parse("dds:\n  transport: tcp\n", "bad.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  const auto i = issue_at(doc, "dds.transport");
  ASSERT_TRUE(i) << all_issues(doc);
  EXPECT_EQ(i->file, "bad.yaml");
  EXPECT_NE(i->found.find("tcp"), std::string::npos) << i->str();
  EXPECT_NE(i->expected.find("udp_loopback"), std::string::npos) << i->str();
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  EXPECT_EQ(c.transport, "loopback");  // stays on a valid branch
}

TEST_F(ddsSection, DdsDomainOutOfRangeIsRefused) {
  for (const char* v : {"233", "-1", "1000"}) {
    const auto doc = Document::parse(std::string("dds:\n  domain_id: ") + v + "\n", "bad.yaml");
    hil::dds::loadDdsConfig(doc.root());
    const auto i = issue_at(doc, "dds.domain_id");
    ASSERT_TRUE(i) << v << "\n" << all_issues(doc);
    EXPECT_EQ(i->found, v);
  }
  for (const char* v : {"0", "232"}) {
    const auto doc = Document::parse(std::string("dds:\n  domain_id: ") + v + "\n");
    EXPECT_EQ(hil::dds::loadDdsConfig(doc.root()).domain_id, std::atoi(v));
    EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  }
}

TEST_F(ddsSection, LeaseBelowThreeAnnouncementsIsRefused) {
  for (const char* v : {"2.9", "0", "-1", "3601"}) {
    const auto doc = Document::parse(std::string("dds:\n  lease_duration_s: ") + v + "\n", "bad.yaml");
    hil::dds::loadDdsConfig(doc.root());
    const auto i = issue_at(doc, "dds.lease_duration_s");
    ASSERT_TRUE(i) << v << "\n" << all_issues(doc);
    EXPECT_EQ(i->found, v);
  }
  const auto doc = Document::parse("dds:\n  lease_duration_s: 60\n");
  EXPECT_EQ(hil::dds::loadDdsConfig(doc.root()).lease_duration_s, 60.0);
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  EXPECT_EQ(hil::dds::loadDdsConfig(Document::parse("dds: {}\n").root()).lease_duration_s, 10.0);
  EXPECT_EQ(hil::dds::loadDdsConfig(Document::parse("dds: {}\n").root()).recorder_lease_s, 3.0);
  const auto bad = Document::parse("dds:\n  recorder_lease_s: 0.5\n", "bad.yaml");
  hil::dds::loadDdsConfig(bad.root());
  ASSERT_TRUE(issue_at(bad, "dds.recorder_lease_s")) << all_issues(bad);
}

TEST_F(ddsSection, DdsNetworkWithoutInterfacesIsRefused) {
  const auto doc = Document::parse("dds:\n  transport: network\n", "net.yaml");
  hil::dds::loadDdsConfig(doc.root());
  const auto i = issue_at(doc, "dds.interfaces");
  ASSERT_TRUE(i) << all_issues(doc);
  EXPECT_EQ(i->found, "none");
}

TEST_F(ddsSection, NetworkWithoutSecurityIsRefused) {
  const auto doc = Document::parse("dds:\n  transport: network\n  interfaces: [10.0.0.1]\n  peers: [10.0.0.2]\n", "net.yaml");
  hil::dds::loadDdsConfig(doc.root());
  const auto i = issue_at(doc, "dds.security");
  ASSERT_TRUE(i) << all_issues(doc);
  EXPECT_EQ(i->found, "none");
  EXPECT_NE(i->expected.find("'dds.security: off' written out"), std::string::npos) << i->expected;
}

TEST_F(ddsSection, SecurityOffIsAWordSaidAtEveryStart) {
  const auto doc = Document::parse("dds:\n  transport: network\n  interfaces: [10.0.0.1]\n  peers: [10.0.0.2]\n"
                                   "  security: off\n", "net.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_NO_THROW(doc.finish()) << all_issues(doc);
  EXPECT_TRUE(c.security.off);
  EXPECT_FALSE(c.security.given);
  EXPECT_NE(hil::dds::security_warning(c, "plant").find("hil-plant: warning: dds.security: off on transport network"),
            std::string::npos);
  // Loopback without a dds.security key is as it was: no warning.
  const auto plain = Document::parse("dds: {transport: loopback}\n");
  EXPECT_EQ(hil::dds::security_warning(hil::dds::loadDdsConfig(plain.root()), "plant"), "");
  // Any other word is refused with what is accepted.
  const auto bad = Document::parse("dds:\n  security: none\n", "bad.yaml");
  hil::dds::loadDdsConfig(bad.root());
  const auto i = issue_at(bad, "dds.security");
  ASSERT_TRUE(i) << all_issues(bad);
  EXPECT_EQ(i->found, "'none'");
}

TEST_F(ddsSection, SecurityMappingIsReadWithTheKeystoreBesideTheFile) {
  const auto doc = Document::parse("dds:\n  security: {keystore: keys, identity: controller}\n", "/lab/bench3/controller.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_TRUE(c.security.given);
  EXPECT_EQ(c.security.keystore, "/lab/bench3/keys");
  EXPECT_EQ(c.security.identity, "controller");
  // The files are checked for the identity: this keystore does not exist.
  const auto issues = hil::dds::security_issues(c.security, "controller");
  ASSERT_FALSE(issues.empty());
  EXPECT_EQ(issues.front().key, "dds.security");
  EXPECT_NE(issues.front().found.find("/lab/bench3/keys/"), std::string::npos) << issues.front().found;
  // A mapping without a keystore, and unknown keys in it, are refused.
  const auto none = Document::parse("dds:\n  security: {identity: plant, keys: x}\n", "n.yaml");
  hil::dds::loadDdsConfig(none.root());
  EXPECT_TRUE(issue_at(none, "dds.security.keystore")) << all_issues(none);
  EXPECT_THROW(none.finish(), hil::config::ConfigError);
}

TEST_F(ddsSection, HilDomainIdOverridesTheFile) {
  ::setenv("HIL_DOMAIN_ID", "161", 1);
  const auto doc = Document::parse("dds:\n  domain_id: 7\n");
  EXPECT_EQ(hil::dds::loadDdsConfig(doc.root()).domain_id, 161);
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  // And the default when the file has no dds section.
  const auto none = Document::parse("other: 1\n");
  none.ignore_sections({"other"});
  EXPECT_EQ(hil::dds::loadDdsConfig(none.root()).domain_id, 161);
  ::setenv("HIL_DOMAIN_ID", "0", 1);
  EXPECT_EQ(hil::dds::loadDdsConfig(Document::parse("dds: {domain_id: 7}\n").root()).domain_id, 0);
}

TEST_F(ddsSection, BadHilDomainIdIsRefused) {
  for (const char* v : {"abc", "233", "-1", "12x", "1e2", "99999999999999999999"}) {
    ::setenv("HIL_DOMAIN_ID", v, 1);
    const auto doc = Document::parse("dds:\n  domain_id: 7\n", "env.yaml");
    hil::dds::loadDdsConfig(doc.root());
    const auto i = issue_at(doc, "dds.domain_id");
    ASSERT_TRUE(i) << "HIL_DOMAIN_ID='" << v << "' accepted";
    EXPECT_NE(i->expected.find("HIL_DOMAIN_ID"), std::string::npos) << i->str();
    EXPECT_NE(i->found.find(v), std::string::npos) << i->str();
    EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  }
}

TEST_F(ddsSection, EmptyHilDomainIdIsRefused) {
  // Set but empty (`HIL_DOMAIN_ID= hil run ...`) is not a domain id: it must not
  // silently select domain 0, the default domain of every other DDS application.
  ::setenv("HIL_DOMAIN_ID", "", 1);
  const auto doc = Document::parse("dds:\n  domain_id: 7\n", "env.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_TRUE(issue_at(doc, "dds.domain_id")) << "empty HIL_DOMAIN_ID accepted as domain " << c.domain_id;
}

// ------------------------------------------------------------------ loadRunConfig

TEST(runSection, ReadsEveryKey) {
  const auto doc = Document::parse(
      "run:\n  name: quick\n  clock: realtime\n  dt_s: 0.001\n  duration_s: 0.3\n"
      "  step_timeout_s: 2.5\n  start_timeout_s: 12\n  gateway_period_s: 0.002\n",
      "run.yaml");
  const auto r = hil::loadRunConfig(doc.root());
  EXPECT_NO_THROW(doc.finish()) << all_issues(doc);
  EXPECT_EQ(r.name, "quick");
  EXPECT_EQ(r.clock, hil::ClockMode::kRealtime);
  EXPECT_EQ(r.dt_s, 0.001);
  EXPECT_EQ(r.duration_s, 0.3);
  EXPECT_EQ(r.steps(), 300);  // 0.3 / 0.001 = 299.99999999999994 in doubles
  EXPECT_EQ(r.step_timeout_s, 2.5);
  EXPECT_EQ(r.start_timeout_s, 12.0);
  EXPECT_EQ(r.controller_period_s, 0.001);  // 0: the plant step
  EXPECT_EQ(r.gateway_period_s, 0.002);
}

TEST(runSection, DefaultsAndSteps) {
  const auto doc = Document::parse("run:\n  dt_s: 0.01\n  duration_s: 20\n");
  const auto r = hil::loadRunConfig(doc.root());
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  EXPECT_EQ(r.name, "run");
  EXPECT_EQ(r.clock, hil::ClockMode::kLockstep);
  EXPECT_EQ(r.steps(), 2000);
  EXPECT_EQ(r.step_timeout_s, 5.0);
  EXPECT_EQ(r.start_timeout_s, 30.0);
  EXPECT_EQ(r.controller_period_s, 0.01);
  EXPECT_EQ(r.gateway_period_s, 0.01);
}

TEST(runSection, ZeroDurationIsRefused) {
  // duration_s: 0 used to run nothing and exit 0, which looks like a run that passed.
  const auto zero = Document::parse("run:\n  dt_s: 0.01\n  duration_s: 0\n", "zero.yaml");
  hil::loadRunConfig(zero.root());
  const auto i = issue_at(zero, "run.duration_s");
  ASSERT_TRUE(i) << all_issues(zero);
  EXPECT_EQ(i->file, "zero.yaml");
  EXPECT_EQ(i->expected, "number in (0, 86400] s");
  EXPECT_EQ(i->found, "0");
  // A struct built in code is checked against the same declaration.
  hil::RunConfig r;
  r.duration_s = 0.0;
  const auto issues = hil::check(r);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].str(), "expected number in (0, 86400] s, got 0 (run.duration_s)");
}

TEST(runSection, RequiredKeysAreReported) {
  const auto doc = Document::parse("run:\n  name: x\n", "req.yaml");
  hil::loadRunConfig(doc.root());
  for (const char* key : {"run.dt_s", "run.duration_s"}) {
    const auto i = issue_at(doc, key);
    ASSERT_TRUE(i) << key << "\n" << all_issues(doc);
    EXPECT_EQ(i->found, "missing");
    EXPECT_EQ(i->file, "req.yaml");
  }
  const auto none = Document::parse("other: 1\n", "none.yaml");
  none.ignore_sections({"other"});
  hil::loadRunConfig(none.root());
  const auto i = issue_at(none, "run");
  ASSERT_TRUE(i) << all_issues(none);
  EXPECT_EQ(i->found, "missing");
}

TEST(runSection, DurationThatIsNotAWholeNumberOfStepsIsRefused) {
  for (const char* d : {"0.015", "20.005", "1.0001"}) {
    const auto doc = Document::parse(std::string("run:\n  dt_s: 0.01\n  duration_s: ") + d + "\n");
    hil::loadRunConfig(doc.root());
    const auto i = issue_at(doc, "run.duration_s");
    ASSERT_TRUE(i) << "duration " << d << " accepted\n" << all_issues(doc);
    EXPECT_NE(i->expected.find("whole number"), std::string::npos) << i->str();
  }
}

TEST(runSection, BadValuesAreRefused) {
  const auto doc = Document::parse("run:\n  clock: fast\n  dt_s: 0\n  duration_s: -1\n", "bad.yaml");
  hil::loadRunConfig(doc.root());
  const auto clock = issue_at(doc, "run.clock");
  ASSERT_TRUE(clock) << all_issues(doc);
  EXPECT_NE(clock->found.find("fast"), std::string::npos);
  EXPECT_TRUE(issue_at(doc, "run.dt_s")) << all_issues(doc);
  EXPECT_TRUE(issue_at(doc, "run.duration_s")) << all_issues(doc);
}

}  // namespace

// run.scheduling: read and range-checked; applied to the calling thread when the system
// allows, otherwise a warning that names the key, the reason and what the loop does instead.
TEST(runScheduling, IsReadAndAppliedOrRefusedWithTheReason) {
  const auto doc = Document::parse("run:\n  dt_s: 0.01\n  duration_s: 1\n  scheduling: {priority: 10, dds_threads: false, lock_memory: false, cpu_plant: 0, cpu_gateway: 1000}\n",
                                   "s.yaml");
  const auto r = hil::loadRunConfig(doc.root());
  EXPECT_NO_THROW(doc.finish()) << all_issues(doc);
  EXPECT_EQ(r.scheduling.priority, 10);
  EXPECT_FALSE(r.scheduling.dds_threads);
  EXPECT_TRUE(hil::Scheduling{}.dds_threads);
  EXPECT_EQ(r.scheduling.cpu_of("plant"), 0);
  EXPECT_EQ(r.scheduling.cpu_of("controller"), -1);
  EXPECT_EQ(r.scheduling.cpu_of("monitor"), -1);
  const auto bad = Document::parse("run:\n  dt_s: 0.01\n  duration_s: 1\n  scheduling: {priority: 120}\n", "b.yaml");
  hil::loadRunConfig(bad.root());
  EXPECT_TRUE(issue_at(bad, "run.scheduling.priority")) << all_issues(bad);

  // In a thread of its own, so the test process keeps its scheduler.
  std::thread([&] {
    const int policy_before = ::sched_getscheduler(0);
    // A CPU this host does not have: refused, with the host's CPUs named.
    const hil::SchedulingOutcome got = hil::apply_scheduling(r.scheduling, "gateway");
    const auto w = got.warnings();
    const std::string& applied = got.applied;
    ASSERT_FALSE(w.empty());
    EXPECT_NE(w.front().find("run.scheduling.cpu_gateway 1000 refused: this host has CPUs 0.."), std::string::npos) << w.front();
    // SCHED_FIFO 10: applied (root with CAP_SYS_NICE) or refused with the reason, never silently.
    const bool fifo = ::sched_getscheduler(0) == SCHED_FIFO;
    const bool warned = w.size() == 2 && w[1].find("run.scheduling.priority 10: SCHED_FIFO refused: ") != std::string::npos;
    EXPECT_TRUE(fifo != warned) << "fifo " << fifo << ", warnings: " << w.size();
    EXPECT_EQ(fifo, applied.find("SCHED_FIFO 10") != std::string::npos) << applied;
    // Pinned to CPU 0 as the plant.
    // What a heartbeat carries: the applied, then the refused keys with the values asked.
    ASSERT_FALSE(got.refused.empty());
    EXPECT_EQ(got.refused.front().key, "run.scheduling.cpu_gateway 1000");
    EXPECT_EQ(got.summary(), (applied.empty() ? "" : applied + "; ") + "refused (see the log): run.scheduling.cpu_gateway 1000" +
                                 (warned ? ", run.scheduling.priority 10" : ""));
    hil::Scheduling pin;
    pin.cpu_plant = 0;
    const hil::SchedulingOutcome pinned = hil::apply_scheduling(pin, "plant");
    EXPECT_TRUE(pinned.refused.empty());
    EXPECT_EQ(pinned.applied, "CPU 0");
    EXPECT_EQ(pinned.summary(), "CPU 0");
    EXPECT_EQ(::sched_getcpu(), 0);
    (void)policy_before;
  }).join();
}

// With a priority, the process's other threads (Fast DDS's receive and event threads,
// started before the loop asks) go to SCHED_FIFO one below the loop: checked in a child
// process that starts a thread and then applies the schedule, so this process keeps its own.
TEST(runScheduling, TheOtherThreadsGoOneBelowTheLoop) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::atomic<pid_t> helper{0};
    std::atomic<bool> stop{false};
    std::thread t([&] {
      helper = static_cast<pid_t>(::syscall(SYS_gettid));
      while (!stop) ::usleep(1000);
    });
    while (helper == 0) ::usleep(100);
    hil::Scheduling s;
    s.priority = 10;
    const hil::SchedulingOutcome got = hil::apply_scheduling(s, "plant");
    const auto w = got.warnings();
    const std::string& applied = got.applied;
    int code = 0;
    sched_param p{};
    if (::sched_getscheduler(0) == SCHED_FIFO) {
      // Applied: the other thread is at 9, and *applied says so.
      if (::sched_getscheduler(helper) != SCHED_FIFO || ::sched_getparam(helper, &p) != 0 || p.sched_priority != 9) code = 1;
      else if (applied != "SCHED_FIFO 10, 1 other thread SCHED_FIFO 9") code = 2;
    } else if (w.empty() || w.front().find("SCHED_FIFO refused") == std::string::npos) {
      code = 3;  // neither applied nor refused with the reason
    } else if (::sched_getscheduler(helper) == SCHED_FIFO) {
      code = 4;  // the loop was refused, its helpers must not be raised
    }
    if (code) std::fprintf(stderr, "applied '%s', %zu warnings\n", applied.c_str(), w.size());
    stop = true;
    t.join();
    std::_Exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the other thread not at SCHED_FIFO 9; 2: not said so; 3: silent; 4: raised alone";
}
