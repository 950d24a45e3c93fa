#include "hil/run/run_config.hpp"

#include "hil/config/config.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace hil {

using config::Opt;

long RunConfig::steps() const { return std::lround(duration_s / dt_s); }

std::string RunConfig::clock_text() const {
  if (clock == ClockMode::kLockstep) return "lockstep";
  if (time_scale == 1.0) return "realtime";
  if (time_scale == 0.0) return "realtime as fast as possible";
  char b[48];
  std::snprintf(b, sizeof b, "realtime at %gx", time_scale);
  return b;
}

void visit(config::Visitor& v, RunConfig& r) {
  v.section("run", "run-wide settings, read once by every process", [&] {
    v.text("name", r.name, "scenario name in reports and summary.json");
    v.choice("clock", r.clock, kClockModes,
             "lockstep: the plant is the clock, every step answered; realtime: the wall clock");
    v.number("dt_s", r.dt_s, {1e-5, 1.0}, "s", "plant step", Opt::req());
    v.number("duration_s", r.duration_s, {0.0, 86400.0, true}, "s",
             "simulated (or wall) time of the run, a whole number of dt_s", Opt::req());
    v.number("step_timeout_s", r.step_timeout_s, {0.01, 3600.0}, "s",
             "lockstep: longest wait for a peer's answer; the silent peer is named");
    v.number("start_timeout_s", r.start_timeout_s, {0.1, 3600.0}, "s", "longest wait for the peers to appear");
    v.number("rejoin_timeout_s", r.rejoin_timeout_s, {0.0, 3600.0}, "s",
             "realtime: longest silence of the plant the controller and gateway wait through for it to rejoin "
             "(0: they fail after max(3 s, step_timeout_s))");
    v.number("controller_period_s", r.controller_period_s, {0.0, 1.0}, "s", "realtime: controller period (0: dt_s)");
    v.number("gateway_period_s", r.gateway_period_s, {0.0, 1.0}, "s", "realtime: gateway period (0: dt_s)");
    v.number("time_scale", r.time_scale, {0.0, 1000.0}, "-",
             "realtime: simulated seconds per wall second (0.5, 2; 0 = as fast as possible); not 1: controller and "
             "gateway follow the plant's clock (hil/clock)");
    v.optional_section("scheduling", "realtime: how each process's loop thread is scheduled (applied when the system allows, a warning otherwise)", [&] {
      v.integer("priority", r.scheduling.priority, {0, 99}, "SCHED_FIFO priority of the loop thread; 0 = the default scheduler");
      v.boolean("dds_threads", r.scheduling.dds_threads,
                "with a priority: the process's other threads (Fast DDS's receive and event threads, which bring the "
                "loop its inputs) at SCHED_FIFO one below it");
      v.boolean("lock_memory", r.scheduling.lock_memory, "lock the process's memory (mlockall): no page faults in the loop");
      v.integer("cpu_plant", r.scheduling.cpu_plant, {-1, 1023}, "CPU the plant's loop is pinned to; -1 = any");
      v.integer("cpu_controller", r.scheduling.cpu_controller, {-1, 1023}, "CPU the controller's loop is pinned to; -1 = any");
      v.integer("cpu_gateway", r.scheduling.cpu_gateway, {-1, 1023}, "CPU the gateway's loop is pinned to; -1 = any");
    });
  });
}

int Scheduling::cpu_of(const std::string& role) const {
  if (role == "plant") return cpu_plant;
  if (role == "controller") return cpu_controller;
  if (role == "gateway") return cpu_gateway;
  return -1;
}

namespace {

// The threads of this process other than the caller: Fast DDS starts its receive and
// event threads with the participant, before the loop asks for a priority, so they do
// not inherit it; a loop at SCHED_FIFO whose input waits behind a receive thread on the
// default scheduler drops periods (docs/fastdds.md#dds-threads).
template <class Add, class Refuse>
void other_threads_fifo(int priority, Add add, Refuse refuse) {
  const auto self = static_cast<pid_t>(::syscall(SYS_gettid));
  sched_param p{};
  p.sched_priority = priority;
  int done = 0;
  std::string refused;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const auto tid = static_cast<pid_t>(std::strtol(e.path().filename().c_str(), nullptr, 10));
    if (tid <= 0 || tid == self) continue;
    if (::sched_setscheduler(tid, SCHED_FIFO, &p) == 0) ++done;
    else if (errno != ESRCH && refused.empty()) refused = std::strerror(errno);  // ESRCH: it ended meanwhile
  }
  if (ec) refused = "cannot list /proc/self/task: " + ec.message();
  if (!refused.empty())
    refuse("run.scheduling.dds_threads", ": SCHED_FIFO " + std::to_string(priority) + " refused for a thread: " + refused +
                                             "; the loop's inputs may wait behind the default scheduler");
  if (done > 0) add(std::to_string(done) + " other thread" + (done == 1 ? "" : "s") + " SCHED_FIFO " + std::to_string(priority));
}

}  // namespace

std::vector<std::string> SchedulingOutcome::warnings() const {
  std::vector<std::string> out;
  for (const auto& r : refused) out.push_back(r.warning);
  return out;
}

std::string SchedulingOutcome::summary() const {
  std::string got = applied;
  for (std::size_t i = 0; i < refused.size(); ++i)
    got += (i ? ", " : std::string(got.empty() ? "" : "; ") + "refused (see the log): ") + refused[i].key;
  return got;
}

SchedulingOutcome apply_scheduling(const Scheduling& s, const std::string& role) {
  SchedulingOutcome out;
  auto add = [&out](const std::string& what) { out.applied += (out.applied.empty() ? "" : ", ") + what; };
  auto refuse = [&out](const std::string& key, const std::string& why) { out.refused.push_back({key, key + why}); };
  const int cpu = s.cpu_of(role);
  if (cpu >= 0) {
    const long n = ::sysconf(_SC_NPROCESSORS_CONF);
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(cpu), &set);
    const std::string key = "run.scheduling.cpu_" + role + " " + std::to_string(cpu);
    if (cpu >= n)
      refuse(key, " refused: this host has CPUs 0.." + std::to_string(n - 1) + "; the loop runs on any CPU");
    else if (::sched_setaffinity(0, sizeof set, &set) != 0)
      refuse(key, std::string(" refused: ") + std::strerror(errno) + " (outside this process's cpuset?); the loop runs on any CPU");
    else
      add("CPU " + std::to_string(cpu));
  }
  if (s.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      refuse("run.scheduling.lock_memory", std::string(" refused: ") + std::strerror(errno) +
                                               " (needs CAP_IPC_LOCK or a memlock limit, e.g. LimitMEMLOCK=infinity in the "
                                               "unit); memory may page");
    else
      add("memory locked");
  }
  if (s.priority > 0) {
    sched_param p{};
    p.sched_priority = s.priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0)
      refuse("run.scheduling.priority " + std::to_string(s.priority),
             std::string(": SCHED_FIFO refused: ") + std::strerror(errno) +
                 " (needs CAP_SYS_NICE or an rtprio limit, e.g. LimitRTPRIO=99 in the unit); the loop runs on the "
                 "default scheduler");
    else {
      add("SCHED_FIFO " + std::to_string(s.priority));
      if (s.dds_threads) other_threads_fifo(std::max(1, s.priority - 1), add, refuse);
    }
  }
  return out;
}

std::vector<config::Issue> check(const RunConfig& r) {
  auto out = config::check(visit, r);
  const double steps = r.duration_s / r.dt_s;
  if (r.dt_s > 0 && std::isfinite(steps) && std::abs(steps - std::round(steps)) > 1e-6)
    out.push_back({"", "run.duration_s", "a whole number of dt_s steps", std::to_string(steps) + " steps"});
  return out;
}

RunConfig loadRunConfig(const hil::config::Node& root) {
  RunConfig r;
  config::read(root, visit, r);
  if (r.controller_period_s == 0.0) r.controller_period_s = r.dt_s;
  if (r.gateway_period_s == 0.0) r.gateway_period_s = r.dt_s;
  config::record(root, check(r));
  return r;
}

}  // namespace hil
