// Deployment: a partition mismatch named by the start handshake, roles left to processes
// started elsewhere (hil run --external), passive peers admitted into the handshake
// (hil run --peer). Real executables on private domains, loopback only.
#include "bus_probe.hpp"
#include "harness.hpp"

#include "hil/dds/service.hpp"

#include <unistd.h>

#include <atomic>

namespace hil::test {
namespace {

const std::string kScenario = source("scenarios/gcmg_roll90.yaml");

std::string host() {
  char b[256] = {0};
  ::gethostname(b, sizeof b - 1);
  return b;
}

/// The P1 scenario with a short start timeout.
std::string quick_start(const TempDir& dir, const std::string& timeout = "4.0") {
  return write_scenario(dir, "p1.yaml", {{"start_timeout_s: 30.0", "start_timeout_s: " + timeout}});
}

TEST(Deploy, PartitionMismatchIsNamedWithinTheStartTimeout) {
  // A controller on another bench's partition: both are discovered, nothing matches, and
  // each side says who is where instead of waiting in silence.
  TempDir dir;
  TestDomain domain;
  const std::string sc = quick_start(dir);
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto ct = start(dir, {bin("hil-controller"), "--config", sc, "--peers", "controller,gateway", "--partition", "bench-b"}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", sc, "--peers", "controller,gateway", "--partition", "bench-a"}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rg = wait(dir, gw, "gw", 30), rc = wait(dir, ct, "ct", 30);
  EXPECT_EQ(rg.code, 2) << rg.err;
  EXPECT_NE(rg.err.find("peers not ready after 4 s on domain " + domain.str() + ", partition bench-a"), std::string::npos)
      << rg.err;
  EXPECT_NE(rg.err.find("controller (host " + host() + ", pid " + std::to_string(ct.pid) +
                        ") publishes hil/actuator_command on partition 'bench-b' but this gateway is on 'bench-a'"),
            std::string::npos)
      << rg.err;
  EXPECT_EQ(rc.code, 2) << rc.err;
  EXPECT_NE(rc.err.find("gateway (host " + host() + ", pid " + std::to_string(gw.pid) +
                        ") reads hil/actuator_command on partition 'bench-a' but this controller is on 'bench-b'"),
            std::string::npos)
      << rc.err;
}

TEST(Deploy, AnExternalRoleThatNeverComesIsNamed) {
  TempDir dir;
  TestDomain domain;
  const std::string sc = quick_start(dir, "3.0");
  const auto r = run(dir, {bin("hil"), "run", sc, "--domain", domain.str(), "--external", "gateway", "--out", dir / "out"},
                     40, "run");
  EXPECT_EQ(r.code, 2) << r.err;
  // hil run says how to start it, then who never came.
  EXPECT_NE(r.err.find("hil run: waiting for the external gateway (start it with: HIL_DOMAIN_ID=" + domain.str() +
                       " hil-gateway --config FILE --peers plant,controller,gateway,recorder --partition bench0)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("gateway (started elsewhere) never joined within 3 s on domain " + domain.str() +
                       ", partition bench0"),
            std::string::npos)
      << r.err;
  // Only plant and controller were started.
  EXPECT_NE(r.err.find("hil run: started hil-plant (pid"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("hil-gateway (pid"), std::string::npos) << r.err;
}

TEST(Deploy, AnExternalGatewayJoinsAndTheRunEqualsTheInProcessOne) {
  TempDir dir;
  TestDomain domain;
  auto run_ = start(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--external", "gateway", "--out",
                          dir / "ext"},
                    "run");
  // Started later and elsewhere, as hil run says.
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto gw = start(dir, {bin("hil-gateway"), "--config", source("scenarios/split/gateway.yaml"), "--peers",
                        "plant,controller,gateway,recorder", "--partition", "bench0"},
                  "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto r = wait(dir, run_, "run", 90), g = wait(dir, gw, "gw", 20);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(g.code, 0) << g.err;
  const auto in = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--out", dir / "in"}, 60, "in");
  ASSERT_EQ(in.code, 0) << in.err;
  const std::string a = read_file(dir / "ext/timeseries.csv");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == read_file(dir / "in/timeseries.csv")) << "timeseries.csv differs with an external gateway";
}

TEST(Deploy, APassivePeerThatNeverComesHoldsTheStartAndIsNamed) {
  TempDir dir;
  TestDomain domain;
  const std::string sc = quick_start(dir, "3.0");
  const auto r = run(dir, {bin("hil"), "run", sc, "--domain", domain.str(), "--peer", "monitor", "--out", dir / "out"}, 40,
                     "run");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("monitor (started elsewhere) never joined within 3 s"), std::string::npos) << r.err;
}

TEST(Deploy, AnAdmittedMonitorGetsEveryStepFromStepZero) {
  // A monitor in the handshake: the writers wait for it, so it misses nothing.
  TempDir dir;
  TestDomain domain;
  dds::DdsConfig cfg;
  cfg.domain_id = domain.id();
  cfg.partition = "bench0";
  dds::Participant part(cfg, {"monitor", dds::Role::kMonitor});
  auto states = part.reader<hil::PlantState>(dds::Qos::kStream);
  auto cmds = part.reader<hil::ActuatorCommand>(dds::Qos::kStream);
  auto acts = part.reader<hil::ActuatorState>(dds::Qos::kStream);
  auto status = part.reader<hil::ControllerStatus>(dds::Qos::kStream);
  RunConfig run_cfg;
  dds::Service svc(part, run_cfg, {"plant", "controller", "gateway", "recorder", "monitor"});
  auto run_ = start(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--peer", "monitor", "--out", dir / "mon"},
                    "run");
  std::uint64_t first = ~0ull, count = 0;
  bool final_seen = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!final_seen && std::chrono::steady_clock::now() < deadline) {
    std::string clash;
    svc.handshake_round(false, &clash);
    hil::PlantState s;
    while (states->take(s, std::chrono::milliseconds(2))) {
      if (count++ == 0) first = s.header().step();
      final_seen = final_seen || s.final_sample();
    }
    hil::ActuatorCommand c;
    while (cmds->take(c)) {
    }
    hil::ActuatorState a;
    while (acts->take(a)) {
    }
    hil::ControllerStatus st;
    while (status->take(st)) {
    }
  }
  svc.health().set_state(dds::ProcessState::kFinished);
  const auto r = wait(dir, run_, "run", 60);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(final_seen);
  EXPECT_EQ(first, 0u);
  EXPECT_EQ(count, 2001u);
}

TEST(Deploy, ExternalAndPeerNamesAreChecked) {
  TempDir dir;
  const auto a = run(dir, {bin("hil"), "run", kScenario, "--external", "plant,plant"}, 20, "a");
  EXPECT_EQ(a.code, 64);
  EXPECT_NE(a.err.find("--external: 'plant' given twice"), std::string::npos) << a.err;
  const auto b = run(dir, {bin("hil"), "run", kScenario, "--peer", "controller-2"}, 20, "b");
  EXPECT_EQ(b.code, 64);
  EXPECT_NE(b.err.find("--peer: expected a passive process name (monitor, monitor-NAME, recorder-NAME), found "
                       "'controller-2'"),
            std::string::npos)
      << b.err;
  const auto c = run(dir, {bin("hil"), "run", kScenario, "--external", "recorder"}, 20, "c");
  EXPECT_EQ(c.code, 64);
  const auto d = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--external", "gateway"}, 20, "d");
  EXPECT_EQ(d.code, 64);
}

}  // namespace
}  // namespace hil::test
