// Bad input to the bus and recording commands: every command has --help; a bad argument,
// a missing file, a file that is not a recording or one of a newer format, an unknown
// topic or field give a one-line reason and exit 64; an empty domain says nothing was
// discovered and exits 2; a truncated recording is read up to the damage, which is named
// (exit 6).
#include "bustools_harness.hpp"

#include "hil/cli/exit_codes.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>

namespace hil::test {
namespace {

namespace fs = std::filesystem;

const std::string kScenario = source("scenarios/gcmg_roll90.yaml");

std::vector<std::string> hil_args(std::initializer_list<std::string> args) {
  std::vector<std::string> v = {bin("hil")};
  v.insert(v.end(), args.begin(), args.end());
  return v;
}

/// Exit `code` with one line on stderr holding every one of `words`.
void expect_refusal(const Result& r, int code, std::initializer_list<std::string> words, const std::string& what) {
  EXPECT_FALSE(r.timed_out) << what;
  EXPECT_EQ(r.code, code) << what << "\n" << r.out << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": one line, got:\n" << r.err;
  for (const auto& w : words) {
    EXPECT_NE(r.err.find(w), std::string::npos) << what << ": '" << w << "' not in: " << r.err;
  }
}

TEST(BusToolsBadInput, EveryCommandHasHelp) {
  TempDir dir;
  for (const char* cmd : {"topics", "echo", "hz", "status", "target", "estop", "record", "play", "export", "info"}) {
    const auto r = run(dir, hil_args({cmd, "--help"}), 20, cmd);
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << cmd;
    EXPECT_NE(r.out.find("exit codes:"), std::string::npos) << cmd;
  }
}

TEST(BusToolsBadInput, BadArgumentsAreRefusedWithAOneLineReason) {
  TempDir dir;
  std::ofstream(dir / "exists.db") << "x";
  const struct {
    std::vector<std::string> args;
    std::vector<std::string> words;
  } cases[] = {
      {{"echo"}, {"hil echo", "topic"}},
      {{"echo", "hil/plant_sate"}, {"unknown topic 'hil/plant_sate'", "hil/plant_state"}},
      {{"echo", "hil/plant_state", "--field", "omega"}, {"hil/plant_state has no field 'omega'", "omega_B_rad_s"}},
      {{"echo", "hil/plant_state", "--count", "0"}, {"--count"}},
      {{"hz", "nope"}, {"unknown topic 'nope'"}},
      {{"hz", "hil/plant_state", "--window", "abc"}, {"--window", "abc"}},
      {{"status", "--domain", "999"}, {"--domain", "999"}},
      {{"topics", "--partition"}, {"--partition"}},
      {{"target"}, {"--euler321 or --quat"}},
      {{"target", "--euler321", "1,2"}, {"--euler321"}},
      {{"target", "--euler321", "1,2,x"}, {"--euler321", "x"}},
      {{"target", "--quat", "1,1,0,0"}, {"unit quaternion", "1.41421"}},
      {{"target", "--euler321", "0,0,0", "--quat", "1,0,0,0"}, {"excludes"}},
      {{"target", "--euler321", "0,0,0", "--name", "plant"}, {"--name", "role operator", "'plant'"}},
      {{"estop"}, {"--reason"}},
      {{"estop", "--reason", std::string(97, 'x')}, {"--reason", "1..96 characters", "97"}},
      {{"record", "--all"}, {"--out"}},
      {{"record", "-o", dir / "x.db"}, {"nothing to record", "--all"}},
      {{"record", "-o", dir / "x.db", "hil/nope"}, {"unknown topic 'hil/nope'"}},
      {{"record", "-o", dir / "x.db", "--all", "hil/plant_state"}, {"not both"}},
      {{"record", "-o", dir / "x.db", "--all", "--name", "monitor-3"}, {"role recorder", "'monitor-3'"}},
      {{"record", "-o", dir / "x.db", "--all", "--peers", "plant,controller"}, {"does not name this recorder"}},
      {{"record", "-o", dir / "x.db", "--all", "--peers", "plant,robot,recorder"}, {"'robot' is no process name"}},
      {{"record", "-o", dir / "exists.db", "--all"}, {"exists.db exists", "--force"}},
      {{"record", "-o", dir / "x.db", "--all", "--config", dir / "missing.yaml"}, {"--config", "missing.yaml"}},
      {{"play"}, {"recording"}},
      {{"play", dir / "missing.db"}, {"missing.db: no such file"}},
      {{"play", dir / "exists.db"}, {"exists.db is not a recording (not an SQLite database)"}},
      {{"play", dir / "x.db", "--fast", "--rate", "2"}, {"excludes"}},
      {{"play", dir / "x.db", "--as", "gateway"}, {"--as", "gateway"}},
      {{"export", dir / "missing.db", "--csv", dir / "out"}, {"missing.db: no such file"}},
      {{"info", dir / "exists.db"}, {"not a recording"}},
  };
  int n = 0;
  for (const auto& c : cases) {
    std::vector<std::string> argv = {bin("hil")};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const auto r = run(dir, argv, 20, "case" + std::to_string(++n));
    std::string what = "hil";
    for (const auto& a : c.args) what += " " + a;
    EXPECT_EQ(r.code, cli::kUsage) << what << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": one line, got:\n" << r.err;
    for (const auto& w : c.words) {
      EXPECT_NE(r.err.find(w), std::string::npos) << what << ": '" << w << "' not in: " << r.err;
    }
  }
}

TEST(BusToolsBadInput, FilesThatAreNotRecordingsOrOfANewerFormatAreNamed) {
  TempDir dir;
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir / "other.db").c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "CREATE TABLE t (x)", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  {
    recording::Writer w(dir / "newer.db", {{"hil/plant_state", "hil::PlantState", {{"step", fields::Kind::kUInt}}}}, {});
    w.set_meta("format_version", "2");
  }
  expect_refusal(run(dir, hil_args({"export", dir / "other.db", "--csv", dir / "o"}), 20), cli::kUsage,
                 {"other.db is not a recording", "without hil metadata"}, "export other.db");
  expect_refusal(run(dir, hil_args({"play", dir / "newer.db"}), 20), cli::kUsage,
                 {"newer.db is a recording of format version 2", "update hil"}, "play newer.db");
  expect_refusal(run(dir, hil_args({"info", dir / "newer.db"}), 20), cli::kUsage, {"format version 2"}, "info newer.db");
  expect_refusal(run(dir, hil_args({"export", dir / "newer.db"}), 20), cli::kUsage, {"--csv DIR and/or --mcap FILE"},
                 "export without output");
}

TEST(BusToolsBadInput, AnEmptyDomainIsSaidToBeEmpty) {
  TempDir dir;
  TestDomain domain;
  const std::string d = domain.str();
  expect_refusal(run(dir, hil_args({"echo", "hil/plant_state", "--timeout", "1", "--domain", d}), 20), cli::kProcessFailed,
                 {"no writer of hil/plant_state on domain " + d + ", partition bench0 within 1 s"}, "echo");
  expect_refusal(run(dir, hil_args({"hz", "hil/actuator_state", "--timeout", "1", "--domain", d}), 20), cli::kProcessFailed,
                 {"no writer of hil/actuator_state on domain " + d}, "hz");
  expect_refusal(run(dir, hil_args({"status", "--once", "--wait", "1", "--domain", d}), 20), cli::kProcessFailed,
                 {"no process heard on domain " + d + ", partition bench0 within 1 s"}, "status");
  expect_refusal(run(dir, hil_args({"topics", "--wait", "1", "--domain", d}), 20), cli::kProcessFailed,
                 {"nothing discovered on domain " + d}, "topics");
  expect_refusal(run(dir, hil_args({"target", "--euler321", "0,0,0", "--timeout", "1", "--domain", d}), 20),
                 cli::kProcessFailed, {"no controller reads hil/attitude_target on domain " + d, "nothing sent"}, "target");
  expect_refusal(run(dir, hil_args({"estop", "--reason", "test", "--timeout", "1", "--domain", d}), 20), cli::kProcessFailed,
                 {"no gateway reads hil/emergency_stop on domain " + d}, "estop");
  expect_refusal(run(dir, hil_args({"echo", "hil/plant_state", "--timeout", "1", "--domain", d, "--partition", "rig7"}), 20),
                 cli::kProcessFailed, {"partition rig7"}, "echo in another partition");
}

TEST(BusToolsBadInput, ATruncatedRecordingIsReadUpToTheDamageWhichIsNamed) {
  TempDir dir;
  TestDomain domain;
  const std::string db = record_lockstep_run(dir, domain, kScenario, "run.db");
  const std::string cut = dir / "cut.db";
  fs::copy_file(db, cut);
  fs::resize_file(cut, fs::file_size(cut) * 6 / 10);

  const auto info = run(dir, hil_args({"info", cut}), 30, "info");
  EXPECT_EQ(info.code, cli::kOutputIncomplete) << info.err;
  EXPECT_NE(info.err.find("damaged after seq"), std::string::npos) << info.err;
  EXPECT_NE(info.err.find("read up to there"), std::string::npos) << info.err;

  const auto ex = run(dir, hil_args({"export", cut, "--csv", dir / "csv"}), 30, "export");
  EXPECT_EQ(ex.code, cli::kOutputIncomplete) << ex.err;
  EXPECT_NE(ex.err.find("damaged after seq"), std::string::npos) << ex.err;
  EXPECT_NE(ex.err.find("exported up to there"), std::string::npos) << ex.err;
  // What is before the damage is exported.
  recording::Reader whole(db);
  const auto lines = [](const std::string& f) {
    const std::string t = read_file(f);
    return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
  };
  std::size_t exported = 0;
  for (const auto& t : whole.topics()) exported += lines(dir / ("csv/" + t.table + ".csv")) - 1;
  EXPECT_GT(exported, 1000u);
  EXPECT_LT(exported, 8000u);

  // Played up to the damage, into a recorder.
  TestDomain play_domain;
  BusProbe probe(play_domain.id());
  auto rec = start(dir, hil_args({"record", "-o", dir / "replay.db", "--all", "--name", "recorder-x", "--domain", play_domain.str()}),
                   "rec");
  ASSERT_TRUE(probe.heard("recorder-x"));
  const auto play = run(dir, hil_args({"play", cut, "--fast", "--wait-for", "recorder-x", "--domain", play_domain.str()}), 60, "play");
  EXPECT_EQ(play.code, cli::kOutputIncomplete) << play.err;
  EXPECT_NE(play.err.find("damaged after seq"), std::string::npos) << play.err;
  EXPECT_NE(play.err.find("played up to there"), std::string::npos) << play.err;
  ::kill(rec.pid, SIGINT);
  EXPECT_EQ(wait(dir, rec, "rec", 20).code, 0);
}

}  // namespace
}  // namespace hil::test
