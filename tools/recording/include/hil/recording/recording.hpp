// A recording of a bench run: one SQLite file (docs/recording.md). One table per topic
// with the decoded columns of its samples (hil/fields/columns.hpp) between the recorder's
// own (seq, receive_time_ns, writer) and the serialized sample; a metadata table; the
// processes seen. No DDS: `hil export` reads a recording in a build without it.
//
// The writer runs in WAL mode and commits when told (the recorder: at least every
// second), so a recorder killed with SIGKILL loses at most its open transaction and
// leaves a file SQLite opens. The reader reads a damaged file up to the damage and says
// where it stopped.
#pragma once

#include "hil/fields/columns.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace hil::recording {

/// The format this build writes, and the newest it reads.
inline constexpr int kFormatVersion = 1;
/// meta.format of every recording.
inline constexpr const char* kFormatName = "hil-recording";

/// A file that is not a recording, a recording of a newer format, or one too damaged to
/// open: what() is the one-line reason, naming the file.
class Error : public std::runtime_error {
 public:
  enum class Kind { kNotARecording, kNewerFormat, kDamaged, kCannotWrite };
  Error(Kind k, const std::string& what) : std::runtime_error(what), kind_(k) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// A topic's table: its decoded columns, in order.
struct TopicTable {
  std::string topic;  ///< "hil/plant_state"
  std::string type;   ///< "hil::PlantState"
  std::vector<fields::Column> columns;
};

/// "hil/plant_state" -> "plant_state": the table of a topic (letters, digits and '_').
std::string table_name(const std::string& topic);

/// One recorded sample.
struct Row {
  std::int64_t seq = 0;              ///< the order the recorder took samples in, over every topic, from 1
  std::int64_t receive_time_ns = 0;  ///< reception at the recorder (CLOCK_REALTIME), ns
  std::string writer;                ///< the writing process's name from discovery ("" if unknown)
  std::vector<fields::Value> values; ///< one per column of its table
  std::vector<std::uint8_t> sample;  ///< the serialized sample (CDR, encapsulation included)
};

/// A process seen on the bus during the recording.
struct Process {
  std::string name, role, host;
  std::uint32_t pid = 0;
  std::string partition;
  std::string guid_prefix;      ///< its participant's GUID prefix
  std::int64_t first_seen_ns = 0;
};

class Writer {
 public:
  /// Creates `file` (an existing one is refused unless `overwrite`) with a table per
  /// topic and the metadata `meta` (format and format_version are added). Throws Error.
  Writer(const std::string& file, const std::vector<TopicTable>& topics,
         const std::map<std::string, std::string>& meta, bool overwrite = false);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Index of a topic in the constructor's list; -1 if not recorded.
  int topic_index(const std::string& topic) const;
  /// Adds a row to the open transaction (opened as needed). Throws Error.
  void add(int topic, const Row& row);
  /// Records a process (once per GUID prefix) and keeps meta.hosts current.
  void add_process(const Process& p);
  void set_meta(const std::string& key, const std::string& value);
  /// Commits the open transaction: everything added so far survives a crash. Throws Error.
  void commit();
  /// Commits and closes (the destructor does it too, without throwing).
  void close();
  std::uint64_t rows(int topic) const { return counts_.at(static_cast<std::size_t>(topic)); }
  const std::string& file() const { return file_; }

 private:
  void exec(const std::string& sql);
  void begin();
  std::string file_;
  sqlite3* db_ = nullptr;
  std::vector<TopicTable> topics_;
  std::vector<sqlite3_stmt*> insert_;
  std::vector<std::uint64_t> counts_;
  sqlite3_stmt* meta_ = nullptr;
  sqlite3_stmt* process_ = nullptr;
  std::vector<std::string> hosts_;
  bool open_transaction_ = false;
};

/// Where a read stopped: nothing (the whole table was read) or the damage.
struct ReadEnd {
  bool damaged = false;
  std::string where;  ///< "hil/plant_state: damaged after seq 1234 (row 1200): database disk image is malformed"
  explicit operator bool() const { return !damaged; }
};

class Reader {
 public:
  struct Topic {
    std::string topic, type, table;
    std::vector<fields::Column> columns;  ///< the decoded columns (kinds from their declared types)
  };

  /// Opens a recording without changing it. Throws Error: no such file, not a recording,
  /// a newer format, too damaged to read its tables.
  explicit Reader(const std::string& file);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& file() const { return file_; }
  const std::map<std::string, std::string>& meta() const { return meta_; }
  std::string meta(const std::string& key, const std::string& def = "") const;
  const std::vector<Topic>& topics() const { return topics_; }
  /// By topic name ("hil/plant_state") or table name ("plant_state"); nullptr if absent.
  const Topic* topic(const std::string& name) const;
  /// Where reading the metadata, topics or processes stopped (empty when whole).
  const std::string& damage() const { return damage_; }
  std::vector<Process> processes() const;

  /// Every row of `t` in recorded order: f(row) returns false to stop early. A real
  /// NaN (which SQLite keeps as NULL) comes back as NaN: a null real is a sequence entry
  /// beyond its count only. `with_sample`: also read the serialized sample.
  ReadEnd scan(const Topic& t, const std::function<bool(const Row&)>& f, bool with_sample = true) const;
  /// The rows of several topics merged in recorded order (seq): f(index into `ts`, row).
  /// A damaged table ends the whole read there (`stop_at_damage`: what follows would be
  /// out of order with what is missing), or only its own part (the others go on; every
  /// damage is in the result).
  ReadEnd scan(const std::vector<const Topic*>& ts, const std::function<bool(std::size_t, const Row&)>& f,
               bool with_sample = true, bool stop_at_damage = true) const;
  /// Rows of a topic (a count, without reading them; -1 when damaged).
  std::int64_t count(const Topic& t) const;
  /// SQLite's own check of the file's structure: "ok", or what is wrong.
  std::string check() const;

 private:
  std::string file_;
  sqlite3* db_ = nullptr;
  std::map<std::string, std::string> meta_;
  std::vector<Topic> topics_;
  std::string damage_;
};

/// SHA-256 of a text as 64 hex digits (the scenario's hash in the metadata).
std::string sha256_hex(const std::string& text);
/// "2024-05-01T12:03:04.123Z" for a CLOCK_REALTIME time in ns.
std::string utc_text(std::int64_t ns);

}  // namespace hil::recording
