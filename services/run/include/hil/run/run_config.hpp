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

struct RunConfig {
  std::string name = "run";          ///< scenario name, used in reports
  ClockMode clock = ClockMode::kLockstep;  ///< lockstep: the plant is the clock; realtime: wall clock
  double dt_s = 0.01;                ///< plant step, s
  double duration_s = 20.0;          ///< simulated (or wall) time of the run, s (> 0)
  double step_timeout_s = 5.0;       ///< lockstep: longest wait for a peer's answer, s
  double start_timeout_s = 30.0;     ///< longest wait for peers to appear, s
  double controller_period_s = 0.0;  ///< realtime: controller period, s (0: dt_s; the loader fills it in)
  double gateway_period_s = 0.0;     ///< realtime: gateway period, s (0: dt_s; the loader fills it in)
  /// Number of plant steps in the run.
  long steps() const;
};

/// The `run` keys, declared once (key, range, unit, meaning; the README's table).
void visit(config::Visitor& v, RunConfig& r);
/// Every problem of `r` (declared ranges, duration a whole number of steps).
std::vector<config::Issue> check(const RunConfig& r);
/// Reads the `run` section (required: dt_s, duration_s); problems are recorded on the
/// document.
RunConfig loadRunConfig(const hil::config::Node& root);

}  // namespace hil
