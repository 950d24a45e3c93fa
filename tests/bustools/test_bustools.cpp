// The bus tools across processes, each test on its own DDS domain, loopback only: a
// lockstep run recorded beside it holds exactly what was published (an independent
// reader in this process is the witness) and plays back identically; recorded plant
// states played to a fresh controller give the recorded commands back (and recorded
// commands to a fresh gateway its recorded states); a recorder killed with SIGKILL leaves
// a readable file missing at most its last second; echo and status see every process and
// a killed one as lost; target and estop reach the controller and the gateway; export to
// CSV and MCAP read back (MCAP by npm's @mcap/core).
#include "bustools_harness.hpp"

#include "../support/mcap_reader.hpp"

#include "hil/cli/exit_codes.hpp"

#include "hil/controller/params.hpp"
#include "hil/dds/service.hpp"
#include "hil/fields/fields.hpp"
#include "hil/review/compare.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <thread>

namespace hil::test {
namespace {

using recording::Reader;
using recording::Row;

const std::string kScenario = source("scenarios/gcmg_roll90.yaml");
const char* const kStreams[] = {"hil/plant_state", "hil/actuator_command", "hil/actuator_state", "hil/controller_status"};

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string exec(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  char buf[4096];
  size_t n;
  while (p && (n = std::fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  return out;
}

/// A second recorder in this process, one of the run's peers: what it takes from each
/// stream (serialized as on the wire) is what was published, seen independently of `hil record`.
class Witness {
 public:
  Witness(int domain, const std::vector<std::string>& peers) : part_(config(domain), {"recorder-witness", dds::Role::kRecorder}) {
    add<hil::PlantState>();
    add<hil::ActuatorCommand>();
    add<hil::ActuatorState>();
    add<hil::ControllerStatus>();
    svc_ = std::make_unique<dds::Service>(part_, RunConfig{}, peers);
    thread_ = std::thread([this] {
      handshake_ = svc_->handshake(false);
      for (;;) {
        const bool last = stop_;  // one more round after stop: what arrived meanwhile
        bool any = false;
        for (auto& t : takers_) any = t() || any;
        if (last && !any) return;
        if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  }
  ~Witness() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  int handshake() const { return handshake_; }
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> bytes;

 private:
  static dds::DdsConfig config(int domain) {
    dds::DdsConfig c;
    c.domain_id = domain;
    return c;
  }
  template <class T>
  void add() {
    auto r = std::shared_ptr<dds::Reader<T>>(part_.reader<T>(dds::Qos::kStream));
    auto& out = bytes[dds::Topic<T>::info().name];
    takers_.push_back([r, &out] {
      T s;
      bool any = false;
      while (r->take(s)) {
        out.push_back(fields::serialize(s));
        any = true;
      }
      return any;
    });
  }
  dds::Participant part_;
  std::vector<std::function<bool()>> takers_;
  std::unique_ptr<dds::Service> svc_;
  std::atomic<bool> stop_{false};
  std::atomic<int> handshake_{-1};
  std::thread thread_;
};

TEST(RecordPlay, ARecordedLockstepRunHoldsWhatWasPublishedAndPlaysBackIdentically) {
  TempDir dir;
  TestDomain domain;
  Witness witness(domain.id(), {"plant", "controller", "gateway", "recorder", "recorder-witness"});
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db", "recorder-witness");
  witness.stop();
  ASSERT_EQ(witness.handshake(), 0);

  Reader r(db);
  EXPECT_EQ(r.check(), "ok");
  // Every sample published, in the order published, byte for byte; its columns are its bytes decoded.
  for (const char* topic : kStreams) {
    const auto recorded = rows_of(r, topic);
    const auto& seen = witness.bytes[topic];
    ASSERT_EQ(recorded.size(), seen.size()) << topic;
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      ASSERT_EQ(recorded[i].sample, seen[i]) << topic << " sample " << i;
      std::string why;
      const auto s = fields::deserialize(r.topic(topic)->type, recorded[i].sample.data(), recorded[i].sample.size(), &why);
      ASSERT_TRUE(s) << why;
      EXPECT_EQ(fields::values(*s), recorded[i].values) << topic << " row " << i;
      if (i > 0) {
        EXPECT_LT(recorded[i - 1].seq, recorded[i].seq);
      }
    }
  }
  const auto states = rows_of(r, "hil/plant_state");
  ASSERT_EQ(states.size(), 2001u);
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(std::get<std::uint64_t>(states[k].values[0]), k) << "steps in order, none missing";
    EXPECT_EQ(states[k].writer, "plant");
    EXPECT_GT(states[k].receive_time_ns, 0);
  }
  EXPECT_EQ(rows_of(r, "hil/actuator_command").size(), 2001u);
  EXPECT_EQ(rows_of(r, "hil/controller_status").size(), 2001u);
  EXPECT_EQ(rows_of(r, "hil/actuator_command")[7].writer, "controller");
  // The metadata: scenario and its hash, versions, hosts, start time, format.
  EXPECT_EQ(r.meta("scenario_text"), read_file(kScenario));
  EXPECT_EQ(r.meta("scenario_sha256"), recording::sha256_hex(read_file(kScenario)));
  EXPECT_EQ(r.meta("clock"), "lockstep");
  EXPECT_EQ(r.meta("format_version"), "1");
  EXPECT_NE(r.meta("git_commit"), "");
  EXPECT_NE(r.meta("hil_version").find(r.meta("git_commit").substr(0, 7)), std::string::npos);
  EXPECT_NE(r.meta("hosts"), "");
  EXPECT_NE(r.meta("start_time_utc"), "");
  EXPECT_EQ(r.meta("end_reason"), "plant finished");
  std::set<std::string> procs;
  for (const auto& p : r.processes()) procs.insert(p.name);
  for (const char* p : {"plant", "controller", "gateway", "recorder", "recorder-witness"}) {
    EXPECT_TRUE(procs.count(p)) << p;
  }

  // Played back as fast as possible into a second recorder: the same samples, in the
  // same order, with the same values.
  TestDomain play_domain;
  BusProbe probe(play_domain.id());
  auto rec2 = start(dir, {bin("hil"), "record", "-o", dir / "replay.db", "--all", "--name", "recorder-2", "--domain",
                          play_domain.str()},
                    "rec2");
  ASSERT_TRUE(probe.heard("recorder-2")) << read_file(dir / "rec2.err");
  const auto play =
      run(dir, {bin("hil"), "play", db, "--fast", "--wait-for", "recorder-2", "--domain", play_domain.str()}, 60, "play");
  ASSERT_EQ(play.code, 0) << play.err;
  EXPECT_NE(play.err.find("played 8004 samples"), std::string::npos) << play.err;
  ::kill(rec2.pid, SIGINT);
  const auto r2 = wait(dir, rec2, "rec2", 20);
  ASSERT_EQ(r2.code, 0) << r2.err;
  Reader replay(dir / "replay.db");
  for (const char* topic : kStreams) {
    const auto a = rows_of(r, topic), b = rows_of(replay, topic);
    ASSERT_EQ(a.size(), b.size()) << topic;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].sample, b[i].sample) << topic << " sample " << i;
      ASSERT_EQ(a[i].values, b[i].values) << topic << " row " << i;
    }
  }
}

/// The rows of `topic` of two recordings equal column by column, but for the wall-clock
/// time of publication; fails naming the first difference.
void expect_same_answers(const Reader& a, const Reader& b, const std::string& topic) {
  const auto x = rows_of(a, topic), y = rows_of(b, topic);
  ASSERT_EQ(x.size(), y.size()) << topic;
  const auto& cols = a.topic(topic)->columns;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (cols[c].name == "source_time_ns") continue;
      ASSERT_EQ(x[i].values[c], y[i].values[c]) << topic << " row " << i << ": " << cols[c].name << " recorded "
                                                << fields::csv_cell(x[i].values[c]) << ", replayed "
                                                << fields::csv_cell(y[i].values[c]);
    }
}

TEST(RecordPlay, RecordedPlantStatesPlayedToAFreshControllerGiveItsRecordedCommandsBack) {
  TempDir dir;
  TestDomain domain;
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db");
  TestDomain replay_domain;
  const std::string peers = "plant,controller,recorder";
  ::setenv("HIL_DOMAIN_ID", replay_domain.str().c_str(), 1);
  auto rec = start(dir, {bin("hil"), "record", "-o", dir / "replay.db", "--all", "--peers", peers, "--config", kScenario}, "rec");
  auto ct = start(dir, {bin("hil-controller"), "--config", kScenario, "--peers", peers}, "ct");
  const auto play = run(dir, {bin("hil"), "play", db, "--as", "plant", "--peers", peers, "--config", kScenario}, 90, "play");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rc = wait(dir, ct, "ct", 30), rr = wait(dir, rec, "rec", 30);
  ASSERT_EQ(play.code, 0) << play.err;
  EXPECT_EQ(rc.code, 0) << rc.err;
  EXPECT_EQ(rr.code, 0) << rr.err;
  EXPECT_NE(play.err.find("2001 hil/plant_state played, 2001 answers on hil/actuator_command: identical to the recording"),
            std::string::npos)
      << play.err;
  // Field by field, from the two recordings (not from the player's own comparison).
  Reader a(db), b(dir / "replay.db");
  expect_same_answers(a, b, "hil/actuator_command");
  expect_same_answers(a, b, "hil/controller_status");
  const auto sa = rows_of(a, "hil/plant_state"), sb = rows_of(b, "hil/plant_state");
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa[i].sample, sb[i].sample) << "plant state " << i << " replayed as recorded";
  }
}

TEST(RecordPlay, AControllerThatAnswersDifferentlyIsNamedWithTheFirstDifference) {
  TempDir dir;
  TestDomain domain;
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db");
  const std::string other = write_scenario(dir, "kp.yaml", {{"kp: 1.6", "kp: 1.7"}});
  TestDomain replay_domain;
  ::setenv("HIL_DOMAIN_ID", replay_domain.str().c_str(), 1);
  auto ct = start(dir, {bin("hil-controller"), "--config", other, "--peers", "plant,controller"}, "ct");
  const auto play = run(dir, {bin("hil"), "play", db, "--as", "plant", "--config", kScenario}, 90, "play");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rc = wait(dir, ct, "ct", 30);
  EXPECT_EQ(rc.code, 0) << rc.err;
  EXPECT_EQ(play.code, cli::kRunsDisagree) << play.err;
  // Commands are zero before the first target (t = 2 s): the gains show from step 200 on.
  EXPECT_NE(play.err.find("differ from the recording (first: step 20"), std::string::npos) << play.err;
}

TEST(RecordPlay, RecordedCommandsPlayedToAFreshGatewayGiveItsRecordedStatesBack) {
  TempDir dir;
  TestDomain domain;
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db");
  // The replay over UDP alone: `--as controller` runs two participants in one process (the
  // played controller and the plant, the run's clock), and on the loopback profile the
  // plant's once never heard the controller's heartbeat (1 run in 22 alone, twice in CI);
  // not traced, the rejoin test does the same (docs/fastdds.md#shm-restart).
  const std::string udp = write_scenario(dir, "udp.yaml", {{"transport: loopback ", "transport: udp_loopback "}});
  TestDomain replay_domain;
  ::setenv("HIL_DOMAIN_ID", replay_domain.str().c_str(), 1);
  auto gw = start(dir, {bin("hil-gateway"), "--config", udp}, "gw");
  const auto play = run(dir, {bin("hil"), "play", db, "--as", "controller", "--config", udp}, 90, "play");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rg = wait(dir, gw, "gw", 30);
  ASSERT_EQ(play.code, 0) << play.err;
  EXPECT_EQ(rg.code, 0) << rg.err << "\n(the gateway ends when the player, the run's clock, finishes)";
  EXPECT_NE(play.err.find("2001 hil/actuator_command played, 2001 answers on hil/actuator_state: identical"),
            std::string::npos)
      << play.err;
}

TEST(Recorder, KilledWithSigkillMidRunLeavesAReadableFileMissingAtMostItsLastSecond) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"}});
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto rec = start(dir, {bin("hil"), "record", "-o", dir / "k.db", "--all", "--name", "recorder-kill"}, "rec");
  ASSERT_TRUE(probe.heard("recorder-kill")) << read_file(dir / "rec.err");
  ::unsetenv("HIL_DOMAIN_ID");
  std::vector<runner::Child> run_procs = start_bench(dir, file, domain);
  // A step the plant reached (its heartbeat says) well over a second before the kill.
  ASSERT_TRUE(probe.reached("plant", 300)) << read_file(dir / "pl.err");
  hil::Heartbeat hb;
  ASSERT_TRUE(probe.table().get("plant", hb));
  const std::uint64_t reached = hb.last_step();
  const auto seen_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(probe.wait_for("plant", [&](const hil::Heartbeat&) {
    return std::chrono::steady_clock::now() - seen_at > std::chrono::milliseconds(1500);
  }));
  const std::int64_t killed_at = wall_ns();
  ::kill(rec.pid, SIGKILL);
  const auto rr = wait(dir, rec, "rec", 10);
  EXPECT_EQ(rr.code, 128 + SIGKILL);
  runner::terminate_all(run_procs, 3.0);

  Reader r(dir / "k.db");
  EXPECT_EQ(r.check(), "ok") << "a readable SQLite file";
  const auto states = rows_of(r, "hil/plant_state");
  ASSERT_GT(states.size(), 300u);
  const std::uint64_t first = std::get<std::uint64_t>(states.front().values[0]);
  for (std::size_t i = 0; i < states.size(); ++i)
    ASSERT_EQ(std::get<std::uint64_t>(states[i].values[0]), first + i) << "no hole before the end";
  EXPECT_GE(std::get<std::uint64_t>(states.back().values[0]), reached)
      << "the step the plant had reached 1.5 s before the kill is in the file";
  const double lost_s = static_cast<double>(killed_at - states.back().receive_time_ns) * 1e-9;
  EXPECT_LT(lost_s, 1.0) << "the last sample kept was received " << lost_s << " s before the kill";
  EXPECT_GT(rows_of(r, "hil/actuator_command").size(), 300u);
}

/// Until `file` holds `text` (a process's output), at most `timeout_s`.
bool output_shows(const std::string& file, const std::function<bool(const std::string&)>& pred, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (pred(read_file(file))) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// The line of `process` in the last complete table of `hil status` output.
std::string status_line(const std::string& out, const std::string& process) {
  const auto table = out.rfind("process ");
  if (table == std::string::npos) return "";
  std::stringstream ss(out.substr(table));
  std::string line;
  while (std::getline(ss, line))
    if (line.rfind(process + " ", 0) == 0) return line;
  return "";
}

TEST(Monitors, EchoAndStatusSeeEveryProcessAndAKilledOneAsLost) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  // A long run whose plant waits long for a silent peer: the controller is killed below.
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"},
                                                      {"step_timeout_s: 5.0", "step_timeout_s: 60.0"}});
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file}, "pl");
  auto ct = start(dir, {bin("hil-controller"), "--config", file}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  ASSERT_TRUE(probe.reached("plant", 50)) << read_file(dir / "pl.err");
  const std::string d = domain.str();

  // On a host starved of CPU a heartbeat can come late enough (1 s) to show LOST once: a
  // look again (twice at most) before the table must show every process alive.
  auto once = run(dir, {bin("hil"), "status", "--once", "--domain", d}, 20, "once");
  for (int again = 0; again < 2 && once.code != 0 && once.out.find("LOST (no heartbeat") != std::string::npos; ++again)
    once = run(dir, {bin("hil"), "status", "--once", "--domain", d}, 20, "once");
  EXPECT_EQ(once.code, 0) << once.out << once.err;
  for (const auto& [name, child] : {std::pair<std::string, runner::Child&>{"plant", pl}, {"controller", ct}, {"gateway", gw}}) {
    const std::string line = status_line(once.out, name);
    EXPECT_NE(line, "") << name << " missing:\n" << once.out;
    EXPECT_NE(line.find(" " + std::to_string(child.pid) + " "), std::string::npos) << "its pid: " << line;
    EXPECT_EQ(line.find("LOST"), std::string::npos) << line;
  }
  EXPECT_NE(status_line(once.out, "plant").find("running"), std::string::npos) << once.out;
  EXPECT_NE(status_line(once.out, "gateway").find(" no "), std::string::npos) << "gateway not SAFE: " << once.out;

  const auto beats = run(dir, {bin("hil"), "echo", "hil/heartbeat", "--field", "header.source", "--count", "15", "--domain", d},
                         30, "beats");
  EXPECT_EQ(beats.code, 0) << beats.err;
  for (const char* p : {"plant\n", "controller\n", "gateway\n"}) {
    EXPECT_NE(beats.out.find(p), std::string::npos) << beats.out;
  }
  const auto state = run(dir, {bin("hil"), "echo", "hil/plant_state", "--once", "--domain", d}, 20, "state");
  EXPECT_EQ(state.code, 0) << state.err;
  EXPECT_NE(state.out.find("from plant"), std::string::npos) << state.out;
  EXPECT_NE(state.out.find("omega_B_rad_s"), std::string::npos) << state.out;
  EXPECT_NE(state.out.find("rad/s"), std::string::npos) << "units: " << state.out;
  const auto csv = run(dir, {bin("hil"), "echo", "plant_state", "--csv", "--field", "omega_B_rad_s_x", "--field", "step",
                             "--count", "3", "--domain", d},
                       20, "csv");
  EXPECT_EQ(csv.code, 0) << csv.err;
  EXPECT_EQ(csv.out.substr(0, csv.out.find('\n')), "receive_time_ns,writer,omega_B_rad_s_x,step") << csv.out;
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 4);

  // A live table that shows all three, then the controller killed: shown as lost within
  // about a second.
  auto live = start(dir, {bin("hil"), "status", "--domain", d}, "live");
  ASSERT_TRUE(output_shows(dir / "live.out",
                           [](const std::string& o) {
                             return status_line(o, "plant") != "" && status_line(o, "controller") != "" &&
                                    status_line(o, "gateway") != "";
                           },
                           20))
      << read_file(dir / "live.out") << read_file(dir / "live.err");
  ::kill(ct.pid, SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  EXPECT_TRUE(output_shows(dir / "live.out",
                           [](const std::string& o) { return status_line(o, "controller").find("LOST") != std::string::npos; },
                           10))
      << read_file(dir / "live.out");
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(after_s, 3.0) << "lost shown " << after_s << " s after the kill";
  const std::string out = read_file(dir / "live.out");
  EXPECT_NE(status_line(out, "plant"), "") << out;
  // (Not asserted: the plant's heartbeat may pause too. Fast DDS's writes to the killed
  // process's shared-memory port stall until it is found dead, which takes about 1 s.)
  std::fprintf(stderr, "after the kill: %s\n", status_line(out, "plant").c_str());
  ::kill(live.pid, SIGINT);
  const auto rl = wait(dir, live, "live", 10);
  EXPECT_EQ(rl.code, 0) << rl.err;
  std::vector<runner::Child> rest = {pl, gw};
  runner::terminate_all(rest, 3.0);
  wait(dir, ct, "ct", 5);
}

// The three processes on a 6000 s P1 in lockstep, stepping (the plant heard past step 50).
std::vector<runner::Child> start_stepping_bench(const TempDir& dir, const TestDomain& domain, BusProbe& probe) {
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 6000.0"}});
  std::vector<runner::Child> procs = start_bench(dir, file, domain);
  EXPECT_TRUE(probe.reached("plant", 50)) << read_file(dir / "pl.err");
  return procs;
}

// Monitors that come and go never stall a run. A reliable monitor that stopped taking
// before it left made the plant repair samples for it as it was removed, and Fast DDS
// 2.9.1 deadlocked the plant's writer within three `hil echo --once` (its flow-controller
// thread against the reader's removal; docs/fastdds.md#monitor-deadlock). Monitors now
// read the streams best-effort.
TEST(Monitors, ToolsComingAndGoingNeverStallALockstepRun) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  std::vector<runner::Child> procs = start_stepping_bench(dir, domain, probe);
  ASSERT_FALSE(HasFailure());
  const std::string d = domain.str();
  for (int k = 0; k < 10; ++k) {
    const auto once = run(dir, {bin("hil"), "echo", "hil/plant_state", "--once", "--domain", d}, 20, "once");
    ASSERT_EQ(once.code, 0) << "echo " << k << ": " << once.err;
    hil::Heartbeat hb;
    ASSERT_TRUE(wait_for_heartbeat(probe.table(), "plant", [](const hil::Heartbeat&) { return true; }, 5, &hb));
    // The plant goes on stepping after the monitor left.
    ASSERT_TRUE(probe.reached("plant", hb.last_step() + 100, 10))
        << "the plant stopped at step " << hb.last_step() << " after echo " << k << "\n" << read_file(dir / "pl.err");
  }
  runner::terminate_all(procs, 3.0);
  for (const char* tag : {"pl", "ct", "gw"}) {
    const std::string err = read_file(dir / (std::string(tag) + ".err"));
    EXPECT_EQ(err.find("stuck"), std::string::npos) << err;
  }
}

// A recorder killed beside a lockstep run: its reliable readers acknowledge nothing more,
// and every stream writer's 4096 samples fill within about a second of lockstep. Its peers
// forget a recorder after 1.5 s (its lease), so the writes that waited for it go on within
// their 2 s; with the 10 s lease of every other process the run stopped at the first full
// history (docs/fastdds.md#dead-reader).
TEST(Recorder, KilledWithSigkillBesideALockstepRunNeverStopsIt) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  std::vector<runner::Child> procs = start_stepping_bench(dir, domain, probe);
  ASSERT_FALSE(HasFailure());
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto rec = start(dir, {bin("hil"), "record", "-o", dir / "k.db", "--all", "--name", "recorder-kill"}, "rec");
  ::unsetenv("HIL_DOMAIN_ID");
  ASSERT_TRUE(probe.heard("recorder-kill")) << read_file(dir / "rec.err");
  hil::Heartbeat hb;
  ASSERT_TRUE(probe.table().get("plant", hb));
  // Recording for a while first: its readers are matched with every writer.
  ASSERT_TRUE(probe.reached("plant", hb.last_step() + 2000, 20)) << read_file(dir / "pl.err");
  ::kill(rec.pid, SIGKILL);
  EXPECT_EQ(wait(dir, rec, "rec", 10).code, 128 + SIGKILL);
  ASSERT_TRUE(probe.table().get("plant", hb));
  // Three full histories past the kill: the writers went on after the recorder was gone.
  const std::uint64_t killed_at = hb.last_step();
  EXPECT_TRUE(probe.reached("plant", killed_at + 3 * 4096, 30))
      << "the plant stopped near step " << killed_at << " + 4096 after the recorder's kill\n"
      << read_file(dir / "pl.err") << read_file(dir / "ct.err") << read_file(dir / "gw.err");
  runner::terminate_all(procs, 3.0);
  for (const char* tag : {"pl", "ct", "gw"})
    EXPECT_EQ(read_file(dir / (std::string(tag) + ".err")).find("not written"), std::string::npos) << tag;
}

TEST(Operator, TargetAndEstopReachTheControllerAndTheGatewayAndAreRecorded) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id());
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"}});
  const std::string d = domain.str();
  auto rec = start(dir, {bin("hil"), "record", "-o", dir / "op.db", "hil/attitude_target", "hil/emergency_stop", "--name",
                         "recorder-op", "--domain", d},
                   "rec");
  std::vector<runner::Child> procs = start_bench(dir, file, domain);
  ASSERT_TRUE(probe.reached("plant", 50)) << read_file(dir / "pl.err");
  ASSERT_TRUE(probe.heard("recorder-op")) << read_file(dir / "rec.err");

  const auto target =
      run(dir, {bin("hil"), "target", "--euler321", "-90,0,0", "--at", "5", "--name", "operator-ann", "--domain", d}, 30, "target");
  EXPECT_EQ(target.code, 0) << target.err;
  EXPECT_NE(target.out.find("acknowledged by controller"), std::string::npos) << target.out;
  EXPECT_NE(target.out.find("recorded by recorder-op"), std::string::npos) << target.out;
  const auto estop = run(dir, {bin("hil"), "estop", "--reason", "cable loose", "--name", "operator-ann", "--domain", d}, 30, "estop");
  EXPECT_EQ(estop.code, 0) << estop.err;
  EXPECT_NE(estop.out.find("acknowledged by gateway"), std::string::npos) << estop.out;
  EXPECT_NE(estop.out.find("recorded by recorder-op"), std::string::npos) << estop.out;
  // The gateway goes SAFE, its reason naming the operator.
  EXPECT_TRUE(probe.wait_for("gateway", [](const hil::Heartbeat& h) {
    const std::string why = h.safe_reason().to_string();
    return h.safe() && why.find("cable loose") != std::string::npos && why.find("operator-ann") != std::string::npos;
  })) << estop.out;
  ::kill(rec.pid, SIGINT);
  const auto rr = wait(dir, rec, "rec", 20);
  ASSERT_EQ(rr.code, 0) << rr.err;
  runner::terminate_all(procs, 3.0);

  Reader r(dir / "op.db");
  const auto targets = rows_of(r, "hil/attitude_target");
  ASSERT_EQ(targets.size(), 1u);
  EXPECT_EQ(targets[0].writer, "operator-ann");
  const auto& cols = r.topic("hil/attitude_target")->columns;
  const Eigen::Vector4d q = controller::quat_from_euler321(Eigen::Vector3d(-90.0, 0.0, 0.0) * M_PI / 180.0);
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (cols[c].name == "t_from_s") {
      EXPECT_EQ(std::get<double>(targets[0].values[c]), 5.0);
    }
    for (int i = 0; i < 4; ++i)
      if (cols[c].name == "q_des_" + std::to_string(i)) {
        EXPECT_EQ(std::get<double>(targets[0].values[c]), q[i]);
      }
  }
  const auto stops = rows_of(r, "hil/emergency_stop");
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_EQ(stops[0].writer, "operator-ann");
  const auto& sc = r.topic("hil/emergency_stop")->columns;
  for (std::size_t c = 0; c < sc.size(); ++c) {
    if (sc[c].name == "engaged") {
      EXPECT_EQ(stops[0].values[c], fields::Value(true));
    }
    if (sc[c].name == "reason") {
      EXPECT_EQ(stops[0].values[c], fields::Value(std::string("cable loose")));
    }
  }
}

std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cell += line[++i];
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') quoted = true;
    else if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else cell += c;
  }
  out.push_back(cell);
  return out;
}

TEST(Export, CsvPerTopicReadsBackWithEveryValue) {
  TempDir dir;
  TestDomain domain;
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db");
  const auto ex = run(dir, {bin("hil"), "export", db, "--csv", dir / "csv"}, 60, "export");
  ASSERT_EQ(ex.code, 0) << ex.err;
  Reader r(db);
  for (const char* topic : kStreams) {
    const auto* t = r.topic(topic);
    std::ifstream f(dir / ("csv/" + t->table + ".csv"));
    std::string line;
    ASSERT_TRUE(std::getline(f, line)) << topic;
    const auto head = csv_fields(line);
    EXPECT_EQ(head[0], "seq");
    const auto rows = rows_of(r, topic);
    std::size_t n = 0;
    while (std::getline(f, line)) {
      const auto cells = csv_fields(line);
      ASSERT_EQ(cells.size(), head.size()) << line;
      ASSERT_LT(n, rows.size());
      EXPECT_EQ(std::stoll(cells[0]), rows[n].seq);
      EXPECT_EQ(cells[2], rows[n].writer);
      for (std::size_t c = 3; c < head.size(); ++c) {
        std::size_t col = 0;
        while (col < t->columns.size() && t->columns[col].name != head[c]) ++col;
        ASSERT_LT(col, t->columns.size()) << head[c];
        const auto& v = rows[n].values[col];
        if (const auto* x = std::get_if<double>(&v)) {
          ASSERT_EQ(std::strtod(cells[c].c_str(), nullptr), *x) << topic << " row " << n << " " << head[c];
        } else {
          ASSERT_EQ(cells[c], fields::csv_cell(v)) << topic << " row " << n << " " << head[c];
        }
      }
      ++n;
    }
    EXPECT_EQ(n, rows.size()) << topic;
    // Four gimbals: the sequence entries past 4 are left out.
    if (std::string(topic) == "hil/plant_state") {
      EXPECT_NE(std::find(head.begin(), head.end(), "gimbal_angle_rad_4"), head.end());
      EXPECT_EQ(std::find(head.begin(), head.end(), "gimbal_angle_rad_5"), head.end());
    }
  }
}

TEST(Export, McapReadsBackWithTheReferenceReader) {
  std::string why;
  const std::string modules = mcap_reader_dir(HIL_SOURCE_DIR, &why);
  if (modules.empty()) GTEST_SKIP() << why;
  TempDir dir;
  TestDomain domain;
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db");
  const auto ex = run(dir, {bin("hil"), "export", db, "--mcap", dir / "run.mcap"}, 60, "export");
  ASSERT_EQ(ex.code, 0) << ex.err;
  const std::string out = exec("node '" + source("tests/support/mcap_read.mjs") + "' '" + modules + "' '" + dir / "run.mcap" + "' 2>&1");
  const auto j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << "@mcap/core could not read the file:\n" << out;
  EXPECT_TRUE(j["stream_done"].get<bool>());
  Reader r(db);
  EXPECT_EQ(j["channels"].size(), r.topics().size());
  for (const auto& ch : j["channels"]) {
    EXPECT_EQ(ch["message_encoding"], "json");
    EXPECT_EQ(ch["schema"]["encoding"], "jsonschema");
    const auto schema = nlohmann::json::parse(ch["schema"]["data"].get<std::string>());
    EXPECT_EQ(schema["type"], "object");
    if (ch["topic"] == "hil/plant_state") {
      EXPECT_EQ(schema["properties"]["omega_B_rad_s_x"]["description"], "rad/s");
    }
  }
  for (const char* topic : kStreams) {
    const auto rows = rows_of(r, topic);
    ASSERT_EQ(j["messages"][topic].get<std::size_t>(), rows.size()) << topic;
    const auto& cols = r.topic(topic)->columns;
    for (std::size_t i = 0; i < rows.size(); i += 97) {
      const auto m = nlohmann::json::parse(j["data"][topic][i].get<std::string>());
      EXPECT_EQ(m["seq"].get<std::int64_t>(), rows[i].seq);
      EXPECT_EQ(j["log_times"][topic][i].get<std::string>(), std::to_string(rows[i].receive_time_ns));
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const auto& v = rows[i].values[c];
        if (std::holds_alternative<std::monostate>(v)) {
          EXPECT_FALSE(m.contains(cols[c].name)) << cols[c].name;
          continue;
        }
        ASSERT_TRUE(m.contains(cols[c].name)) << topic << " " << cols[c].name;
        if (const auto* x = std::get_if<double>(&v)) {
          EXPECT_EQ(m[cols[c].name].get<double>(), *x) << cols[c].name;
        }
        if (const auto* b = std::get_if<bool>(&v)) {
          EXPECT_EQ(m[cols[c].name].get<bool>(), *b) << cols[c].name;
        }
        if (const auto* u = std::get_if<std::uint64_t>(&v)) {
          EXPECT_EQ(m[cols[c].name].get<std::uint64_t>(), *u) << cols[c].name;
        }
        if (const auto* s = std::get_if<std::string>(&v)) {
          EXPECT_EQ(m[cols[c].name].get<std::string>(), *s) << cols[c].name;
        }
      }
    }
  }
  ASSERT_EQ(j["metadata"].size(), 1u);
  EXPECT_EQ(j["metadata"][0]["entries"]["scenario_sha256"], r.meta("scenario_sha256"));
}

// ---- hil run --record

/// The recording and the run folder of one run hold the same numbers: every signal of
/// timeseries.csv equal, bit for bit, to the recording's decoded columns at each step.
void expect_recording_matches_run(const std::string& run_dir, const std::string& db) {
  std::string why;
  const auto a = review::load_run(run_dir, &why);
  ASSERT_TRUE(a) << why;
  const auto b = review::load_run(db, &why);
  ASSERT_TRUE(b) << why;
  const auto c = review::compare(*a, *b, review::Tolerances{});
  EXPECT_TRUE(c.problem.empty()) << c.problem;
  EXPECT_EQ(c.aligned, a->rows());
  EXPECT_FALSE(c.interpolated);
  EXPECT_TRUE(c.only_a.empty()) << "every column of timeseries.csv is in the recording";
  EXPECT_GT(c.signals.size(), 50u);
  for (const auto& s : c.signals) {
    EXPECT_EQ(s.max_abs, 0.0) << s.name;
    EXPECT_EQ(s.nan_mismatch, 0u) << s.name;
  }
}

TEST(HilRunRecord, EveryTopicOfARunIsRecordedByARecorderInItsHandshake) {
  TempDir dir;
  TestDomain domain;
  const auto r = run(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--out", dir / "run", "--record",
                           dir / "run.db"},
                     120, "run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("recording"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("hil-recorder-db: ready"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hil-recorder-db: done (plant finished)"), std::string::npos) << r.err;
  Reader db(dir / "run.db");
  EXPECT_EQ(db.check(), "ok");
  EXPECT_EQ(rows_of(db, "hil/plant_state").size(), 2001u);
  EXPECT_EQ(rows_of(db, "hil/actuator_command").size(), 2001u);
  EXPECT_EQ(rows_of(db, "hil/controller_status").size(), 2001u);
  EXPECT_GE(rows_of(db, "hil/actuator_state").size(), 2000u);
  EXPECT_GT(rows_of(db, "hil/heartbeat").size(), 10u);
  EXPECT_EQ(db.meta("clock"), "lockstep");
  EXPECT_EQ(db.meta("scenario_sha256"), recording::sha256_hex(read_file(kScenario)));
  EXPECT_EQ(db.meta("end_reason"), "plant finished");
  std::set<std::string> procs;
  for (const auto& p : db.processes()) procs.insert(p.name);
  for (const char* p : {"plant", "controller", "gateway", "recorder", "recorder-db"}) {
    EXPECT_TRUE(procs.count(p)) << p;
  }
  expect_recording_matches_run(dir / "run", dir / "run.db");
  EXPECT_NE(read_file(dir / "run/paper_check.txt").find("16 of 16 figures within tolerance"), std::string::npos)
      << "the paper check beside summary.json";
  // hil compare says so too, and exits 0.
  const auto cmp = run(dir, {bin("hil"), "compare", dir / "run", dir / "run.db"}, 60, "cmp");
  EXPECT_EQ(cmp.code, 0) << cmp.out << cmp.err;
  // An existing recording is never overwritten; --in-process has no bus to record.
  const auto again = run(dir, {bin("hil"), "run", kScenario, "--domain", domain.str(), "--record", dir / "run.db"}, 20, "again");
  EXPECT_EQ(again.code, cli::kUsage);
  EXPECT_NE(again.err.find("run.db: exists"), std::string::npos) << again.err;
  const auto inproc = run(dir, {bin("hil"), "run", kScenario, "--in-process", "--record", dir / "x.db"}, 20, "inproc");
  EXPECT_EQ(inproc.code, cli::kUsage);
  EXPECT_NE(inproc.err.find("not --in-process"), std::string::npos) << inproc.err;
}

TEST(HilRunRecord, InterruptedRunKeepsWhatRanInTheFolderAndTheRecording) {
  TempDir dir;
  TestDomain domain;
  BusProbe probe(domain.id(), "rec-int");
  const auto file = write_scenario(dir, "long.yaml", {{"duration_s: 20.0", "duration_s: 600.0"}});
  auto c = start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--partition", "rec-int", "--out", dir / "run",
                       "--record", dir / "run.db"},
                 "run");
  ASSERT_TRUE(probe.reached("plant", 300)) << read_file(dir / "run.err");
  ::kill(c.pid, SIGINT);
  const auto r = wait(dir, c, "run", 30);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.code, cli::kInterrupted) << r.err;
  EXPECT_NE(r.err.find("hil run: interrupted: interrupted by SIGINT"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("kept"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("recording"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("hil-recorder-db: stopped (interrupted)"), std::string::npos) << r.err;
  const auto s = summary(dir / "run");
  EXPECT_EQ(s["verdict"]["status"].as<std::string>(), "interrupted");
  Reader db(dir / "run.db");
  EXPECT_EQ(db.check(), "ok");
  EXPECT_EQ(db.meta("end_reason"), "interrupted");
  const auto states = rows_of(db, "hil/plant_state");
  EXPECT_GE(states.size(), 300u);
  EXPECT_GE(states.size() + 1, csv_rows(dir / "run/timeseries.csv")) << "the recording holds what the folder holds";
  for (std::size_t k = 0; k < states.size(); ++k) {
    ASSERT_EQ(std::get<std::uint64_t>(states[k].values[0]), k) << "every step up to the interrupt";
  }
  // Where both have a step they agree (the folder's last rows may lack what came after the signal).
  std::string why;
  const auto a = review::load_run(dir / "run", &why);
  ASSERT_TRUE(a) << why;
  const auto b = review::load_run(dir / "run.db", &why);
  ASSERT_TRUE(b) << why;
  // The last step before the signal may be in one and not yet complete in the other: compare
  // up to 0.1 s before the end both cover.
  const auto both = review::compare(*a, *b, review::Tolerances{});
  review::Window w;
  w.to_s = both.to_s - 0.1;
  const auto cmp = review::compare(*a, *b, review::Tolerances{}, {}, w);
  ASSERT_GT(cmp.aligned, 250u);
  for (const auto& d : cmp.signals) EXPECT_EQ(d.max_abs, 0.0) << d.name << " at " << d.max_at_s << " s";
}

}  // namespace
}  // namespace hil::test
