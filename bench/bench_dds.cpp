// hil-bench-dds: the testbed's DDS figures on this machine, in one run.
//
// 1. Raw round trip between two processes (a PlantState out, the ActuatorCommand of its
//    step back: the two samples of a lockstep step) over shared memory only, UDP on
//    127.0.0.1 only, and the default loopback profile (both): p50, p99, max.
// 2. Closed loop in realtime: the shipped P1 scenario through `hil run` at 100 Hz and at
//    1 kHz for --seconds each, and at 1 kHz again with run.scheduling (SCHED_FIFO, locked
//    memory) where the system allows: the plant's closed-loop latency (state k written to the
//    actuator state for step k received; p50, p99, max), periods dropped per process,
//    missed deadlines, lost samples, and the p99 against the raw round trip's p99. Beside
//    them the machine's own floor: three processes that only keep a 1 kHz schedule (the
//    loops' Pacer, no DDS, no work), on the default scheduler and at SCHED_FIFO.
// 3. Lockstep: the 20 s P1 scenario across three processes against the in-process run
//    (steps per second, times faster than real time), and the cost of one lockstep step
//    (hil run's stepping phase, start-up excluded, fastest of three) against the floor of
//    three one-way hops, one and a half raw round trips (p50).
//
// Usage: hil-bench-dds [--samples N] [--seconds S] [--bin DIR] [--domain N] (--help)
#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/dds/pacer.hpp"
#include "hil/run/run_config.hpp"
#include "hil/runner/process.hpp"
#include "pingpong.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

nlohmann::json summary(const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  return nlohmann::json::parse(in, nullptr, false);
}

/// The idle loop of one process: a 1 kHz Pacer for `seconds`, no work; prints the periods
/// it dropped. `priority` > 0: SCHED_FIFO and locked memory first, as run.scheduling does.
int idle_loop(double seconds, int priority) {
  hil::Scheduling s;
  s.priority = priority;
  s.lock_memory = priority > 0;
  for (const auto& w : hil::apply_scheduling(s, "bench").warnings())
    std::fprintf(stderr, "hil-bench-dds: warning: %s\n", w.c_str());
  hil::Pacer pacer(0.001);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) pacer.wait();
  std::printf("%llu\n", static_cast<unsigned long long>(pacer.overruns()));
  return 0;
}

/// What three idle loops run at once did.
struct Idle {
  std::string dropped;  ///< periods dropped per loop, "3/0/1"; "" when one failed
  std::string refused;  ///< the first loop's first warning ("" when SCHED_FIFO and locking were granted)
};

Idle idle_dropped(const std::string& self, const std::string& dir, double seconds, int priority) {
  const auto file = [&](int i) { return dir + "/idle-" + std::to_string(priority) + "-" + std::to_string(i); };
  std::vector<hil::runner::Child> loops;
  for (int i = 0; i < 3; ++i)
    loops.push_back(hil::runner::spawn({self, "--idle-loop", std::to_string(seconds), "--idle-priority",
                                        std::to_string(priority)},
                                       "idle", file(i) + ".out", file(i) + ".err"));
  Idle r;
  for (int i = 0; i < 3; ++i) {
    while (!hil::runner::poll(loops[i])) ::usleep(10000);
    std::ifstream in(file(i) + ".out");
    unsigned long long n = 0;
    if (loops[i].status != 0 || !(in >> n)) return {};
    r.dropped += (r.dropped.empty() ? "" : "/") + std::to_string(n);
  }
  std::ifstream err(file(0) + ".err");
  const std::string said((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  if (said.find("refused") != std::string::npos) r.refused = said.substr(0, said.find('\n'));
  return r;
}

double ms(const nlohmann::json& d, const char* key) { return d.is_object() ? d.value(key, 0.0) * 1e3 : 0.0; }

int bench(const std::string& self, const std::string& bin, int domain, std::size_t n, double seconds) {
  char tmpl[] = "/tmp/hil-bench-dds-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  std::printf("hil-bench-dds: round trips, closed loop and lockstep on this machine (%ld CPUs), domain %d\n",
              ::sysconf(_SC_NPROCESSORS_ONLN), domain);

  std::printf("\n1. raw round trip: PlantState out, ActuatorCommand back, two processes, %zu samples\n", n);
  std::printf("  %-14s %10s %10s %10s\n", "transport", "p50 us", "p99 us", "max us");
  const std::vector<hil::bench::Link> links = {{"shm", "shm", ""}, {"udp", "udp_loopback", ""}, {"loopback", "loopback", ""}};
  hil::bench::RoundTrip floor;
  for (const auto& l : links) {
    const auto f = hil::bench::round_trip(self, domain, l, n);
    if (!f.ok) return hil::cli::kProcessFailed;
    std::printf("  %-14s %10.0f %10.0f %10.0f\n", l.name.c_str(), f.p50_us, f.p99_us, f.max_us);
    floor = f;  // the last: the default profile, which the runs below use
  }

  std::printf("\n2. closed loop, realtime, %g s each (loopback profile)\n", seconds);
  std::printf("  %-8s %8s %8s %8s %10s %14s %10s %6s\n", "rate", "p50 ms", "p99 ms", "max ms", "p99/raw", "dropped p/c/g",
              "deadlines", "lost");
  char dur[64];
  std::snprintf(dur, sizeof dur, "duration_s: %g ", seconds);
  struct Case {
    const char* rate;
    const char* dt;
    const char* run_keys;  // more run keys, before dt_s
  };
  // The last: the loop threads at SCHED_FIFO with memory locked (run.scheduling), where
  // the system allows it (else the row says so).
  const std::vector<Case> cases = {{"100 Hz", "0.01", ""},
                                   {"1 kHz", "0.001", ""},
                                   {"1 kHz RT", "0.001", "scheduling: {priority: 50, lock_memory: true}\n  "}};
  for (const Case& c : cases) {
    const char* rate = c.rate;
    const std::string tag = std::string("rt-") + c.dt + (*c.run_keys ? "-fifo" : "");
    int status = 0;
    std::string err;
    hil::bench::timed_run(bin, dir, tag, domain,
                          {{"dt_s: 0.01 ", std::string(c.run_keys) + "dt_s: " + c.dt + " "}, {"duration_s: 20.0 ", dur}},
                          {"--clock", "realtime", "--no-check"}, &status, &err);
    const auto j = summary(dir + "/" + tag);
    if (j.is_discarded() || !j.contains("health")) {
      std::fprintf(stderr, "hil-bench-dds: the %s run left no summary (exit %d): %s\n", rate, status, err.c_str());
      return hil::cli::kProcessFailed;
    }
    nlohmann::json latency;
    std::string dropped;
    std::uint64_t deadlines = 0;
    for (const auto& t : j["health"]["timing"]) {
      if (t["process"] == "plant") latency = t["closed_loop_latency"];
      dropped += (dropped.empty() ? "" : "/") + std::to_string(t.value("overruns", 0));
      deadlines += t.value("missed_deadlines", 0ull);
    }
    const auto& l = j["health"]["lost_samples"];
    const bool lost = l.is_boolean() ? l.get<bool>() : l.is_number() && l.get<double>() != 0;
    std::printf("  %-8s %8.3f %8.3f %8.3f %10.2f %14s %10llu %6s%s\n", rate, ms(latency, "p50_s"), ms(latency, "p99_s"),
                ms(latency, "max_s"), ms(latency, "p99_s") * 1e3 / floor.p99_us, dropped.c_str(),
                static_cast<unsigned long long>(deadlines), lost ? "yes" : "none",
                status == 0 ? "" : ("  (exit " + std::to_string(status) + ")").c_str());
    if (*c.run_keys && err.find("refused") != std::string::npos)
      std::printf("  %-8s (run.scheduling refused here: the loops ran on the default scheduler)\n", "");
  }
  for (const int priority : {0, 50}) {
    const Idle idle = idle_dropped(self, dir, seconds, priority);
    if (idle.dropped.empty()) {
      std::fprintf(stderr, "hil-bench-dds: an idle loop failed (%s/idle-%d-*.err)\n", dir.c_str(), priority);
      return hil::cli::kProcessFailed;
    }
    std::printf("  %-8s %8s %8s %8s %10s %14s %10s %6s\n", priority ? "idle RT" : "idle", "-", "-", "-", "-",
                idle.dropped.c_str(), "-", "-");
    if (!idle.refused.empty())
      std::printf("  %-8s (SCHED_FIFO or locked memory refused here: %s)\n", "", idle.refused.c_str());
  }
  std::printf("  (RT: run.scheduling SCHED_FIFO 50 and locked memory for each loop thread, and its other threads at\n"
              "   SCHED_FIFO 49; idle: three processes that only keep a 1 kHz schedule, the floor of 'dropped')\n");

  std::printf("\n3. lockstep, P1 20 s (2000 steps of 10 ms), fastest of three runs each\n");
  double three = 1e9, step = 1e9, inproc = 1e9;
  for (int rep = 0; rep < 3; ++rep) {
    int s1 = 0, s3 = 0;
    std::string err;
    three = std::min(three, hil::bench::timed_run(bin, dir, "ls20", domain, {}, {"--no-check"}, &s1, &err));
    step = std::min(step, hil::bench::step_us(dir, "ls20"));
    inproc = std::min(inproc, hil::bench::timed_run(bin, dir, "inproc", domain, {}, {"--no-check", "--in-process"}, &s3, &err));
    if (s1 || s3 || step < 0) {
      std::fprintf(stderr, "hil-bench-dds: a lockstep run failed: %s\n", err.c_str());
      return hil::cli::kProcessFailed;
    }
  }
  const double floor_us = 1.5 * floor.p50_us;
  std::printf("  %-36s %8.2f s  %8.0f steps/s  %6.1fx real time (with start-up)\n", "three processes (hil run)", three,
              2000 / three, 20 / three);
  std::printf("  %-36s %8.0f us  %8.0f steps/s  %6.1fx real time\n", "  its stepping phase, per step", step, 1e6 / step,
              1e4 / step);
  std::printf("  %-36s %8.2f s  %8.0f steps/s  %6.1fx real time\n", "in process (hil run --in-process)", inproc,
              2000 / inproc, 20 / inproc);
  std::printf("  %-36s %8.0f us: %.2fx the floor of 1.5 raw round trips (%.0f us)\n", "lockstep step", step,
              step / floor_us, floor_us);
  fs::remove_all(dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 2000;
  double seconds = 60, idle_s = 0;
  int idle_priority = 0;
  int domain = 200 + static_cast<int>(::getpid() % 30);
  std::string bin = fs::path(argv[0]).parent_path().string(), echo_as, keystore, transport = "loopback";
  hil::cli::Program p("hil-bench-dds", "hil-bench-dds: round trips, realtime closed loop and lockstep speed on this machine");
  p.app().add_option("--samples", n, "round trips per transport (default 2000)")->check(CLI::Range(100, 1000000));
  p.app().add_option("--seconds", seconds, "length of each realtime run, s (default 60)")->check(CLI::Range(1.0, 3600.0));
  p.app().add_option("--bin", bin, "where hil, hil-plant, hil-controller, hil-gateway are (default: beside this)");
  p.app().add_option("--domain", domain, "DDS domain (default 200 + pid % 30)")->check(hil::cli::integer_in(0, 232));
  p.app().add_option("--echo", echo_as, "internal: be the answering process of a round trip");
  p.app().add_option("--echo-transport", transport, "internal: the transport of --echo");
  p.app().add_option("--keystore", keystore, "internal: the keystore of --echo ('-' = off)");
  p.app().add_option("--idle-loop", idle_s, "internal: keep a 1 kHz schedule for this many s, print the periods dropped");
  p.app().add_option("--idle-priority", idle_priority, "internal: SCHED_FIFO priority of --idle-loop (0 = default)");
  if (auto code = p.parse(argc, argv)) return *code;
  const std::string self = fs::canonical("/proc/self/exe").string();
  return hil::cli::guarded("hil-bench-dds", [&] {
    if (idle_s > 0) return idle_loop(idle_s, idle_priority);
    if (!echo_as.empty()) return hil::bench::echo(domain, {echo_as, transport, keystore == "-" ? "" : keystore}, n);
    return bench(self, bin, domain, n, seconds);
  });
}
