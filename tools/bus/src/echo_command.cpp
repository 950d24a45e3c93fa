// `hil echo TOPIC`: every sample of a topic decoded, with units, as text or CSV.
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/recording/recording.hpp"
#include "hil/run/shutdown.hpp"

#include <chrono>
#include <cstdio>

namespace hil::tools::bus {

namespace {

using namespace std::chrono;

struct EchoOptions {
  BusOptions bus;
  std::string topic;
  std::vector<std::string> fields;
  bool once = false;
  bool csv = false;
  long count = 0;
  double timeout_s = 5.0;
};

std::string with_unit(const fields::Field& f, const std::string& text) {
  const std::string u = fields::unit_of(f.column);
  return u.empty() ? text : text + " " + u;
}

int echo(const EchoOptions& o) {
  std::string why;
  const dds::TopicInfo* topic = find_topic(o.topic, &why);
  if (!topic) {
    std::fprintf(stderr, "hil echo: %s\n", why.c_str());
    return cli::kUsage;
  }
  const fields::Schema& schema = *fields::schema(topic->type);
  // The columns asked for: a field gives all its columns, a column itself.
  std::vector<const fields::Field*> picked;
  std::vector<std::size_t> columns;
  for (const auto& name : o.fields) {
    const fields::Field* f = schema.field(name);
    if (!f) {
      std::string known;
      for (const auto& x : schema.fields) known += (known.empty() ? "" : ", ") + x.path;
      std::fprintf(stderr, "hil echo: %s has no field '%s' (fields: %s)\n", topic->name, name.c_str(), known.c_str());
      return cli::kUsage;
    }
    picked.push_back(f);
    const int c = schema.column(name);
    if (c >= 0 && f->width > 1) columns.push_back(static_cast<std::size_t>(c));
    else
      for (std::size_t i = 0; i < f->width; ++i) columns.push_back(f->first + i);
  }
  if (o.fields.empty())
    for (std::size_t i = 0; i < schema.columns.size(); ++i) columns.push_back(i);

  const Settings s = load_settings(o.bus, "monitor");
  install_shutdown_handlers();
  Presence me(s.dds, own_name("monitor"), dds::Role::kMonitor);
  // A monitor never slows or disturbs a run: best-effort, so it never holds a writer back
  // nor asks for repairs (docs/fastdds.md#monitor-deadlock). What it did not see is said.
  auto reader = make_reader(me.participant(), *topic, topic->monitor());
  me.start_heartbeat();
  StepGaps gaps(*reader);
  auto done = [&] {
    if (gaps.missing() > 0)
      std::fprintf(stderr, "hil echo: %llu steps of %s not seen (a monitor reads best-effort; hil record keeps every sample)\n",
                   static_cast<unsigned long long>(gaps.missing()), topic->name);
    return cli::kDone;
  };

  const auto start = steady_clock::now();
  const auto deadline = start + duration_cast<steady_clock::duration>(duration<double>(o.timeout_s));
  const long limit = o.once ? 1 : o.count;
  long shown = 0;
  if (o.csv) {
    std::string head = "receive_time_ns,writer";
    for (std::size_t c : columns) head += "," + schema.columns[c].name;
    std::printf("%s\n", head.c_str());
  }
  Taken t;
  for (;;) {
    if (shutdown_requested()) return done();
    if (!reader->take(t, milliseconds(100), false)) {
      if (shown == 0 && steady_clock::now() > deadline) {
        const auto writers = matched(me.participant().directory(), reader->matches());
        if (writers.empty())
          std::fprintf(stderr, "hil echo: no writer of %s on %s within %g s\n", topic->name, where(s.dds).c_str(),
                       o.timeout_s);
        else
          std::fprintf(stderr, "hil echo: no sample on %s within %g s (writers: %s)\n", topic->name, o.timeout_s,
                       join(writers).c_str());
        return cli::kProcessFailed;
      }
      continue;
    }
    gaps.add(t);
    const std::string writer = t.from.process.empty() ? "?" : t.from.process;
    if (o.csv) {
      std::string line = std::to_string(t.from.received_ns) + "," + fields::csv_cell(writer);
      for (std::size_t c : columns) line += "," + fields::csv_cell(t.values[c]);
      std::printf("%s\n", line.c_str());
    } else if (!picked.empty()) {
      for (std::size_t i = 0; i < picked.size(); ++i) {
        const fields::Field& f = *picked[i];
        const int c = schema.column(o.fields[i]);
        const std::string text =
            c >= 0 && f.width > 1 ? fields::text(t.values[static_cast<std::size_t>(c)]) : fields::field_text(f, t.values);
        if (picked.size() == 1) std::printf("%s\n", with_unit(f, text).c_str());
        else std::printf("%s: %s\n", o.fields[i].c_str(), with_unit(f, text).c_str());
      }
      if (picked.size() > 1) std::printf("---\n");
    } else {
      std::printf("--- %s from %s, received %s\n", topic->name, writer.c_str(),
                  recording::utc_text(t.from.received_ns).c_str());
      for (const auto& f : schema.fields) std::printf("%-26s %s\n", f.path.c_str(), with_unit(f, fields::field_text(f, t.values)).c_str());
    }
    std::fflush(stdout);
    if (limit > 0 && ++shown >= limit) return done();
    if (limit == 0) ++shown;
  }
}

}  // namespace

void add_echo_command(cli::Program& hil) {
  auto o = std::make_shared<EchoOptions>();
  auto& cmd = hil.command("echo", "print every sample of a topic, decoded, with units", [o] { return echo(*o); });
  cmd.add_option("topic", o->topic, "the topic, e.g. hil/plant_state (or plant_state)")->required()->type_name("TOPIC");
  cmd.add_option("--field", o->fields, "only this field or column (repeatable): omega_B_rad_s, omega_B_rad_s_x, period.p50_s")
      ->type_name("NAME");
  cmd.add_flag("--once", o->once, "print one sample and exit");
  cmd.add_option("--count", o->count, "exit after N samples")->check(cli::integer_in(1, 1000000000))->type_name("N");
  cmd.add_flag("--csv", o->csv, "one CSV line per sample (receive time, writer, the columns), a header first");
  cmd.add_option("--timeout", o->timeout_s, "fail when no sample came within this long, s (default 5)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.1, 3600.0))
      ->type_name("S");
  add_bus_options(cmd, o->bus);
}

}  // namespace hil::tools::bus
