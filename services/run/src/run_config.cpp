#include "hil/run/run_config.hpp"

#include "hil/config/config.hpp"

#include <cmath>
#include <string>

namespace hil {

using config::Opt;

long RunConfig::steps() const { return std::lround(duration_s / dt_s); }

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
    v.number("controller_period_s", r.controller_period_s, {0.0, 1.0}, "s", "realtime: controller period (0: dt_s)");
    v.number("gateway_period_s", r.gateway_period_s, {0.0, 1.0}, "s", "realtime: gateway period (0: dt_s)");
  });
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
