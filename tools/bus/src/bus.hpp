// What the bus commands share: the domain and partition options, joining as a monitor,
// readers and writers of a topic known by name only (values and serialized bytes through
// hil::fields), and how a process is named on the terminal.
#pragma once

#include "hil/cli/program.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/fields/fields.hpp"
#include "hil/run/run_config.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hil::tools::bus {

/// --config, --domain, --partition of every bus command.
struct BusOptions {
  std::string config;     ///< a scenario (or per-process) file: its dds (and run) sections
  int domain = -1;        ///< -1: the file's, else HIL_DOMAIN_ID, else 42
  std::string partition;  ///< "": the file's, else bench0
  std::string keystore;   ///< DDS-Security: the lab keystore ("": the file's dds.security, else none)
  std::string identity;   ///< DDS-Security: the identity ("": the file's, else the command's role)
};
void add_bus_options(CLI::App& cmd, BusOptions& o);

/// The settings a bus command runs with.
struct Settings {
  dds::DdsConfig dds;
  RunConfig run;              ///< the file's run section, or the defaults
  bool has_run = false;       ///< the file had a run section
  std::string file;           ///< --config, "" without
  std::string text;           ///< the file's text (for the recording's metadata)
};
/// Reads --config's dds and run sections (other sections are other processes' business)
/// and applies --domain and --partition. Throws config::ConfigError naming file and key.
/// The settings of a bus command whose participant has role `role` ("operator",
/// "monitor", "recorder"; "" when it takes the role of a process, as hil play does).
Settings load_settings(const BusOptions& o, const char* role);

/// "domain 42, partition bench0"
std::string where(const dds::DdsConfig& c);
/// "monitor-4711": a process name of `role` unique on this host.
std::string own_name(const char* role);
/// Splits "a,b,c".
std::vector<std::string> split(const std::string& list);

/// The row of `topic`; nullptr with *why ("unknown topic 'x': expected one of ...").
const dds::TopicInfo* find_topic(const std::string& topic, std::string* why);
/// True for the per-step streams (the topics of the start handshake).
inline bool is_stream(const dds::TopicInfo& t) { return t.handshake; }

/// "plant (host lab2, pid 4711)" for a discovered participant.
std::string label(const dds::PeerInfo& p);
/// The processes (labels) whose endpoints are matched with `m`.
std::vector<std::string> matched(const dds::Directory& d, const dds::MatchSet& m);
/// "a, b and c"
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

/// A taken sample by name: its values (one per column), its serialized bytes, its writer.
struct Taken {
  std::vector<fields::Value> values;
  std::vector<std::uint8_t> bytes;
  dds::Origin from;
  std::int64_t decode_ns = 0;  ///< time spent decoding and serializing it (not waiting)
};

class AnyReader {
 public:
  virtual ~AnyReader() = default;
  /// The next sample within `timeout`; `bytes`: also serialize it.
  virtual bool take(Taken& out, std::chrono::nanoseconds timeout, bool bytes) = 0;
  virtual const dds::MatchSet& matches() const = 0;
  const dds::TopicInfo& info() const { return *info_; }
  const fields::Schema& schema() const { return *schema_; }

 protected:
  const dds::TopicInfo* info_ = nullptr;
  const fields::Schema* schema_ = nullptr;
};
/// A reader of the topic `t` with profile `q`. Throws std::logic_error when the role may not read it.
std::unique_ptr<AnyReader> make_reader(dds::Participant& p, const dds::TopicInfo& t, dds::Qos q);

/// Steps a monitor did not see on a per-step stream (its reader is best-effort,
/// dds::Qos::kMonitor): a gap in a writer's step numbers is that many missing samples.
class StepGaps {
 public:
  explicit StepGaps(const AnyReader& r);
  /// Counts the gap before `t`; returns the steps missing just before it.
  std::uint64_t add(const Taken& t);
  std::uint64_t missing() const { return missing_; }
  /// False when the topic has no step per sample (nothing to count).
  bool counts() const { return column_ >= 0; }

 private:
  int column_ = -1;
  std::map<std::string, std::uint64_t> last_;  // per writer
  std::uint64_t missing_ = 0;
};

class AnyWriter {
 public:
  virtual ~AnyWriter() = default;
  /// Publishes the sample serialized in `bytes` (as recorded); false with *why.
  virtual bool write(const std::vector<std::uint8_t>& bytes, std::string* why) = 0;
  virtual bool wait_acked(std::chrono::nanoseconds timeout) = 0;
  virtual const dds::MatchSet& matches() const = 0;
  const dds::TopicInfo& info() const { return *info_; }

 protected:
  const dds::TopicInfo* info_ = nullptr;
};
std::unique_ptr<AnyWriter> make_writer(dds::Participant& p, const dds::TopicInfo& t, dds::Qos q);

/// A participant of a bus tool with its heartbeat (state ready, endpoints matched: a tool
/// takes part in no run's start handshake).
class Presence {
 public:
  Presence(const dds::DdsConfig& c, const std::string& name, dds::Role role);
  dds::Participant& participant() { return p_; }
  dds::Health& health() { return *health_; }
  void start_heartbeat();

 private:
  dds::Participant p_;
  std::unique_ptr<dds::Health> health_;
};

/// The row's value of `column` as a number (NaN when absent or not a number).
double number(const fields::Schema& s, const std::vector<fields::Value>& row, const std::string& column);

}  // namespace hil::tools::bus
