// Run-wide settings every process reads from the `run` section, read once and passed
// to every loader (loadPlantParams(root, run), loadControllerParams(root, run), ...).
#pragma once

#include "hil/config/params.hpp"

#include <string>
#include <vector>

namespace hil {

enum class ClockMode { kLockstep, kRealtime };
inline constexpr config::Named<ClockMode> kClockModeTable[] = {
    {ClockMode::kLockstep, "lockstep"},
    {ClockMode::kRealtime, "realtime"},
};
/// YAML names of run.clock.
inline constexpr config::Names<ClockMode> kClockModes{kClockModeTable};
/// "lockstep" | "realtime".
inline const char* clock_name(ClockMode c) { return kClockModes.name(c); }

/// Realtime scheduling of a process's loop thread (run.scheduling): asked for, applied
/// when the system allows, a warning naming the reason when it does not.
struct Scheduling {
  int priority = 0;          ///< SCHED_FIFO priority of the loop thread, 1..99; 0 = the default scheduler
  /// With a priority: the process's other threads (Fast DDS's receive and event threads,
  /// through which the loop's inputs arrive) at SCHED_FIFO one below it.
  bool dds_threads = true;
  bool lock_memory = false;  ///< mlockall(current and future): no page faults in the loop
  int cpu_plant = -1;        ///< CPU the plant's loop thread is pinned to; -1 = any
  int cpu_controller = -1;   ///< likewise the controller's
  int cpu_gateway = -1;      ///< likewise the gateway's
  /// The CPU of process `role` ("plant", "controller", "gateway"); -1 for any other.
  int cpu_of(const std::string& role) const;
};

/// One request of run.scheduling that the system refused.
struct SchedulingRefusal {
  std::string key;      ///< the key and the value asked for: "run.scheduling.priority 20"
  std::string warning;  ///< the line for the log: "run.scheduling.priority 20: SCHED_FIFO refused: ..."
};

/// What apply_scheduling did.
struct SchedulingOutcome {
  /// What was applied: "CPU 1, memory locked, SCHED_FIFO 80, 9 other threads SCHED_FIFO 79".
  std::string applied;
  std::vector<SchedulingRefusal> refused;  ///< in the order asked
  /// The refusals' warning lines.
  std::vector<std::string> warnings() const;
  /// For Heartbeat.scheduling and a run's result: what was applied, then the refused keys
  /// ("CPU 1; refused (see the log): run.scheduling.lock_memory, run.scheduling.priority 20").
  std::string summary() const;
};

/// Applies `s` to the calling thread (the loop) of process `role`, and with dds_threads
/// to the threads the process has then. Every refused request is a SchedulingRefusal
/// whose warning says why ("run.scheduling.priority 80: SCHED_FIFO refused: Operation not
/// permitted (needs CAP_SYS_NICE or an rtprio limit, e.g. LimitRTPRIO=99 in the unit)").
SchedulingOutcome apply_scheduling(const Scheduling& s, const std::string& role);

struct RunConfig {
  std::string name = "run";          ///< scenario name, used in reports
  ClockMode clock = ClockMode::kLockstep;  ///< lockstep: the plant is the clock; realtime: wall clock
  double dt_s = 0.01;                ///< plant step, s
  double duration_s = 20.0;          ///< simulated (or wall) time of the run, s (> 0)
  double step_timeout_s = 5.0;       ///< lockstep: longest wait for a peer's answer, s
  double start_timeout_s = 30.0;     ///< longest wait for peers to appear, s
  double rejoin_timeout_s = 30.0;    ///< realtime: longest plant silence waited through for a rejoin, s (0: none)
  double controller_period_s = 0.0;  ///< realtime: controller period, s (0: dt_s; the loader fills it in)
  double gateway_period_s = 0.0;     ///< realtime: gateway period, s (0: dt_s; the loader fills it in)
  /// realtime: simulated seconds per wall second (0.5 half speed, 2 twice); 0 = as fast
  /// as the plant can step. Not 1: the controller and the gateway follow the plant's clock
  /// (hil/clock) instead of their own wall schedules.
  double time_scale = 1.0;
  Scheduling scheduling;             ///< realtime: priority, locked memory, CPU per process
  /// Number of plant steps in the run.
  long steps() const;
  /// True when the controller's and the gateway's periods follow the plant's clock.
  bool follows_clock() const { return clock == ClockMode::kRealtime && time_scale != 1.0; }
  /// The wall time a simulated `sim_period_s` takes in realtime, s (0 when as fast as possible).
  double wall_period(double sim_period_s) const { return time_scale > 0 ? sim_period_s / time_scale : 0.0; }
  /// How the run keeps time, for messages: "lockstep", "realtime", "realtime at 2x",
  /// "realtime as fast as possible".
  std::string clock_text() const;
};

/// The `run` keys, declared once (key, range, unit, meaning; the README's table).
void visit(config::Visitor& v, RunConfig& r);
/// Every problem of `r` (declared ranges, duration a whole number of steps).
std::vector<config::Issue> check(const RunConfig& r);
/// Reads the `run` section (required: dt_s, duration_s); problems are recorded on the
/// document.
RunConfig loadRunConfig(const hil::config::Node& root);

}  // namespace hil
