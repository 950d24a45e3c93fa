// DDS-Security across processes (docs/security.md): a lab keystore made with `hil
// security`, the real executables on loopback, the test as the other participants.
// A secured run equals the unsecured one byte for byte; a participant without a lab
// identity discovers nothing and commands nothing; an authenticated operator or monitor
// is refused by access control; a monitor cannot release an operator's e-stop; every bad
// keystore is refused with the file and the reason before any participant exists.
// DDS domains from the tests' allocator, Modbus ports 15150-15151.
#include "test_gateway_helpers.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/config/config.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/security/keystore.hpp"

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

namespace hil::test {
namespace {

namespace fs = std::filesystem;

/// A lab keystore with one identity per role, named after it, made by the hil command line.
std::string make_keystore(const TempDir& dir, const std::string& name = "keys") {
  const std::string keys = dir / name;
  const auto init = run(dir, {bin("hil"), "security", "init", keys}, 30, "init");
  EXPECT_EQ(init.code, 0) << init.err;
  for (const char* role : {"plant", "controller", "gateway", "operator", "recorder", "monitor"}) {
    const auto add = run(dir, {bin("hil"), "security", "add", keys, role, role}, 30, std::string("add-") + role);
    EXPECT_EQ(add.code, 0) << add.err;
  }
  return keys;
}

/// `text` with `security: {keystore: KEYS[, identity: ID]}` under its dds section.
std::string secured(std::string text, const std::string& keys, const std::string& identity = "") {
  const std::string from = "  transport: loopback";
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  text.insert(at + from.size(), "\n  security: {keystore: " + keys + (identity.empty() ? "" : ", identity: " + identity) + "}");
  return text;
}

dds::DdsConfig config(int domain, const std::string& keys, const std::string& identity) {
  dds::DdsConfig c;
  c.domain_id = domain;
  c.partition = "bench0";
  if (!keys.empty()) {
    c.security.given = true;
    c.security.keystore = keys;
    c.security.identity = identity;
  }
  return c;
}

TEST(Security, ASecuredLockstepRunIsByteIdenticalToTheUnsecuredOne) {
  TempDir dir;
  TestDomain d1, d2;
  const std::string keys = make_keystore(dir);
  const std::string plain = dir / "plain.yaml", safe = dir / "secured.yaml";
  std::ofstream(plain) << read_file(source("scenarios/gcmg_roll90.yaml"));
  std::ofstream(safe) << secured(read_file(source("scenarios/gcmg_roll90.yaml")), keys);
  const auto a = run(dir, {bin("hil"), "run", plain, "--domain", std::to_string(d1.id()), "--out", dir / "plain"}, 120, "plain");
  auto b = run(dir, {bin("hil"), "run", safe, "--domain", std::to_string(d2.id()), "--out", dir / "secured"}, 120, "secured");
  // Fast DDS 2.9.1 sometimes never completes one pair's handshake; the run says so and
  // fails (docs/fastdds.md#security-handshake-stall). That case, and only that, once more.
  if (b.code == cli::kProcessFailed && (b.out + b.err).find("not authenticated: its DDS-Security handshake") != std::string::npos) {
    std::printf("a DDS-Security handshake stalled: once more\n");
    b = run(dir, {bin("hil"), "run", safe, "--domain", std::to_string(d2.id()), "--out", dir / "secured"}, 120, "secured2");
  }
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const std::string ta = read_file(dir / "plain/timeseries.csv"), tb = read_file(dir / "secured/timeseries.csv");
  EXPECT_GT(csv_rows(dir / "secured/timeseries.csv"), 2000u);
  EXPECT_TRUE(ta == tb) << "the secured run's timeseries.csv differs from the unsecured run's";
}

// Lockstep, modbus drives, everything secured. The test is the run's controller and
// recorder (their lab identities) and an operator; beside them an intruder process
// without an identity, named "controller" too, floods commands all along, and an
// operator and a monitor identity try to write what only others may.
TEST(Security, IntrudersAndWrongRolesReachNoDrive) {
  TempDir dir;
  TestDomain test_domain;
  const int domain = test_domain.id();
  const std::string keys = make_keystore(dir);
  const std::string file = dir / "bench.yaml";
  {
    const auto base = modbus_scenario(dir, "base.yaml", 15150, {{"duration_s: 20.0", "duration_s: 0.6"}});
    std::ofstream(file) << secured(read_file(base), keys);
  }
  const auto p = [&] {
    const auto doc = config::Document::load(file);
    return gateway::loadGatewayParams(doc.root(), loadRunConfig(doc.root()));
  }();
  auto drives = start_drive_sim(dir, file);
  const std::string peers = "plant,controller,gateway,recorder";
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file, "--peers", peers}, "pl");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--peers", peers}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");

  dds::Participant ctl(config(domain, keys, "controller"), {"controller", dds::Role::kController});
  dds::Participant rec(config(domain, keys, "recorder"), {"recorder", dds::Role::kRecorder});
  dds::Participant ops(config(domain, keys, "operator"), {"operator", dds::Role::kOperator});
  // The intruder: no identity, a process of its own, named "controller", flooding -0.7 rad/s.
  auto intruder = start(dir, {bin("hil-test-intruder"), std::to_string(domain), "-0.7"}, "intruder");
  auto states = ctl.reader<hil::PlantState>(dds::Qos::kStream);
  auto commands = ctl.writer<hil::ActuatorCommand>(dds::Qos::kStream);
  auto actuators = rec.reader<hil::ActuatorState>(dds::Qos::kStream);
  auto rec_states = rec.reader<hil::PlantState>(dds::Qos::kStream);
  auto rec_commands = rec.reader<hil::ActuatorCommand>(dds::Qos::kStream);
  auto estop = ops.writer<hil::EmergencyStop>(dds::Qos::kCommand);

  RunConfig run;
  run.start_timeout_s = 30.0;
  const std::vector<std::string> names = {"plant", "controller", "gateway", "recorder"};
  dds::Service ctl_svc(ctl, run, names), rec_svc(rec, run, names);
  ASSERT_EQ(ctl_svc.handshake(false), 0) << read_file(dir / "gw.err") << read_file(dir / "pl.err");
  ASSERT_EQ(rec_svc.handshake(false), 0) << read_file(dir / "gw.err");
  // Authenticated, but not granted: access control refuses the writers themselves. (After
  // the start: participants made and dropped during the others' handshakes slowed them.)
  {
    dds::Participant op_as_ctl(config(domain, keys, "operator"), {"operator-as-controller", dds::Role::kController});
    try {
      op_as_ctl.writer<hil::ActuatorCommand>(dds::Qos::kStream);
      ADD_FAILURE() << "an operator identity created a writer of hil/actuator_command";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("refused by DDS-Security access control (identity 'operator'"), std::string::npos)
          << e.what();
    }
    dds::Participant mon_as_ctl(config(domain, keys, "monitor"), {"monitor-as-controller", dds::Role::kController});
    EXPECT_THROW(mon_as_ctl.writer<hil::ActuatorCommand>(dds::Qos::kStream), std::runtime_error);
  }

  // The operator's e-stop must reach the gateway: its writer matched with the gateway's
  // reader (with no reader matched, wait_acked below would return at once).
  const auto estop_reaches_gateway = [&] {
    for (const auto& peer : ops.directory().participants())
      if (peer.name == "gateway" && estop->matches().has_participant(peer.prefix)) return true;
    return false;
  };
  for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
       !estop_reaches_gateway() && std::chrono::steady_clock::now() < until;)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(estop_reaches_gateway()) << "the operator's e-stop writer never matched the gateway";

  const Eigen::Vector4d good(0.1, -0.05, 0.02, 0.0);
  bool release_refused = false;
  for (;;) {
    hil::PlantState m;
    ASSERT_TRUE(states->take(m, std::chrono::seconds(10))) << "plant stopped publishing: " << read_file(dir / "pl.err");
    const std::uint64_t k = m.header().step();
    ActuatorCommandData c;
    c.step = k;
    c.t_s = m.header().sim_time_s();
    c.gimbal_rate_cmd = good;
    c.stepper_rate_cmd = 0.01;
    if (k == 30) {
      hil::EmergencyStop e;
      e.header(convert::header(0, 0.0, "operator"));
      e.engaged(true);
      e.reason("operator pulled it");
      estop->write(e);
      ASSERT_TRUE(estop->wait_acked(std::chrono::seconds(5)));
    }
    if (k == 35) {
      // A monitor releasing the operator's e-stop: refused before a sample exists.
      dds::Participant mon(config(domain, keys, "monitor"), {"monitor-as-operator", dds::Role::kOperator});
      try {
        mon.writer<hil::EmergencyStop>(dds::Qos::kCommand);
      } catch (const std::runtime_error& e) {
        release_refused = std::string(e.what()).find("refused by DDS-Security access control") != std::string::npos;
      }
    }
    commands->write(convert::to_idl(c, "controller"));
    if (m.final_sample()) break;
  }
  EXPECT_TRUE(release_refused);
  const auto rp = wait(dir, pl, "pl", 20), rg = wait(dir, gw, "gw", 20);
  EXPECT_EQ(rp.code, 0) << rp.err;
  ::kill(drives.pid, SIGTERM);
  wait(dir, drives, "drives", 10);

  // The intruder never met the bench: it discovered no reader or writer of the bench
  // (endpoint discovery is encrypted; only the participants' own announcements are in
  // the clear, as DDS-Security has them), and its writer never matched.
  ::kill(intruder.pid, SIGTERM);
  const auto ri = wait(dir, intruder, "intruder", 10);
  EXPECT_EQ(ri.code, 0) << ri.err;
  EXPECT_NE(ri.out.find("matched 0 readers, discovered 0 endpoints of the bench"), std::string::npos) << ri.out << ri.err;
  EXPECT_NE(ri.out.find("intruder: sent "), std::string::npos) << ri.out;

  std::map<std::uint64_t, ActuatorStateData> got;
  hil::ActuatorState am;
  while (actuators->take(am, std::chrono::milliseconds(200))) {
    ActuatorStateData a;
    if (convert::from_idl(am, a)) got[a.step] = a;
  }
  ASSERT_EQ(got.size(), 61u);
  const auto& last = got.rbegin()->second;
  // Its samples never arrived: not even counted as an unexpected source.
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kUnexpectedSource)], 0u);
  for (std::uint64_t k = 0; k < 30; ++k) EXPECT_FALSE(got.at(k).safe) << "step " << k << ": " << got.at(k).safe_reason;
  // Engaged by the operator's identity, held to the end: the monitor could not release it.
  for (std::uint64_t k = 31; k <= 60; ++k) {
    EXPECT_TRUE(got.at(k).safe) << "step " << k;
    EXPECT_TRUE(got.at(k).fault_bits & kFaultEstop) << "step " << k;
  }
  EXPECT_NE(got.at(31).safe_reason.find("emergency stop: operator pulled it (operator)"), std::string::npos)
      << got.at(31).safe_reason;

  // At the drives: only the controller's values and zero, never the intruder's.
  std::size_t checked = 0;
  for (const auto& w : drive_log(dir / "drives.csv")) {
    if (w.object != "target_velocity" || w.unit > 4) continue;
    ++checked;
    const gateway::DriveMap dm(p.drive(w.unit - 1).map);
    EXPECT_TRUE(w.value == 0 || w.value == *dm.velocity_to_register(good[w.unit - 1]))
        << "unit " << w.unit << " got " << w.value << " at cycle " << w.cycle;
    EXPECT_NE(w.value, *dm.velocity_to_register(-0.7)) << "the intruder's value reached unit " << w.unit;
  }
  EXPECT_GE(checked, 4u * 30u);
}

// Every bad keystore is refused when the file is loaded, naming the file and the reason,
// with exit code 1 (configuration refused), before any participant exists.
TEST(Security, EveryBadIdentityIsRefusedWithItsFileAndReason) {
  TempDir dir;
  const std::string keys = make_keystore(dir), other = make_keystore(dir, "other-lab");
  const security::Paths k{keys}, o{other};
  auto add = [&](const std::string& dir_, const std::string& name, long offset_s, long days) {
    security::AddOptions a;
    a.role = "gateway";
    a.name = name;
    a.grant.publish = {"hil/actuator_state", "hil/heartbeat"};
    a.grant.subscribe = {"hil/actuator_command", "hil/emergency_stop", "hil/heartbeat"};
    a.not_before_offset_s = offset_s;
    a.days = days;
    security::add(dir_, a);
  };
  add(keys, "expired", -3 * 86400, 1);
  add(keys, "early", 86400, 30);
  add(keys, "tampered", 0, 30);
  add(keys, "foreign", 0, 30);
  add(other, "foreign", 0, 30);
  add(keys, "open", 0, 30);
  add(keys, "missing", 0, 30);
  fs::copy_file(o.cert("foreign"), k.cert("foreign"), fs::copy_options::overwrite_existing);
  fs::copy_file(o.key("foreign"), k.key("foreign"), fs::copy_options::overwrite_existing);
  ::chmod(k.key("open").c_str(), 0644);
  fs::remove(k.cert("missing"));
  {
    std::string text = read_file(k.permissions_p7s("tampered"));
    const auto at = text.find("hil/actuator_state");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 18, "hil/actuator_statf");
    std::ofstream(k.permissions_p7s("tampered")) << text;
  }
  struct Case {
    std::string identity, file, reason;
  };
  const std::vector<Case> cases = {
      {"expired", k.cert("expired"), "expired on"},
      {"early", k.cert("early"), "not valid before"},
      {"tampered", k.permissions_p7s("tampered"), "signature does not verify against the permissions CA"},
      {"foreign", k.cert("foreign"), "not signed by this keystore's identity CA"},
      {"open", k.key("open"), "readable by group or others (mode 0644)"},
      {"missing", k.cert("missing"), "missing"},
  };
  TestDomain domain;
  for (const auto& c : cases) {
    const std::string file = dir / (c.identity + ".yaml");
    std::ofstream(file) << secured(read_file(source("scenarios/gcmg_roll90.yaml")), keys, c.identity);
    ::setenv("HIL_DOMAIN_ID", std::to_string(domain.id()).c_str(), 1);
    const auto r = run(dir, {bin("hil-gateway"), "--config", file}, 30, "gw-" + c.identity);
    ::unsetenv("HIL_DOMAIN_ID");
    EXPECT_EQ(r.code, 1) << c.identity << ": " << r.err;
    EXPECT_NE(r.err.find(file + ": dds.security: expected a usable identity '" + c.identity + "'"), std::string::npos)
        << c.identity << ": " << r.err;
    EXPECT_NE(r.err.find(c.file + ": " + c.reason), std::string::npos) << c.identity << ": " << r.err;
    // Refused before Fast DDS was asked: it printed nothing of its own.
    EXPECT_EQ(r.err.find("SECURITY"), std::string::npos) << r.err;
  }
  // hil run refuses a run whose keystore lacks an identity it needs, before starting anything.
  fs::remove_all(k.identity_dir("gateway"));
  const std::string file = dir / "run.yaml";
  std::ofstream(file) << secured(read_file(source("scenarios/gcmg_roll90.yaml")), keys);
  const auto r = run(dir, {bin("hil"), "run", file, "--domain", std::to_string(domain.id()), "--out", dir / "out"}, 30, "run");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find(k.cert("gateway") + ": missing"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("started hil-"), std::string::npos) << r.err;
}

// The operator tools join with an identity: a monitor identity cannot pull or release the
// e-stop (access control), and without a keystore a secured bench is never found.
TEST(Security, OperatorToolsJoinWithTheirIdentity) {
  TempDir dir;
  TestDomain domain;
  const std::string keys = make_keystore(dir);
  const std::string d = std::to_string(domain.id());
  const auto mon = run(dir, {bin("hil"), "estop", "--release", "--reason", "monitor tries", "--domain", d, "--keystore", keys,
                             "--identity", "monitor", "--timeout", "2"},
                       30, "mon");
  EXPECT_NE(mon.code, 0);
  EXPECT_NE(mon.err.find("refused by DDS-Security access control (identity 'monitor'"), std::string::npos) << mon.err;
  const auto none = run(dir, {bin("hil"), "estop", "--reason", "x", "--domain", d, "--identity", "operator"}, 30, "none");
  EXPECT_EQ(none.code, 1) << none.err;
  EXPECT_NE(none.err.find("expected a keystore (--keystore DIR or the file's dds.security), got none (--identity)"),
            std::string::npos)
      << none.err;
}

}  // namespace
}  // namespace hil::test
