// The recording file: what is written reads back (values, NaN, nulls beyond a count,
// samples, metadata, processes, hosts), refusals name the file and the reason, a writer
// killed with SIGKILL leaves every committed row readable, and a truncated or corrupted
// file is read up to the damage with where it stopped.
#include "hil/recording/recording.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using hil::fields::Column;
using hil::fields::Kind;
using hil::fields::Value;
using hil::recording::Error;
using hil::recording::Reader;
using hil::recording::Row;
using hil::recording::TopicTable;
using hil::recording::Writer;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "hil-rec-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& n) const { return (path / n).string(); }
};

std::vector<TopicTable> topics() {
  return {
      {"hil/plant_state", "hil::PlantState",
       {{"step", Kind::kUInt}, {"sim_time_s", Kind::kReal}, {"source", Kind::kText}, {"gimbal_angle_rad_count", Kind::kUInt},
        {"gimbal_angle_rad_1", Kind::kReal}, {"gimbal_angle_rad_2", Kind::kReal}, {"final_sample", Kind::kBool},
        {"offset_ns", Kind::kInt}}},
      {"hil/actuator_command", "hil::ActuatorCommand", {{"step", Kind::kUInt}, {"rate_rad_s", Kind::kReal}}},
  };
}

Row state(std::int64_t seq, std::uint64_t step) {
  Row r;
  r.seq = seq;
  r.receive_time_ns = 1700000000000000000LL + seq;
  r.writer = "plant";
  r.values = {step, 0.01 * static_cast<double>(step), std::string("plant, \"A\""), std::uint64_t{1}, 0.5, std::monostate{},
              step % 2 == 0, std::int64_t{-5}};
  r.sample = {0x00, 0x01, 0x00, 0x00, static_cast<std::uint8_t>(step & 0xff)};
  return r;
}

TEST(Recording, WhatIsWrittenReadsBack) {
  TempDir dir;
  const std::string file = dir / "run.db";
  {
    Writer w(file, topics(), {{"scenario_sha256", "abc"}, {"domain", "42"}});
    for (int i = 0; i < 10; ++i) w.add(0, state(2 * i + 1, static_cast<std::uint64_t>(i)));
    Row c;
    c.seq = 2;
    c.writer = "controller";
    c.values = {std::uint64_t{0}, std::numeric_limits<double>::quiet_NaN()};
    w.add(1, c);
    w.add_process({"plant", "plant", "lab1", 4711, "bench0", "01.02", 5});
    w.add_process({"gateway", "gateway", "lab2", 4712, "bench0", "01.03", 6});
    w.add_process({"plant", "plant", "lab1", 4711, "bench0", "01.02", 7});  // once per participant
    EXPECT_EQ(w.rows(0), 10u);
    w.close();
  }
  Reader r(file);
  EXPECT_EQ(r.meta("format"), "hil-recording");
  EXPECT_EQ(r.meta("format_version"), "1");
  EXPECT_EQ(r.meta("scenario_sha256"), "abc");
  EXPECT_EQ(r.meta("hosts"), "lab1,lab2");
  EXPECT_EQ(r.damage(), "");
  ASSERT_EQ(r.topics().size(), 2u);
  const auto* ps = r.topic("hil/plant_state");
  ASSERT_NE(ps, nullptr);
  EXPECT_EQ(r.topic("plant_state"), ps);
  EXPECT_EQ(ps->table, "plant_state");
  EXPECT_EQ(ps->columns, topics()[0].columns) << "the kinds come back from the declared types";
  EXPECT_EQ(r.count(*ps), 10);
  std::uint64_t k = 0;
  const auto end = r.scan(*ps, [&](const Row& row) {
    const Row want = state(static_cast<std::int64_t>(2 * k + 1), k);
    EXPECT_EQ(row.seq, want.seq);
    EXPECT_EQ(row.receive_time_ns, want.receive_time_ns);
    EXPECT_EQ(row.writer, "plant");
    EXPECT_EQ(row.values, want.values) << "row " << k;
    EXPECT_EQ(row.sample, want.sample);
    ++k;
    return true;
  });
  EXPECT_TRUE(end) << end.where;
  EXPECT_EQ(k, 10u);
  // A NaN (SQLite keeps NULL) comes back as NaN; a null beyond a count stays null.
  r.scan(*r.topic("hil/actuator_command"), [](const Row& row) {
    EXPECT_TRUE(std::isnan(std::get<double>(row.values[1])));
    return true;
  });
  // Merged in recorded order over both topics.
  std::vector<std::int64_t> seqs;
  r.scan({ps, r.topic("hil/actuator_command")}, [&](std::size_t, const Row& row) {
    seqs.push_back(row.seq);
    return true;
  });
  ASSERT_EQ(seqs.size(), 11u);
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_LT(seqs[i - 1], seqs[i]);
  const auto procs = r.processes();
  ASSERT_EQ(procs.size(), 2u);
  EXPECT_EQ(procs[1].name, "gateway");
  EXPECT_EQ(procs[1].host, "lab2");
  EXPECT_EQ(procs[1].pid, 4712u);
}

TEST(Recording, AnExistingFileIsNotOverwrittenUnlessAsked) {
  TempDir dir;
  const std::string file = dir / "run.db";
  std::ofstream(file) << "keep me";
  try {
    Writer w(file, topics(), {});
    FAIL() << "overwrote " << file;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kCannotWrite);
    EXPECT_NE(std::string(e.what()).find("exists (give --force"), std::string::npos) << e.what();
  }
  Writer w(file, topics(), {}, true);
  w.close();
  EXPECT_NO_THROW(Reader r(file));
}

void expect_refused(const std::string& file, Error::Kind kind, const std::string& words) {
  try {
    Reader r(file);
    ADD_FAILURE() << file << " was read as a recording";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << "names the file: " << e.what();
  }
}

void sql(const std::string& file, const std::string& statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

TEST(Recording, FilesThatAreNotRecordingsAreRefusedWithTheReason) {
  TempDir dir;
  expect_refused(dir / "missing.db", Error::Kind::kNotARecording, "no such file");
  std::ofstream(dir / "text.db") << "step,omega\n1,2\n";
  expect_refused(dir / "text.db", Error::Kind::kNotARecording, "not an SQLite database");
  std::ofstream(dir / "empty.db");
  expect_refused(dir / "empty.db", Error::Kind::kNotARecording, "not an SQLite database");
  expect_refused(dir.path.string(), Error::Kind::kNotARecording, "is a directory");
  sql(dir / "other.db", "CREATE TABLE t (x)");
  expect_refused(dir / "other.db", Error::Kind::kNotARecording, "without hil metadata");
  sql(dir / "otherfmt.db", "CREATE TABLE meta (key TEXT, value TEXT); INSERT INTO meta VALUES ('format', 'rosbag2')");
  expect_refused(dir / "otherfmt.db", Error::Kind::kNotARecording, "meta.format is 'rosbag2'");
  {
    Writer w(dir / "newer.db", topics(), {});
  }
  sql(dir / "newer.db", "UPDATE meta SET value = '2' WHERE key = 'format_version'");
  expect_refused(dir / "newer.db", Error::Kind::kNewerFormat, "format version 2, newer than this hil reads (up to 1)");
}

TEST(Recording, AWriterKilledWithSigkillLeavesEveryCommittedRowReadable) {
  TempDir dir;
  const std::string file = dir / "killed.db";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Writer w(file, topics(), {});
    for (int i = 0; i < 1000; ++i) w.add(0, state(i + 1, static_cast<std::uint64_t>(i)));
    w.commit();
    for (int i = 1000; i < 1500; ++i) w.add(0, state(i + 1, static_cast<std::uint64_t>(i)));  // never committed
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(fs::exists(file + "-wal")) << "the committed rows are in the write-ahead log";
  Reader r(file);
  std::int64_t rows = 0, last = 0;
  const auto end = r.scan(*r.topic("hil/plant_state"), [&](const Row& row) {
    ++rows;
    last = row.seq;
    return true;
  });
  EXPECT_TRUE(end) << end.where;
  EXPECT_EQ(rows, 1000);
  EXPECT_EQ(last, 1000);
}

// Many rows over many pages, closed cleanly (checkpointed into the file).
std::string big_recording(const TempDir& dir, const std::string& name, int rows) {
  const std::string file = dir / name;
  Writer w(file, topics(), {{"note", "big"}});
  for (int i = 0; i < rows; ++i) w.add(0, state(i + 1, static_cast<std::uint64_t>(i)));
  w.close();
  EXPECT_FALSE(fs::exists(file + "-wal"));
  return file;
}

TEST(Recording, ATruncatedFileIsReadUpToTheDamageAndSaysWhere) {
  TempDir dir;
  const std::string file = big_recording(dir, "cut.db", 20000);
  const auto size = fs::file_size(file);
  fs::resize_file(file, size * 6 / 10);
  try {
    Reader r(file);
    const auto* t = r.topic("hil/plant_state");
    ASSERT_NE(t, nullptr) << r.damage();
    std::int64_t rows = 0, last = 0;
    const auto end = r.scan(*t, [&](const Row& row) {
      ++rows;
      last = row.seq;
      return true;
    });
    ASSERT_FALSE(end) << "a truncated file read as whole (" << rows << " rows)";
    EXPECT_GT(rows, 1000) << "the part before the damage is read";
    EXPECT_LT(rows, 20000);
    EXPECT_NE(end.where.find("hil/plant_state: damaged after seq " + std::to_string(last)), std::string::npos)
        << end.where;
  } catch (const Error& e) {
    ADD_FAILURE() << "refused instead of read up to the damage: " << e.what();
  }
}

TEST(Recording, ACorruptedPageStopsTheReadThereAndSaysWhere) {
  TempDir dir;
  const std::string file = big_recording(dir, "corrupt.db", 20000);
  const auto size = fs::file_size(file);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    const std::string junk(8192, '\xA5');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  Reader r(file);
  const auto* t = r.topic("hil/plant_state");
  ASSERT_NE(t, nullptr);
  std::int64_t rows = 0;
  const auto end = r.scan(*t, [&](const Row&) {
    ++rows;
    return true;
  });
  ASSERT_FALSE(end) << "a corrupted file read as whole";
  EXPECT_GT(rows, 1000);
  EXPECT_NE(end.where.find("damaged after seq"), std::string::npos) << end.where;
}

TEST(Recording, TableNamesAreIdentifiers) {
  EXPECT_EQ(hil::recording::table_name("hil/plant_state"), "plant_state");
  EXPECT_EQ(hil::recording::table_name("rt/odom-2"), "rt_odom_2");
  EXPECT_EQ(hil::recording::table_name("hil/9x"), "t_9x");
}

TEST(Recording, HashesAndTimes) {
  EXPECT_EQ(hil::recording::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hil::recording::utc_text(1700000000123000000LL), "2023-11-14T22:13:20.123Z");
}

}  // namespace
