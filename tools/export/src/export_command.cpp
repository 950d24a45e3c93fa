#include "hil/tools/export_command.hpp"

#include "hil/mcap/writer.hpp"
#include "hil/recording/recording.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

namespace hil::tools {

namespace {

namespace fs = std::filesystem;
using fields::Kind;
using fields::Value;
using recording::Reader;
using recording::Row;

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

/// Opens a recording; on refusal prints the reason and sets *rc.
std::unique_ptr<Reader> open(const std::string& cmd, const std::string& file, int* rc) {
  try {
    return std::make_unique<Reader>(file);
  } catch (const recording::Error& e) {
    std::fprintf(stderr, "hil %s: %s\n", cmd.c_str(), e.what());
    *rc = e.kind() == recording::Error::Kind::kDamaged ? cli::kOutputIncomplete : cli::kUsage;
    return nullptr;
  }
}

/// The recorded topics asked for (all by default); nullopt after naming an unknown one.
std::optional<std::vector<const Reader::Topic*>> chosen(const std::string& cmd, const Reader& r, const std::string& list) {
  std::vector<const Reader::Topic*> out;
  if (list.empty()) {
    for (const auto& t : r.topics()) out.push_back(&t);
    return out;
  }
  for (const auto& name : split(list)) {
    const auto* t = r.topic(name);
    if (!t) t = r.topic("hil/" + name);
    if (!t) {
      std::string known;
      for (const auto& x : r.topics()) known += (known.empty() ? "" : ", ") + x.topic;
      std::fprintf(stderr, "hil %s: %s has no topic '%s' (recorded: %s)\n", cmd.c_str(), r.file().c_str(), name.c_str(),
                   known.c_str());
      return std::nullopt;
    }
    out.push_back(t);
  }
  return out;
}

/// Which columns of a topic carry data: a sequence's entries up to the largest count
/// recorded (entries past it are null in every row), everything else.
std::vector<bool> used_columns(const Reader& r, const Reader::Topic& t, std::string* damage) {
  std::map<std::string, std::uint64_t> max_count;
  std::vector<int> count_of(t.columns.size(), -1);
  std::vector<std::uint64_t> entry(t.columns.size(), 0);
  for (std::size_t i = 0; i < t.columns.size(); ++i) {
    const std::string& n = t.columns[i].name;
    const auto cut = n.rfind('_');
    if (cut == std::string::npos || n.find_first_not_of("0123456789", cut + 1) != std::string::npos || cut + 1 == n.size())
      continue;
    for (std::size_t j = 0; j < t.columns.size(); ++j)
      if (t.columns[j].name == n.substr(0, cut) + "_count") {
        count_of[i] = static_cast<int>(j);
        entry[i] = std::stoull(n.substr(cut + 1));
      }
  }
  std::vector<std::uint64_t> most(t.columns.size(), 0);
  const auto end = r.scan(t, [&](const Row& row) {
    for (std::size_t i = 0; i < t.columns.size(); ++i)
      if (const auto* u = std::get_if<std::uint64_t>(&row.values[i]))
        if (*u > most[i]) most[i] = *u;
    return true;
  }, false);
  if (!end) *damage = end.where;
  std::vector<bool> used(t.columns.size(), true);
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (count_of[i] >= 0) used[i] = entry[i] <= most[static_cast<std::size_t>(count_of[i])];
  return used;
}

const char* json_type(Kind k) {
  switch (k) {
    case Kind::kReal: return "number";
    case Kind::kInt:
    case Kind::kUInt: return "integer";
    case Kind::kBool: return "boolean";
    case Kind::kText: return "string";
  }
  return "string";
}

/// One value as JSON; false for what JSON cannot hold (null, NaN, infinity): left out.
bool json_value(const Value& v, std::string& out) {
  if (std::holds_alternative<std::monostate>(v)) return false;
  if (const auto* d = std::get_if<double>(&v)) {
    if (!std::isfinite(*d)) return false;
    out += fields::csv_cell(v);
    return true;
  }
  if (const auto* b = std::get_if<bool>(&v)) {
    out += *b ? "true" : "false";
    return true;
  }
  if (const auto* s = std::get_if<std::string>(&v)) {
    out += nlohmann::json(*s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return true;
  }
  out += fields::csv_cell(v);
  return true;
}

struct ExportOptions {
  std::string file, csv_dir, mcap_file, topics;
};

int export_csv(const Reader& r, const std::vector<const Reader::Topic*>& ts, const std::string& dir,
               std::vector<std::string>& damage) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "hil export: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return cli::kOutputIncomplete;
  }
  for (const auto* t : ts) {
    std::string d;
    const auto used = used_columns(r, *t, &d);
    const std::string path = (fs::path(dir) / (t->table + ".csv")).string();
    std::ofstream f(path);
    std::string head = "seq,receive_time_ns,writer";
    for (std::size_t i = 0; i < t->columns.size(); ++i)
      if (used[i]) head += "," + t->columns[i].name;
    f << head << "\n";
    std::uint64_t rows = 0;
    const auto end = r.scan(*t, [&](const Row& row) {
      std::string line = std::to_string(row.seq) + "," + std::to_string(row.receive_time_ns) + "," + fields::csv_cell(row.writer);
      for (std::size_t i = 0; i < t->columns.size(); ++i)
        if (used[i]) line += "," + fields::csv_cell(row.values[i]);
      f << line << "\n";
      ++rows;
      return true;
    }, false);
    f.close();
    if (!f) {
      std::fprintf(stderr, "hil export: cannot write %s (disk full or read-only?)\n", path.c_str());
      return cli::kOutputIncomplete;
    }
    if (!end) damage.push_back(end.where);
    std::printf("%s: %llu rows of %s\n", path.c_str(), static_cast<unsigned long long>(rows), t->topic.c_str());
  }
  return cli::kDone;
}

int export_mcap(const Reader& r, const std::vector<const Reader::Topic*>& ts, const std::string& file,
                std::vector<std::string>& damage) {
  try {
    mcap::Writer w(file, "hil export " + cli::version());
    std::vector<std::uint16_t> channels;
    std::vector<std::vector<bool>> used;
    std::vector<int> source_time;
    for (const auto* t : ts) {
      std::string d;
      used.push_back(used_columns(r, *t, &d));
      // A flat object: one property per column, its unit in its name and description.
      nlohmann::ordered_json props;
      props["seq"] = {{"type", "integer"}, {"description", "order of reception by the recorder, over every topic"}};
      props["receive_time_ns"] = {{"type", "integer"}, {"description", "ns, reception at the recorder (CLOCK_REALTIME)"}};
      props["writer"] = {{"type", "string"}, {"description", "the writing process (discovery)"}};
      int st = -1;
      for (std::size_t i = 0; i < t->columns.size(); ++i) {
        if (!used.back()[i]) continue;
        const auto& c = t->columns[i];
        nlohmann::ordered_json p = {{"type", json_type(c.kind)}};
        const std::string unit = fields::unit_of(c.name);
        if (!unit.empty()) p["description"] = unit;
        props[c.name] = p;
        if (c.name == "source_time_ns") st = static_cast<int>(i);
      }
      source_time.push_back(st);
      const nlohmann::ordered_json schema = {
          {"title", t->type},
          {"description", t->topic + " as recorded by hil record (docs/recording.md)"},
          {"type", "object"},
          {"properties", props}};
      const auto sid = w.add_schema(t->type, "jsonschema", schema.dump());
      channels.push_back(w.add_channel(sid, t->topic, "json", {{"type", t->type}, {"table", t->table}}));
    }
    std::map<std::string, std::string> meta = r.meta();
    w.add_metadata("hil.recording", meta);
    std::vector<std::uint32_t> sequence(ts.size(), 0);
    const auto end = r.scan(ts, [&](std::size_t i, const Row& row) {
      const auto* t = ts[i];
      std::string m = "{\"seq\":" + std::to_string(row.seq) + ",\"receive_time_ns\":" + std::to_string(row.receive_time_ns) +
                      ",\"writer\":" + nlohmann::json(row.writer).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      for (std::size_t c = 0; c < t->columns.size(); ++c) {
        if (!used[i][c]) continue;
        std::string v;
        if (!json_value(row.values[c], v)) continue;
        m += ",\"" + t->columns[c].name + "\":" + v;
      }
      m += "}";
      std::uint64_t published = static_cast<std::uint64_t>(row.receive_time_ns);
      if (source_time[i] >= 0)
        if (const auto* s = std::get_if<std::int64_t>(&row.values[static_cast<std::size_t>(source_time[i])]))
          if (*s > 0) published = static_cast<std::uint64_t>(*s);
      w.add_message(channels[i], ++sequence[i], static_cast<std::uint64_t>(row.receive_time_ns), published, m);
      return true;
    }, false, false);
    w.close();
    if (!end) damage.push_back(end.where);
    std::printf("%s: %llu messages on %zu channels (JSON Schema + JSON)\n", file.c_str(),
                static_cast<unsigned long long>(w.messages()), ts.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil export: %s\n", e.what());
    return cli::kOutputIncomplete;
  }
  return cli::kDone;
}

int export_run(const ExportOptions& o) {
  if (o.csv_dir.empty() && o.mcap_file.empty()) {
    std::fprintf(stderr, "hil export: nothing to write: give --csv DIR and/or --mcap FILE\n");
    return cli::kUsage;
  }
  int rc = cli::kDone;
  const auto r = open("export", o.file, &rc);
  if (!r) return rc;
  const auto ts = chosen("export", *r, o.topics);
  if (!ts) return cli::kUsage;
  std::vector<std::string> damage;
  if (!r->damage().empty()) damage.push_back(r->damage());
  if (!o.csv_dir.empty()) rc = export_csv(*r, *ts, o.csv_dir, damage);
  if (rc == cli::kDone && !o.mcap_file.empty()) rc = export_mcap(*r, *ts, o.mcap_file, damage);
  if (rc != cli::kDone) return rc;
  if (!damage.empty()) {
    for (const auto& d : damage) std::fprintf(stderr, "hil export: %s: %s; exported up to there\n", o.file.c_str(), d.c_str());
    return cli::kOutputIncomplete;
  }
  return cli::kDone;
}

// ---- hil info

int info(const std::string& file) {
  int rc = cli::kDone;
  const auto r = open("info", file, &rc);
  if (!r) return rc;
  std::printf("%s: recording format %s, %s\n", file.c_str(), r->meta("format_version").c_str(),
              r->meta("hil_version", "?").c_str());
  for (const char* k : {"start_time_utc", "end_time_utc", "end_reason", "recorder", "domain", "partition", "peers",
                        "scenario_file", "scenario_name", "clock", "scenario_sha256", "hosts"}) {
    const std::string v = r->meta(k);
    if (!v.empty()) std::printf("  %-16s %s\n", k, v.c_str());
  }
  std::vector<std::string> damage;
  if (!r->damage().empty()) damage.push_back(r->damage());
  std::printf("topics:\n");
  for (const auto& t : r->topics()) {
    std::int64_t rows = 0, first = 0, last = 0;
    std::set<std::string> writers;
    const auto end = r->scan(t, [&](const Row& row) {
      if (rows++ == 0) first = row.receive_time_ns;
      last = row.receive_time_ns;
      writers.insert(row.writer);
      return true;
    }, false);
    if (!end) damage.push_back(end.where);
    std::string ws;
    for (const auto& w : writers) ws += (ws.empty() ? "" : ", ") + w;
    std::printf("  %-22s %-22s %8lld samples over %8.2f s  from %s\n", t.topic.c_str(), t.type.c_str(),
                static_cast<long long>(rows), static_cast<double>(last - first) * 1e-9, ws.empty() ? "-" : ws.c_str());
  }
  const auto procs = r->processes();
  if (!procs.empty()) {
    std::printf("processes:\n");
    for (const auto& p : procs)
      std::printf("  %-16s %-10s host %s, pid %u\n", p.name.c_str(), p.role.c_str(), p.host.c_str(), p.pid);
  }
  for (const auto& d : damage) std::fprintf(stderr, "hil info: %s: %s; read up to there\n", file.c_str(), d.c_str());
  return damage.empty() ? cli::kDone : cli::kOutputIncomplete;
}

}  // namespace

void add_export_commands(cli::Program& hil) {
  {
    auto o = std::make_shared<ExportOptions>();
    auto& cmd = hil.command("export", "write a recording as one CSV per topic and/or an MCAP file (Foxglove, PlotJuggler)",
                            [o] { return export_run(*o); });
    cmd.add_option("recording", o->file, "a recording made by hil record")->required()->type_name("FILE");
    cmd.add_option("--csv", o->csv_dir, "write DIR/TABLE.csv for each topic (seq, receive time, writer, the columns)")
        ->type_name("DIR");
    cmd.add_option("--mcap", o->mcap_file, "write an MCAP file: one channel per topic, JSON Schema + JSON messages")
        ->type_name("FILE");
    cmd.add_option("--topics", o->topics, "only these topics (default: all)")->type_name("LIST");
    cmd.footer("A damaged recording is exported up to the damage, which is named, and exits 6.\n\n" + cli::exit_code_table());
  }
  {
    auto file = std::make_shared<std::string>();
    auto& cmd = hil.command("info", "what a recording holds: metadata, topics with their samples and writers, processes",
                            [file] { return info(*file); });
    cmd.add_option("recording", *file, "a recording made by hil record")->required()->type_name("FILE");
  }
}

}  // namespace hil::tools
