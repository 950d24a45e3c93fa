// Bad input never gets through: bad configuration is refused by every process that
// reads it (file, key, expected, found), bad commands are rejected, counted and
// never reach a drive.
#include "harness.hpp"

#include "hil/convert/convert.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"

#include <cmath>
#include <map>

namespace hil::test {
namespace {

struct BadCase {
  const char* name;
  std::vector<std::pair<std::string, std::string>> edits;
  std::vector<std::string> expect;        // every string must appear in stderr
  std::vector<std::string> refused_by;    // executables that read the key
};

// gtest prints a parameter in the test list: the case's name, not its bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

const std::vector<BadCase>& cases() {
  static const std::vector<BadCase> c = {
      {"unknown_key", {{"  kw: 3.0", "  kw: 3.0\n  kpp: 1.0"}},
       {"controller.kpp", "unknown key"}, {"hil", "hil-controller"}},
      {"missing_key", {{"  dt_s: 0.01                 # plant step (P1 Table 1)\n", ""}},
       {"run.dt_s", "missing"}, {"hil", "hil-plant", "hil-controller", "hil-gateway"}},
      {"wrong_type", {{"  kp: 1.6", "  kp: fast"}},
       {"controller.kp", "expected", "number", "'fast'"}, {"hil", "hil-controller"}},
      {"out_of_range", {{"  watchdog_s: 0.1", "  watchdog_s: -1.0"}},
       {"gateway.watchdog_s", "expected", "-1"}, {"hil", "hil-gateway"}},
      {"bad_choice", {{"  backend: sim ", "  backend: simm "}},
       {"gateway.backend", "'simm'"}, {"hil", "hil-gateway"}},
      {"wrong_size", {{"gimbal_deg: [-70.0, 0.0, 75.0, 0.0]", "gimbal_deg: [-70.0, 0.0, 75.0]"}},
       {"initial.gimbal_deg", "found 3"}, {"hil", "hil-plant", "hil-gateway"}},
      {"several_at_once",
       {{"  kw: 3.0", "  kw: 3.0\n  kpp: 1.0"}, {"  kp: 1.6", "  kp: fast"}, {"  watchdog_s: 0.1", "  watchdog_s: -1.0"}},
       {"controller.kpp", "controller.kp:", "gateway.watchdog_s", "3 problems"}, {"hil"}},
      {"syntax_error", {{"  kp: 1.6", "  kp: [1.6"}}, {"line"}, {"hil", "hil-plant", "hil-controller", "hil-gateway"}},
  };
  return c;
}

std::vector<std::string> command(const std::string& exe, const std::string& file, const TestDomain& domain) {
  if (exe == "hil") return {bin("hil"), "run", file, "--domain", domain.str()};
  return {bin(exe), "--config", file};
}

// One test per kind of bad configuration, each run against every process that reads the key.
class BadConfiguration : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfiguration, EveryReaderRefusesWithFileKeyExpectedFound) {
  const BadCase& c = GetParam();
  TempDir dir;
  const auto file = write_scenario(dir, std::string(c.name) + ".yaml", c.edits);
  TestDomain domain;
  for (const auto& exe : c.refused_by) {
    ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
    const auto r = run(dir, command(exe, file, domain), 30, exe);
    ::unsetenv("HIL_DOMAIN_ID");
    EXPECT_EQ(r.code, 1) << exe << ": " << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << exe << " names no file: " << r.err;
    for (const auto& e : c.expect) EXPECT_NE(r.err.find(e), std::string::npos) << exe << " lacks '" << e << "': " << r.err;
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, BadConfiguration, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

TEST(BadConfigurationFile, MissingFileIsRefused) {
  TempDir dir;
  TestDomain domain;
  for (const std::string exe : {"hil", "hil-plant", "hil-controller", "hil-gateway"}) {
    const auto r = run(dir, command(exe, dir / "nope.yaml", domain), 30, exe);
    EXPECT_EQ(r.code, 1) << exe;
    EXPECT_NE(r.err.find("cannot open"), std::string::npos) << exe << ": " << r.err;
  }
}

// The test plays the controller against the real hil-plant and hil-gateway and
// sends every kind of bad command. Each is rejected, counted by reason, and the
// drives go on with the last accepted command: no bad value reaches them.
TEST(BadCommands, RejectedCountedAndNeverReachTheDrives) {
  TempDir dir;
  // A near-ideal servo (the rate steps within nanoseconds) so achieved = commanded.
  const auto file = write_scenario(dir, "short.yaml", {{"duration_s: 20.0", "duration_s: 0.2"},
                                                       {"accel_max_deg_s2: 100000.0", "accel_max_deg_s2: 1.0e12"}});
  TestDomain domain;
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  // The test is the controller and also a recorder: with "recorder" among the peers,
  // the plant and the gateway wait until their writers matched the recorder's
  // readers too, so the recorder misses nothing from step 0.
  const std::string peers = "plant,controller,gateway,recorder";
  auto pl = start(dir, {bin("hil-plant"), "--config", file, "--peers", peers}, "pl");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--peers", peers}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");

  dds::DdsConfig cfg;
  cfg.domain_id = domain.id();
  dds::Participant part(cfg, {"controller", dds::Role::kController});
  auto states = part.reader<hil::PlantState>(dds::Qos::kStream);
  auto commands = part.writer<hil::ActuatorCommand>(dds::Qos::kStream);
  dds::Participant rec(cfg, {"recorder", dds::Role::kRecorder});
  auto recorded_states = rec.reader<hil::PlantState>(dds::Qos::kStream);
  auto actuators = rec.reader<hil::ActuatorState>(dds::Qos::kStream);
  auto recorded_commands = rec.reader<hil::ActuatorCommand>(dds::Qos::kStream);  // a recorder reads every stream
  // The same start handshake as the services: both test participants matched with
  // hil-plant and hil-gateway by identity, then ready; the plant starts step 0 after.
  RunConfig run;
  run.start_timeout_s = 20.0;
  const std::vector<std::string> peer_names = {"plant", "controller", "gateway", "recorder"};
  dds::Service ctl_svc(part, run, peer_names), rec_svc(rec, run, peer_names);
  ASSERT_EQ(ctl_svc.handshake(false), 0) << "no match with hil-plant / hil-gateway";
  ASSERT_EQ(rec_svc.handshake(false), 0) << "no match with hil-plant / hil-gateway";

  const Eigen::Vector4d early(0.1, -0.05, 0.02, 0.0), late(0.2, 0.1, -0.1, 0.05);
  std::map<std::uint64_t, Eigen::VectorXd> sent;  // accepted-to-be rates by step
  for (;;) {
    hil::PlantState m;
    ASSERT_TRUE(states->take(m, std::chrono::seconds(10))) << "plant stopped publishing";
    const std::uint64_t k = m.header().step();
    ActuatorCommandData c;
    c.step = k;
    c.t_s = m.header().sim_time_s();
    c.gimbal_rate_cmd = k < 5 ? early : late;
    c.stepper_rate_cmd = 0.01;
    if (k == 5) c.gimbal_rate_cmd[1] = std::nan("");            // not finite
    if (k == 6) c.gimbal_rate_cmd = Eigen::Vector3d(0.1, 0.1, 0.1);  // wrong size
    if (k == 7) c.gimbal_rate_cmd[0] = 2.0;                       // over the 60 deg/s drive limit
    if (k == 8) {                                                 // a stale copy of accepted step 4 first
      ActuatorCommandData stale = c;
      stale.step = 4;
      commands->write(convert::to_idl(stale, "controller"));
    }
    if (k < 5 || k > 7) sent[k] = c.gimbal_rate_cmd;
    commands->write(convert::to_idl(c, "controller"));
    if (m.final_sample()) break;
  }
  const auto rp = wait(dir, pl, "pl", 20), rg = wait(dir, gw, "gw", 20);
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(rg.code, 0) << rg.err;

  std::map<std::uint64_t, ActuatorStateData> got;
  hil::ActuatorState am;
  while (actuators->take(am, std::chrono::milliseconds(200))) {
    ActuatorStateData a;
    ASSERT_TRUE(convert::from_idl(am, a));
    got[a.step] = a;
  }
  // Steps 0..20 (the final state is answered too): one answer each, none for the stale copy.
  ASSERT_EQ(got.size(), 21u);
  const auto& last = got.rbegin()->second;
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kNotFinite)], 1u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kWrongSize)], 1u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kOverLimit)], 1u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kStale)], 1u);
  EXPECT_EQ(last.commands_accepted, 18u);
  for (const auto& [k, a] : got) {
    ASSERT_EQ(a.gimbal_rate.size(), 4);
    EXPECT_TRUE(a.gimbal_rate.allFinite()) << "step " << k;
    EXPECT_LE(a.gimbal_rate.cwiseAbs().maxCoeff(), 60.0 * 3.14159265358979 / 180.0) << "step " << k;
    // Drives realise the accepted command; after a rejection, the previous one.
    const Eigen::VectorXd expected = (k >= 5 && k <= 7) ? sent.at(4) : sent.at(k);
    EXPECT_LT((a.gimbal_rate - expected).cwiseAbs().maxCoeff(), 1e-6) << "step " << k;
    const bool rejected_here = k >= 5 && k <= 8;
    EXPECT_EQ((a.fault_bits & kFaultCommandRejected) != 0, rejected_here) << "step " << k;
  }
}

}  // namespace
}  // namespace hil::test
