// `hil hz TOPIC`: the rate of a topic, its period p50/p99/max and its gaps, per window.
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/run/shutdown.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace hil::tools::bus {

namespace {

using namespace std::chrono;

struct HzOptions {
  BusOptions bus;
  std::string topic;
  double window_s = 1.0;
  double duration_s = 0.0;
  double timeout_s = 5.0;
  double gap = 3.0;
};

/// Rate and period figures over a set of reception times.
struct Figures {
  std::size_t samples = 0;
  double span_s = 0, rate_hz = 0, p50_s = 0, p99_s = 0, max_s = 0;
  std::size_t gaps = 0;  ///< periods longer than `gap` times the median
};

Figures figures(std::vector<std::int64_t> t, double gap) {
  Figures f;
  f.samples = t.size();
  if (t.size() < 2) return f;
  std::sort(t.begin(), t.end());
  std::vector<double> p;
  for (std::size_t i = 1; i < t.size(); ++i) p.push_back(static_cast<double>(t[i] - t[i - 1]) * 1e-9);
  f.span_s = static_cast<double>(t.back() - t.front()) * 1e-9;
  f.rate_hz = f.span_s > 0 ? static_cast<double>(p.size()) / f.span_s : 0.0;
  std::vector<double> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  auto q = [&](double x) { return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(x * static_cast<double>(sorted.size())))]; };
  f.p50_s = q(0.5);
  f.p99_s = q(0.99);
  f.max_s = sorted.back();
  for (double x : p)
    if (x > gap * f.p50_s) ++f.gaps;
  return f;
}

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f ms", s * 1e3);
  return b;
}

std::string line(const char* topic, const Figures& f, std::uint64_t missing, bool steps, double window_s, double gap) {
  char b[256];
  if (f.samples < 2) {
    std::snprintf(b, sizeof b, "%s: %zu samples in %.2f s", topic, f.samples, window_s);
    return b;
  }
  std::snprintf(b, sizeof b, "%s: %.1f Hz  period p50 %s  p99 %s  max %s  gaps (> %g x p50) %zu", topic, f.rate_hz,
                ms(f.p50_s).c_str(), ms(f.p99_s).c_str(), ms(f.max_s).c_str(), gap, f.gaps);
  std::string s = b;
  if (steps) s += "  steps missing " + std::to_string(missing);
  std::snprintf(b, sizeof b, "  (%zu samples in %.2f s)", f.samples, f.span_s);
  return s + b;
}

int hz(const HzOptions& o) {
  std::string why;
  const dds::TopicInfo* topic = find_topic(o.topic, &why);
  if (!topic) {
    std::fprintf(stderr, "hil hz: %s\n", why.c_str());
    return cli::kUsage;
  }
  const Settings s = load_settings(o.bus, "monitor");
  install_shutdown_handlers();
  Presence me(s.dds, own_name("monitor"), dds::Role::kMonitor);
  // A monitor never slows or disturbs a run: best-effort (docs/fastdds.md#monitor-deadlock).
  auto reader = make_reader(me.participant(), *topic, topic->monitor());
  me.start_heartbeat();
  StepGaps gaps(*reader);  // one sample per step: a missing step is a lost sample
  const bool steps = gaps.counts();

  const auto start = steady_clock::now();
  const auto window = duration_cast<steady_clock::duration>(duration<double>(o.window_s));
  auto window_end = start + window;
  std::vector<std::int64_t> in_window, all;
  std::uint64_t missing_window = 0;
  bool any = false;
  Taken t;
  for (;;) {
    const auto now = steady_clock::now();
    const bool over = o.duration_s > 0 && now - start >= duration<double>(o.duration_s);
    if (now >= window_end || over || shutdown_requested()) {
      if (any) std::printf("%s\n", line(topic->name, figures(in_window, o.gap), missing_window, steps, o.window_s, o.gap).c_str());
      std::fflush(stdout);
      in_window.clear();
      missing_window = 0;
      window_end = now + window;
      if (over || shutdown_requested()) break;
    }
    if (!any && now - start > duration<double>(o.timeout_s)) {
      const auto writers = matched(me.participant().directory(), reader->matches());
      std::fprintf(stderr, "hil hz: %s on %s within %g s\n",
                   writers.empty() ? ("no writer of " + std::string(topic->name)).c_str()
                                   : ("no sample on " + std::string(topic->name) + " (writers: " + join(writers) + ")").c_str(),
                   where(s.dds).c_str(), o.timeout_s);
      return cli::kProcessFailed;
    }
    if (!reader->take(t, milliseconds(20), false)) continue;
    any = true;
    in_window.push_back(t.from.received_ns);
    all.push_back(t.from.received_ns);
    missing_window += gaps.add(t);
  }
  if (o.duration_s > 0 || shutdown_requested())
    std::printf("%s\n", ("total " + line(topic->name, figures(all, o.gap), gaps.missing(), steps, o.duration_s, o.gap)).c_str());
  return cli::kDone;
}

}  // namespace

void add_hz_command(cli::Program& hil) {
  auto o = std::make_shared<HzOptions>();
  auto& cmd = hil.command("hz", "rate of a topic: period p50/p99/max, gaps and missing steps, per window",
                          [o] { return hz(*o); });
  cmd.add_option("topic", o->topic, "the topic, e.g. hil/plant_state")->required()->type_name("TOPIC");
  cmd.add_option("--window", o->window_s, "print the figures of every window this long, s (default 1)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.05, 3600.0))
      ->type_name("S");
  cmd.add_option("--duration", o->duration_s, "stop after this long and print the total, s (default: until Ctrl-C)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.0, 86400.0))
      ->type_name("S");
  cmd.add_option("--timeout", o->timeout_s, "fail when no sample came within this long, s (default 5)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.1, 3600.0))
      ->type_name("S");
  cmd.add_option("--gap", o->gap, "count a period longer than this many times the median as a gap (default 3)")
      ->check(cli::finite_number())
      ->check(CLI::Range(1.0, 1000.0))
      ->type_name("X");
  add_bus_options(cmd, o->bus);
}

}  // namespace hil::tools::bus
