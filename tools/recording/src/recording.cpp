#include "hil/recording/recording.hpp"

#include <openssl/evp.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>

namespace hil::recording {

namespace fs = std::filesystem;
using fields::Kind;
using fields::Value;

namespace {

// The recorder's own columns around the decoded ones.
constexpr const char* kSeq = "seq";
constexpr const char* kReceive = "receive_time_ns";
constexpr const char* kWriter = "writer";
constexpr const char* kSample = "sample";

std::string sql_id(const std::string& id) {
  std::string q = "\"";
  for (char c : id) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A string literal: 'it''s'.
std::string sql_text(const std::string& v) {
  std::string q = "'";
  for (char c : v) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string errmsg(sqlite3* db) { return db ? sqlite3_errmsg(db) : "out of memory"; }

bool is_damage(int rc) {
  const int primary = rc & 0xff;
  return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB || primary == SQLITE_IOERR || primary == SQLITE_FORMAT;
}

/// A prepared statement, finalized with its scope.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) { rc_ = sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr); }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK && s_; }
  int rc() const { return rc_; }
  sqlite3_stmt* get() const { return s_; }
  std::string error() const { return errmsg(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  int rc_;
};

std::string column_text(sqlite3_stmt* s, int i) {
  const unsigned char* t = sqlite3_column_text(s, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

void bind_value(sqlite3_stmt* s, int i, const Value& v) {
  struct {
    sqlite3_stmt* s;
    int i;
    void operator()(std::monostate) const { sqlite3_bind_null(s, i); }
    void operator()(double x) const { sqlite3_bind_double(s, i, x); }
    void operator()(std::int64_t x) const { sqlite3_bind_int64(s, i, x); }
    // Kept bit for bit: a reader of a UNSIGNED BIGINT column casts back.
    void operator()(std::uint64_t x) const { sqlite3_bind_int64(s, i, static_cast<sqlite3_int64>(x)); }
    void operator()(bool x) const { sqlite3_bind_int(s, i, x ? 1 : 0); }
    void operator()(const std::string& t) const {
      sqlite3_bind_text(s, i, t.data(), static_cast<int>(t.size()), SQLITE_TRANSIENT);
    }
  } b{s, i};
  std::visit(b, v);
}

Value read_value(sqlite3_stmt* s, int i, Kind k) {
  if (sqlite3_column_type(s, i) == SQLITE_NULL) return std::monostate{};
  switch (k) {
    case Kind::kReal: return sqlite3_column_double(s, i);
    case Kind::kInt: return static_cast<std::int64_t>(sqlite3_column_int64(s, i));
    case Kind::kUInt: return static_cast<std::uint64_t>(sqlite3_column_int64(s, i));
    case Kind::kBool: return sqlite3_column_int(s, i) != 0;
    case Kind::kText: return column_text(s, i);
  }
  return std::monostate{};
}

/// For each real column, the index of the count column of the sequence it is entry k of
/// (and k), so a null entry within the count reads back as the NaN it was.
struct SequenceEntry {
  int count_column = -1;
  std::uint64_t k = 0;
};
std::vector<SequenceEntry> sequence_entries(const std::vector<fields::Column>& cols) {
  std::vector<SequenceEntry> out(cols.size());
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const std::string& n = cols[i].name;
    const auto cut = n.rfind('_');
    if (cols[i].kind != Kind::kReal || cut == std::string::npos || cut + 1 == n.size()) continue;
    const std::string tail = n.substr(cut + 1);
    if (tail.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string count = n.substr(0, cut) + "_count";
    for (std::size_t j = 0; j < cols.size(); ++j)
      if (cols[j].name == count) out[i] = {static_cast<int>(j), std::stoull(tail)};
  }
  return out;
}

void restore_nan(std::vector<Value>& v, const std::vector<fields::Column>& cols, const std::vector<SequenceEntry>& seq) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (cols[i].kind != Kind::kReal || !std::holds_alternative<std::monostate>(v[i])) continue;
    if (seq[i].count_column >= 0) {
      const auto* n = std::get_if<std::uint64_t>(&v[static_cast<std::size_t>(seq[i].count_column)]);
      if (!n || seq[i].k > *n) continue;  // beyond the count: absent
    }
    v[i] = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

std::string table_name(const std::string& topic) {
  std::string t = topic.rfind("hil/", 0) == 0 ? topic.substr(4) : topic;
  for (char& c : t)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  if (t.empty() || std::isdigit(static_cast<unsigned char>(t[0]))) t = "t_" + t;
  return t;
}

// ---------------------------------------------------------------- Writer

Writer::Writer(const std::string& file, const std::vector<TopicTable>& topics,
               const std::map<std::string, std::string>& meta, bool overwrite)
    : file_(file), topics_(topics), counts_(topics.size(), 0) {
  std::error_code ec;
  if (fs::exists(file, ec)) {
    if (!overwrite) throw Error(Error::Kind::kCannotWrite, file + " exists (give --force to overwrite it)");
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file + suffix, ec);
  }
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string why = errmsg(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(Error::Kind::kCannotWrite, "cannot create " + file + ": " + why);
  }
  // WAL: a commit is one append, readers never block the writer, and a crash loses at
  // most the open transaction. synchronous=NORMAL: what is committed survives the
  // process being killed (not a power cut, which is not what this protects against).
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec("BEGIN");
  exec("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  exec("CREATE TABLE topics (topic TEXT PRIMARY KEY, type TEXT NOT NULL, table_name TEXT NOT NULL UNIQUE)");
  exec("CREATE TABLE processes (guid_prefix TEXT PRIMARY KEY, name TEXT, role TEXT, host TEXT, pid INTEGER, "
       "partition TEXT, first_seen_ns INTEGER)");
  if (sqlite3_prepare_v2(db_, "INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", -1, &meta_, nullptr) != SQLITE_OK ||
      sqlite3_prepare_v2(db_,
                         "INSERT OR IGNORE INTO processes (guid_prefix, name, role, host, pid, partition, first_seen_ns) "
                         "VALUES (?, ?, ?, ?, ?, ?, ?)",
                         -1, &process_, nullptr) != SQLITE_OK)
    throw Error(Error::Kind::kCannotWrite, "cannot write " + file + ": " + errmsg(db_));
  std::map<std::string, std::string> m = meta;
  m["format"] = kFormatName;
  m["format_version"] = std::to_string(kFormatVersion);
  for (const auto& [k, v] : m) set_meta(k, v);
  for (const auto& t : topics_) {
    const std::string table = table_name(t.topic);
    std::string create = "CREATE TABLE " + sql_id(table) + " (" + kSeq + " INTEGER PRIMARY KEY, " + kReceive +
                         " INTEGER NOT NULL, " + kWriter + " TEXT";
    std::string insert = "INSERT INTO " + sql_id(table) + " VALUES (?, ?, ?";
    for (const auto& c : t.columns) {
      create += ", " + sql_id(c.name) + " " + fields::sql_type(c.kind);
      insert += ", ?";
    }
    create += std::string(", ") + kSample + " BLOB)";
    insert += ", ?)";
    exec(create);
    exec("INSERT INTO topics (topic, type, table_name) VALUES (" + sql_text(t.topic) + ", " + sql_text(t.type) + ", " +
         sql_text(table) + ")");
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, insert.c_str(), -1, &s, nullptr) != SQLITE_OK)
      throw Error(Error::Kind::kCannotWrite, "cannot write " + file + ": " + errmsg(db_));
    insert_.push_back(s);
  }
  exec("COMMIT");
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil record: %s\n", e.what());
  }
}

void Writer::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : errmsg(db_);
    sqlite3_free(err);
    throw Error(Error::Kind::kCannotWrite, "cannot write " + file_ + ": " + why);
  }
}

void Writer::begin() {
  if (open_transaction_) return;
  exec("BEGIN");
  open_transaction_ = true;
}

int Writer::topic_index(const std::string& topic) const {
  for (std::size_t i = 0; i < topics_.size(); ++i)
    if (topics_[i].topic == topic) return static_cast<int>(i);
  return -1;
}

void Writer::add(int topic, const Row& row) {
  begin();
  const auto t = static_cast<std::size_t>(topic);
  sqlite3_stmt* s = insert_.at(t);
  sqlite3_reset(s);
  sqlite3_bind_int64(s, 1, row.seq);
  sqlite3_bind_int64(s, 2, row.receive_time_ns);
  sqlite3_bind_text(s, 3, row.writer.data(), static_cast<int>(row.writer.size()), SQLITE_TRANSIENT);
  const std::size_t n = topics_[t].columns.size();
  for (std::size_t i = 0; i < n; ++i) bind_value(s, static_cast<int>(4 + i), i < row.values.size() ? row.values[i] : Value{});
  sqlite3_bind_blob(s, static_cast<int>(4 + n), row.sample.data(), static_cast<int>(row.sample.size()), SQLITE_TRANSIENT);
  if (sqlite3_step(s) != SQLITE_DONE)
    throw Error(Error::Kind::kCannotWrite, "cannot write " + file_ + " (" + topics_[t].topic + "): " + errmsg(db_));
  ++counts_[t];
}

void Writer::add_process(const Process& p) {
  begin();
  sqlite3_reset(process_);
  sqlite3_bind_text(process_, 1, p.guid_prefix.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(process_, 2, p.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(process_, 3, p.role.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(process_, 4, p.host.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(process_, 5, p.pid);
  sqlite3_bind_text(process_, 6, p.partition.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(process_, 7, p.first_seen_ns);
  if (sqlite3_step(process_) != SQLITE_DONE)
    throw Error(Error::Kind::kCannotWrite, "cannot write " + file_ + " (processes): " + errmsg(db_));
  if (!p.host.empty() && std::find(hosts_.begin(), hosts_.end(), p.host) == hosts_.end()) {
    hosts_.push_back(p.host);
    std::string all;
    for (const auto& h : hosts_) all += (all.empty() ? "" : ",") + h;
    set_meta("hosts", all);
  }
}

void Writer::set_meta(const std::string& key, const std::string& value) {
  sqlite3_reset(meta_);
  sqlite3_bind_text(meta_, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(meta_, 2, value.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(meta_) != SQLITE_DONE)
    throw Error(Error::Kind::kCannotWrite, "cannot write " + file_ + " (meta " + key + "): " + errmsg(db_));
}

void Writer::commit() {
  if (!open_transaction_) return;
  open_transaction_ = false;
  exec("COMMIT");
}

void Writer::close() {
  if (!db_) return;
  sqlite3* db = db_;
  std::string failure;
  try {
    commit();
  } catch (const Error& e) {
    failure = e.what();
  }
  // A finished recording is one self-contained file: back to a rollback journal, so
  // readers (read-only) need no -wal and -shm beside it. A recorder killed before this
  // leaves WAL mode, which readers handle.
  for (auto* s : insert_) sqlite3_finalize(s);
  insert_.clear();
  sqlite3_finalize(meta_);
  sqlite3_finalize(process_);
  meta_ = process_ = nullptr;
  if (failure.empty()) sqlite3_exec(db, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
  db_ = nullptr;
  // The last connection checkpoints the WAL into the file and removes it.
  if (sqlite3_close(db) != SQLITE_OK && failure.empty()) failure = "cannot close " + file_ + ": " + errmsg(db);
  if (!failure.empty()) throw Error(Error::Kind::kCannotWrite, failure);
}

// ---------------------------------------------------------------- Reader

Reader::Reader(const std::string& file) : file_(file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error(Error::Kind::kNotARecording, file + ": no such file");
  if (fs::is_directory(file, ec)) throw Error(Error::Kind::kNotARecording, file + " is a directory, not a recording");
  {
    char magic[16] = {0};
    std::ifstream f(file, std::ios::binary);
    f.read(magic, sizeof magic);
    if (f.gcount() < 16 || std::memcmp(magic, "SQLite format 3", 16) != 0)
      throw Error(Error::Kind::kNotARecording, file + " is not a recording (not an SQLite database)");
  }
  // Read-only: a recording is never changed by reading it. A recorder killed mid-run
  // leaves its -wal and -shm files beside it, which a read-only connection uses.
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = errmsg(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(Error::Kind::kDamaged, "cannot open " + file + ": " + why);
  }
  {
    auto s = std::make_unique<Statement>(db_, "SELECT key, value FROM meta");
    if (!s->ok() && is_damage(s->rc())) {
      // A file shorter than its header says (a copy cut short, a full disk) is refused by
      // SQLite as a whole; with writable_schema it reads the pages that are there (the
      // connection is read-only all the same), and each table ends at the damage.
      s.reset();
      sqlite3_exec(db_, "PRAGMA writable_schema=ON", nullptr, nullptr, nullptr);
      s = std::make_unique<Statement>(db_, "SELECT key, value FROM meta");
      if (s->ok()) damage_ = "the file is shorter than its header says (truncated)";
    }
    if (!s->ok()) {
      if (is_damage(s->rc()))
        throw Error(Error::Kind::kDamaged, file + " is damaged: its table list is unreadable (" + s->error() + ")");
      throw Error(Error::Kind::kNotARecording, file + " is not a recording (an SQLite database without hil metadata: " +
                                                   s->error() + ")");
    }
    int rc;
    while ((rc = sqlite3_step(s->get())) == SQLITE_ROW) meta_[column_text(s->get(), 0)] = column_text(s->get(), 1);
    if (rc != SQLITE_DONE) damage_ += (damage_.empty() ? "" : "; ") + std::string("meta: ") + s->error();
  }
  if (meta("format") != kFormatName) {
    if (!damage_.empty()) throw Error(Error::Kind::kDamaged, file + " is damaged: its metadata is unreadable (" + damage_ + ")");
    throw Error(Error::Kind::kNotARecording, file + " is not a recording (meta.format is '" + meta("format") +
                                                 "', expected '" + kFormatName + "')");
  }
  const std::string version = meta("format_version");
  char* end = nullptr;
  const long v = std::strtol(version.c_str(), &end, 10);
  if (version.empty() || *end != '\0' || v < 1)
    throw Error(Error::Kind::kNotARecording, file + " is not a recording (meta.format_version is '" + version + "')");
  if (v > kFormatVersion)
    throw Error(Error::Kind::kNewerFormat, file + " is a recording of format version " + version +
                                               ", newer than this hil reads (up to " + std::to_string(kFormatVersion) +
                                               "): update hil");
  Statement s(db_, "SELECT topic, type, table_name FROM topics ORDER BY rowid");
  if (!s.ok()) throw Error(Error::Kind::kDamaged, file + " is damaged: its topic list is unreadable (" + s.error() + ")");
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
    Topic t{column_text(s.get(), 0), column_text(s.get(), 1), column_text(s.get(), 2), {}};
    Statement info(db_, "PRAGMA table_info(" + sql_id(t.table) + ")");
    int irc = SQLITE_DONE;
    while (info.ok() && (irc = sqlite3_step(info.get())) == SQLITE_ROW) {
      const std::string name = column_text(info.get(), 1);
      if (name == kSeq || name == kReceive || name == kWriter || name == kSample) continue;
      const auto kind = fields::kind_of_sql_type(column_text(info.get(), 2));
      t.columns.push_back({name, kind ? *kind : Kind::kReal});
    }
    if (!info.ok() || irc != SQLITE_DONE || t.columns.empty()) {
      damage_ += (damage_.empty() ? "" : "; ") + t.topic + ": its table " + t.table + " is unreadable";
      continue;
    }
    topics_.push_back(std::move(t));
  }
  if (rc != SQLITE_DONE) damage_ += (damage_.empty() ? "" : "; ") + std::string("topics: ") + s.error();
}

Reader::~Reader() { sqlite3_close(db_); }

std::string Reader::meta(const std::string& key, const std::string& def) const {
  const auto it = meta_.find(key);
  return it == meta_.end() ? def : it->second;
}

const Reader::Topic* Reader::topic(const std::string& name) const {
  for (const auto& t : topics_)
    if (t.topic == name || t.table == name) return &t;
  return nullptr;
}

std::vector<Process> Reader::processes() const {
  std::vector<Process> out;
  Statement s(db_, "SELECT name, role, host, pid, partition, guid_prefix, first_seen_ns FROM processes ORDER BY first_seen_ns");
  if (!s.ok()) return out;
  while (sqlite3_step(s.get()) == SQLITE_ROW)
    out.push_back({column_text(s.get(), 0), column_text(s.get(), 1), column_text(s.get(), 2),
                   static_cast<std::uint32_t>(sqlite3_column_int64(s.get(), 3)), column_text(s.get(), 4),
                   column_text(s.get(), 5), sqlite3_column_int64(s.get(), 6)});
  return out;
}

std::int64_t Reader::count(const Topic& t) const {
  Statement s(db_, "SELECT count(*) FROM " + sql_id(t.table));
  if (!s.ok() || sqlite3_step(s.get()) != SQLITE_ROW) return -1;
  return sqlite3_column_int64(s.get(), 0);
}

std::string Reader::check() const {
  Statement s(db_, "PRAGMA quick_check");
  if (!s.ok()) return s.error();
  std::string out;
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) out += (out.empty() ? "" : "; ") + column_text(s.get(), 0);
  if (rc != SQLITE_DONE) out += (out.empty() ? "" : "; ") + s.error();
  return out;
}

namespace {

/// One topic's rows in seq order, one at a time.
class Cursor {
 public:
  Cursor(sqlite3* db, const Reader::Topic& t, bool with_sample)
      : t_(t), seq_entries_(sequence_entries(t.columns)),
        s_(db, "SELECT " + std::string(kSeq) + ", " + kReceive + ", " + kWriter + columns(t) +
                   (with_sample ? std::string(", ") + kSample : std::string()) + " FROM " + sql_id(t.table) +
                   " ORDER BY " + kSeq),
        with_sample_(with_sample) {}

  /// Steps to the next row: true with `row` filled, false at the end or the damage.
  bool next() {
    if (done_) return false;
    if (!s_.ok()) return stop(s_.error());
    const int rc = sqlite3_step(s_.get());
    if (rc == SQLITE_DONE) {
      done_ = true;
      return false;
    }
    if (rc != SQLITE_ROW) return stop(s_.error());
    sqlite3_stmt* s = s_.get();
    row.seq = sqlite3_column_int64(s, 0);
    row.receive_time_ns = sqlite3_column_int64(s, 1);
    row.writer = column_text(s, 2);
    row.values.resize(t_.columns.size());
    for (std::size_t i = 0; i < t_.columns.size(); ++i)
      row.values[i] = read_value(s, static_cast<int>(3 + i), t_.columns[i].kind);
    restore_nan(row.values, t_.columns, seq_entries_);
    if (with_sample_) {
      const int b = static_cast<int>(3 + t_.columns.size());
      const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, b));
      row.sample.assign(p, p + sqlite3_column_bytes(s, b));
    }
    ++read_;
    last_seq_ = row.seq;
    return true;
  }
  ReadEnd end() const { return end_; }
  Row row;

 private:
  static std::string columns(const Reader::Topic& t) {
    std::string c;
    for (const auto& col : t.columns) c += ", " + sql_id(col.name);
    return c;
  }
  bool stop(const std::string& why) {
    done_ = true;
    end_.damaged = true;
    end_.where = t_.topic + ": damaged " +
                 (read_ ? "after seq " + std::to_string(last_seq_) + " (" + std::to_string(read_) + " rows read)"
                        : std::string("before its first row")) +
                 ": " + why;
    return false;
  }
  const Reader::Topic& t_;
  std::vector<SequenceEntry> seq_entries_;
  Statement s_;
  bool with_sample_;
  bool done_ = false;
  std::int64_t read_ = 0, last_seq_ = 0;
  ReadEnd end_;
};

}  // namespace

ReadEnd Reader::scan(const Topic& t, const std::function<bool(const Row&)>& f, bool with_sample) const {
  Cursor c(db_, t, with_sample);
  while (c.next())
    if (!f(c.row)) break;
  return c.end();
}

ReadEnd Reader::scan(const std::vector<const Topic*>& ts, const std::function<bool(std::size_t, const Row&)>& f,
                     bool with_sample, bool stop_at_damage) const {
  std::vector<std::unique_ptr<Cursor>> cs;
  std::vector<bool> has, reported;
  for (const Topic* t : ts) {
    cs.push_back(std::make_unique<Cursor>(db_, *t, with_sample));
    has.push_back(cs.back()->next());
    reported.push_back(false);
  }
  ReadEnd end;
  auto note = [&](std::size_t i) {
    if (reported[i] || has[i] || !cs[i]->end().damaged) return false;
    reported[i] = true;
    end.where += (end.damaged ? "; " : "") + cs[i]->end().where;
    end.damaged = true;
    return true;
  };
  for (;;) {
    bool damaged_now = false;
    for (std::size_t i = 0; i < cs.size(); ++i) damaged_now = note(i) || damaged_now;
    if (damaged_now && stop_at_damage) return end;
    std::size_t at = cs.size();
    for (std::size_t i = 0; i < cs.size(); ++i)
      if (has[i] && (at == cs.size() || cs[i]->row.seq < cs[at]->row.seq)) at = i;
    if (at == cs.size()) return end;
    if (!f(at, cs[at]->row)) return end;
    has[at] = cs[at]->next();
  }
}

// ---------------------------------------------------------------- helpers

std::string sha256_hex(const std::string& text) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(text.data(), text.size(), md, &n, EVP_sha256(), nullptr);
  std::string hex;
  char b[3];
  for (unsigned int i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", md[i]);
    hex += b;
  }
  return hex;
}

std::string utc_text(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char b[48];
  std::snprintf(b, sizeof b, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>((ns / 1000000) % 1000));
  return b;
}

}  // namespace hil::recording
