#include "bus.hpp"

#include "hil/config/config.hpp"
#include "hil/run/dds_config.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hil::tools::bus {

void add_bus_options(CLI::App& cmd, BusOptions& o) {
  cmd.add_option("--config", o.config, "a scenario or per-process file: its dds section gives domain and partition")
      ->check(CLI::ExistingFile)
      ->type_name("FILE");
  cmd.add_option("--domain", o.domain, "DDS domain, 0..232 (default: --config's, HIL_DOMAIN_ID, else 42)")
      ->check(cli::integer_in(0, 232))
      ->type_name("N");
  cmd.add_option("--partition", o.partition, "DDS partition (default: --config's, else bench0)")->type_name("NAME");
  cmd.add_option("--keystore", o.keystore, "DDS-Security: the lab keystore (default: --config's dds.security)")
      ->check(CLI::ExistingDirectory)
      ->type_name("DIR");
  cmd.add_option("--identity", o.identity, "DDS-Security: the identity in the keystore (default: the command's role)")
      ->type_name("NAME");
}

Settings load_settings(const BusOptions& o, const char* role) {
  Settings s;
  if (!o.config.empty()) {
    const auto doc = config::Document::load(o.config);
    s.dds = dds::loadDdsConfig(doc.root());
    s.has_run = doc.root().has("run");
    if (s.has_run) s.run = loadRunConfig(doc.root());
    // Only the dds and run sections are ours: the others are the processes' own.
    std::vector<config::Issue> issues;
    for (const auto& i : doc.issues())
      if (i.found != "unknown key") issues.push_back(i);
    if (!issues.empty()) throw config::ConfigError(issues);
    s.file = o.config;
    std::ifstream f(o.config);
    std::stringstream ss;
    ss << f.rdbuf();
    s.text = ss.str();
  } else {
    // No file: the defaults, and HIL_DOMAIN_ID as every process applies it.
    s.dds = dds::loadDdsConfig(config::Document::parse("{}", "(defaults)").root());
  }
  if (o.domain >= 0) s.dds.domain_id = o.domain;
  if (!o.partition.empty()) s.dds.partition = o.partition;
  if (!o.keystore.empty()) {
    s.dds.security.given = true;
    s.dds.security.off = false;
    s.dds.security.keystore = std::filesystem::absolute(o.keystore).lexically_normal().string();
  }
  if (!o.identity.empty()) s.dds.security.identity = o.identity;
  if (s.dds.security.given) {
    // A scenario names no identity: each tool is the identity of its role.
    if (s.dds.security.identity.empty()) s.dds.security.identity = role;
    if (s.dds.security.identity.empty())
      throw config::ConfigError({{"", "--identity", "the identity to join with (this command takes another process's role)", "none"}});
    if (auto issues = dds::security_issues(s.dds.security, s.dds.security.identity); !issues.empty())
      throw config::ConfigError(issues);
  } else if (!o.identity.empty()) {
    throw config::ConfigError({{"", "--identity", "a keystore (--keystore DIR or the file's dds.security)", "none"}});
  }
  return s;
}

std::string where(const dds::DdsConfig& c) {
  return "domain " + std::to_string(c.domain_id) + ", partition " + c.partition;
}

std::string own_name(const char* role) { return std::string(role) + "-" + std::to_string(::getpid()); }

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : sep) + i;
  return s;
}

const dds::TopicInfo* find_topic(const std::string& topic, std::string* why) {
  if (const auto* t = dds::find_topic(topic)) return t;
  // "plant_state" for "hil/plant_state": the table name of a recording.
  if (const auto* t = dds::find_topic("hil/" + topic)) return t;
  std::vector<std::string> names;
  for (const auto& t : dds::topics()) names.push_back(t.name);
  *why = "unknown topic '" + topic + "': expected one of " + join(names, " | ");
  return nullptr;
}

std::string label(const dds::PeerInfo& p) { return p.str(); }

std::vector<std::string> matched(const dds::Directory& d, const dds::MatchSet& m) {
  std::vector<std::string> out;
  for (const auto& p : d.participants())
    if (m.has_participant(p.prefix)) out.push_back(label(p));
  return out;
}

namespace {

template <class T>
class TypedReader final : public AnyReader {
 public:
  TypedReader(dds::Participant& p, const dds::TopicInfo& t, dds::Qos q) : r_(p.reader<T>(q)) {
    info_ = &t;
    schema_ = &fields::schema_of<T>();
  }
  bool take(Taken& out, std::chrono::nanoseconds timeout, bool bytes) override {
    if (!r_->take(s_, timeout, &out.from)) return false;
    const auto t0 = std::chrono::steady_clock::now();
    out.values = fields::values(s_);
    if (bytes) out.bytes = fields::serialize(s_);
    else out.bytes.clear();
    out.decode_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
    return true;
  }
  const dds::MatchSet& matches() const override { return r_->matches(); }

 private:
  std::unique_ptr<dds::Reader<T>> r_;
  T s_;
};

template <class T>
class TypedWriter final : public AnyWriter {
 public:
  TypedWriter(dds::Participant& p, const dds::TopicInfo& t, dds::Qos q) : w_(p.writer<T>(q)) { info_ = &t; }
  bool write(const std::vector<std::uint8_t>& bytes, std::string* why) override {
    if (!fields::deserialize(bytes.data(), bytes.size(), s_, why)) return false;
    return w_->write(s_, why);  // *why names the topic, the reason and the matched readers
  }
  bool wait_acked(std::chrono::nanoseconds timeout) override { return w_->wait_acked(timeout); }
  const dds::MatchSet& matches() const override { return w_->matches(); }

 private:
  std::unique_ptr<dds::Writer<T>> w_;
  T s_;
};

}  // namespace

std::unique_ptr<AnyReader> make_reader(dds::Participant& p, const dds::TopicInfo& t, dds::Qos q) {
#define HIL_BUS_READER(Type, ...) \
  if (std::string(t.type) == "hil::" #Type) return std::make_unique<TypedReader<hil::Type>>(p, t, q);
  HIL_TOPICS(HIL_BUS_READER)
#undef HIL_BUS_READER
  throw std::logic_error(std::string("no reader for ") + t.name);
}

StepGaps::StepGaps(const AnyReader& r) : column_(is_stream(r.info()) ? r.schema().column("step") : -1) {}

std::uint64_t StepGaps::add(const Taken& t) {
  if (column_ < 0) return 0;
  const auto* k = std::get_if<std::uint64_t>(&t.values[static_cast<std::size_t>(column_)]);
  if (!k) return 0;
  std::uint64_t gap = 0;
  auto it = last_.find(t.from.process);
  if (it != last_.end() && *k > it->second + 1) gap = *k - it->second - 1;
  if (it == last_.end() || *k > it->second) last_[t.from.process] = *k;
  missing_ += gap;
  return gap;
}

std::unique_ptr<AnyWriter> make_writer(dds::Participant& p, const dds::TopicInfo& t, dds::Qos q) {
#define HIL_BUS_WRITER(Type, ...) \
  if (std::string(t.type) == "hil::" #Type) return std::make_unique<TypedWriter<hil::Type>>(p, t, q);
  HIL_TOPICS(HIL_BUS_WRITER)
#undef HIL_BUS_WRITER
  throw std::logic_error(std::string("no writer for ") + t.name);
}

Presence::Presence(const dds::DdsConfig& c, const std::string& name, dds::Role role) : p_(c, {name, role}) {}

void Presence::start_heartbeat() {
  health_ = std::make_unique<dds::Health>(p_);
  health_->set_matched(true);
  health_->set_state(dds::ProcessState::kReady);
}

double number(const fields::Schema& s, const std::vector<fields::Value>& row, const std::string& column) {
  const int i = s.column(column);
  if (i < 0 || static_cast<std::size_t>(i) >= row.size()) return std::nan("");
  const auto& v = row[static_cast<std::size_t>(i)];
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* u = std::get_if<std::uint64_t>(&v)) return static_cast<double>(*u);
  if (const auto* n = std::get_if<std::int64_t>(&v)) return static_cast<double>(*n);
  return std::nan("");
}

}  // namespace hil::tools::bus
