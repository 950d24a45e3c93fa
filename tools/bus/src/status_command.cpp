// `hil status`: a live table of every process on the bus from its heartbeats: role, host,
// pid, state, step, loop rate, overruns, realtime period and closed-loop latency (p99),
// missed deadlines, set-aside and refused samples, the realtime loop's scheduling (what
// run.scheduling got, the keys refused), and for the
// gateway SAFE with its reason and the commands accepted and rejected by reason. A
// process silent for more than a second is shown as lost.
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/core/types.hpp"
#include "hil/run/shutdown.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

namespace hil::tools::bus {

namespace {

using namespace std::chrono;

constexpr double kLostAfter_s = 1.0;  // two heartbeat periods

struct StatusOptions {
  BusOptions bus;
  bool once = false;
  bool all = false;
  double wait_s = 1.2;
  double duration_s = 0.0;
};

/// The latest heartbeat of every process and when it came (PeerTable, listing them all).
class Heartbeats {
 public:
  explicit Heartbeats(dds::Participant& p) : reader_(p.reader<hil::Heartbeat>()) {}
  void poll() {
    hil::Heartbeat hb;
    while (reader_->take(hb)) {
      const std::string src = hb.header().source().to_string();
      latest_[src] = {hb, steady_clock::now()};
    }
  }
  struct Heard {
    hil::Heartbeat hb;
    steady_clock::time_point at;
  };
  const std::map<std::string, Heard>& all() const { return latest_; }

 private:
  std::unique_ptr<dds::Reader<hil::Heartbeat>> reader_;
  std::map<std::string, Heard> latest_;
};

struct Line {
  std::string process, role, host, pid, state, step, rate, overruns, period, loop, deadlines, aside, refused, safe,
      accepted, rejected, scheduling, message;
  bool healthy = true;   ///< not lost, not failed, not SAFE
  bool tool = false;     ///< a monitor or operator
  bool gone = false;     ///< lost, finished or failed
};

std::string num(double x, int prec) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  return b;
}

std::string rejected_text(const hil::RejectCounts& r) {
  const std::pair<const char*, std::uint64_t> all[] = {
      {reject_reason_name(RejectReason::kNotFinite), r.not_finite()},
      {reject_reason_name(RejectReason::kWrongSize), r.wrong_size()},
      {reject_reason_name(RejectReason::kOverLimit), r.over_limit()},
      {reject_reason_name(RejectReason::kStale), r.stale()},
      {reject_reason_name(RejectReason::kUnexpectedSource), r.unexpected_source()},
      {reject_reason_name(RejectReason::kOutOfSequence), r.out_of_sequence()},
  };
  std::string s;
  for (const auto& [name, n] : all)
    if (n) s += (s.empty() ? "" : ", ") + std::string(name) + " " + std::to_string(n);
  return s.empty() ? "0" : s;
}

Line line_of(const hil::Heartbeat& hb, double silence_s) {
  Line l;
  l.process = hb.header().source().to_string();
  l.role = hb.role().to_string();
  l.host = hb.host().to_string();
  l.pid = std::to_string(hb.pid());
  const auto state = static_cast<dds::ProcessState>(hb.state());
  const bool ended = state == dds::ProcessState::kFinished || state == dds::ProcessState::kFailed;
  l.state = dds::to_string(state);
  if (!ended && silence_s > kLostAfter_s) {
    l.state = "LOST (silent " + num(silence_s, 1) + " s)";
    l.healthy = false;
    l.gone = true;
  }
  if (state == dds::ProcessState::kFailed) {
    l.healthy = false;
    l.gone = true;
  }
  if (state == dds::ProcessState::kFinished) l.gone = true;
  l.step = std::to_string(hb.last_step());
  l.rate = num(hb.loop_rate_hz(), 1);
  l.overruns = std::to_string(hb.overruns());
  // Realtime: the loop's measured period and, at the plant, the closed-loop latency (p99 over the run).
  l.period = hb.period().count() ? num(hb.period().p99_s() * 1e3, 3) : "-";
  l.loop = hb.latency().count() ? num(hb.latency().p99_s() * 1e3, 3) : "-";
  l.deadlines = std::to_string(hb.missed_deadlines());
  l.aside = std::to_string(hb.set_aside());
  l.refused = std::to_string(hb.refused());
  const bool gateway = l.role == "gateway";
  if (gateway) {
    l.safe = hb.safe() ? "SAFE: " + hb.safe_reason().to_string() : "no";
    if (hb.safe()) l.healthy = false;
    l.accepted = std::to_string(hb.commands_accepted());
    l.rejected = rejected_text(hb.rejected());
  } else {
    l.safe = l.accepted = l.rejected = "-";
  }
  // Realtime loops only; "-" before the loop asked (and in lockstep).
  l.scheduling = hb.scheduling().size() == 0 ? "-" : hb.scheduling().to_string();
  l.message = hb.message().to_string();
  l.tool = l.role == "monitor" || l.role == "operator";
  return l;
}

void print_table(std::vector<Line> lines, const dds::DdsConfig& c, bool clear) {
  std::sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) { return a.process < b.process; });
  const std::vector<std::string> head = {"process", "role",      "host",         "pid",       "state",
                                         "step",    "rate Hz",   "overruns",     "period p99 ms", "loop p99 ms",
                                         "deadlines missed", "aside", "refused", "SAFE", "accepted",
                                         "rejected", "scheduling", "message"};
  std::vector<std::vector<std::string>> cells = {head};
  for (const auto& l : lines)
    cells.push_back({l.process, l.role, l.host, l.pid, l.state, l.step, l.rate, l.overruns, l.period, l.loop, l.deadlines,
                     l.aside, l.refused, l.safe, l.accepted, l.rejected, l.scheduling, l.message});
  std::vector<std::size_t> w(head.size(), 0);
  for (const auto& row : cells)
    for (std::size_t i = 0; i + 1 < row.size(); ++i) w[i] = std::max(w[i], row[i].size());
  std::string out = clear ? "\033[H\033[2J" : "";
  const auto now = system_clock::to_time_t(system_clock::now());
  char when[32];
  std::strftime(when, sizeof when, "%H:%M:%S", std::localtime(&now));
  out += where(c) + ": " + std::to_string(lines.size()) + " processes at " + when + "\n";
  for (const auto& row : cells) {
    std::string s;
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::string cell = row[i];
      if (i + 1 < row.size()) cell.resize(w[i], ' ');
      s += cell + (i + 1 < row.size() ? "  " : "");
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    out += s + "\n";
  }
  std::fputs(out.c_str(), stdout);
  std::fflush(stdout);
}

int status(const StatusOptions& o) {
  const Settings s = load_settings(o.bus, "monitor");
  install_shutdown_handlers();
  const std::string self = own_name("monitor");
  Presence me(s.dds, self, dds::Role::kMonitor);
  Heartbeats table(me.participant());
  me.start_heartbeat();
  const bool tty = ::isatty(STDOUT_FILENO) == 1;
  const auto start = steady_clock::now();
  auto next = start + duration<double>(o.once ? o.wait_s : std::min(o.wait_s, 0.5));
  for (;;) {
    table.poll();
    const auto now = steady_clock::now();
    if (now < next && !shutdown_requested()) {
      std::this_thread::sleep_for(milliseconds(20));
      continue;
    }
    // Every process heard, and every testbed participant discovered without a heartbeat.
    std::vector<Line> lines;
    std::map<std::string, bool> heard;
    for (const auto& [name, h] : table.all()) {
      if (name == self) continue;
      heard[name] = true;
      Line l = line_of(h.hb, duration<double>(now - h.at).count());
      if (l.tool && l.gone && !o.all) continue;
      lines.push_back(l);
    }
    const double listened = duration<double>(now - start).count();
    for (const auto& p : me.participant().directory().participants()) {
      if (heard.count(p.name) || (p.partition != s.dds.partition && !p.partition.empty())) continue;
      Line l;
      l.process = p.name.empty() ? "participant " + dds::to_string(p.prefix) : p.name;
      l.role = p.role.empty() ? "?" : p.role;
      l.host = p.host;
      l.pid = p.pid ? std::to_string(p.pid) : "?";
      l.tool = l.role == "monitor" || l.role == "operator";
      // Discovered but never heard: lost once a heartbeat is overdue.
      l.state = listened > kLostAfter_s ? "LOST (no heartbeat in " + num(listened, 1) + " s)" : "no heartbeat yet";
      l.healthy = listened <= kLostAfter_s;
      l.step = l.rate = l.overruns = l.period = l.loop = l.deadlines = l.aside = l.refused = l.safe = l.accepted =
          l.rejected = l.scheduling = "-";
      if (l.tool && !o.all) continue;
      lines.push_back(l);
    }
    if (o.once) {
      if (lines.empty()) {
        std::fprintf(stderr, "hil status: no process heard on %s within %g s\n", where(s.dds).c_str(), o.wait_s);
        return cli::kProcessFailed;
      }
      print_table(lines, s.dds, false);
      for (const auto& l : lines)
        if (!l.healthy && !l.tool) return cli::kBenchUnhealthy;
      return cli::kDone;
    }
    print_table(lines, s.dds, tty);
    if (!tty) std::printf("\n");
    if (shutdown_requested()) return cli::kDone;
    if (o.duration_s > 0 && listened >= o.duration_s) return cli::kDone;
    next = now + milliseconds(500);
  }
}

}  // namespace

void add_status_command(cli::Program& hil) {
  auto o = std::make_shared<StatusOptions>();
  auto& cmd = hil.command("status",
                          "live table of every process from its heartbeats (a process silent for over 1 s is LOST)",
                          [o] { return status(*o); });
  cmd.add_flag("--once", o->once,
               "listen --wait s, print the table once and exit: 0 all healthy, 4 a process lost, failed or SAFE, "
               "2 nothing heard");
  cmd.add_option("--wait", o->wait_s, "--once: listen this long before printing, s (default 1.2)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.1, 60.0))
      ->type_name("S");
  cmd.add_option("--duration", o->duration_s, "stop the live table after this long, s (default: until Ctrl-C)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.0, 86400.0))
      ->type_name("S");
  cmd.add_flag("--all", o->all, "also monitors and operators that have left");
  add_bus_options(cmd, o->bus);
}

}  // namespace hil::tools::bus
