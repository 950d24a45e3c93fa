#include "hil/runner/in_process.hpp"

#include "hil/gateway/backends.hpp"
#include "hil/gateway/lockstep.hpp"

#include <stdexcept>
#include <string>

namespace hil::runner {

Record run_in_process(const Scenario& s) {
  const auto plant = plant::make_plant(s.plant);
  const auto ctrl = controller::make_controller(s.controller);
  auto gw = gateway::make_gateway(s.gateway);
  Record rec;
  const long n = s.run.steps();
  rec.rows.reserve(static_cast<std::size_t>(n + 1));
  for (long k = 0; k <= n; ++k) {
    Row row;
    row.state = plant->state();
    row.state.final_sample = (k == n);
    const ActuatorCommandData cmd = ctrl->compute(row.state, &row.status);
    row.has_status = true;
    rec.rows.push_back(row);
    if (k == n) break;
    ActuatorStateData a;
    gateway::execute_lockstep(gw, cmd, s.run.dt_s, a);  // always fresh: one command per step
    // A refused state would leave the plant where it is while the run goes on, e.g. the
    // gateway's torque mode (no gimbal angles) with a plant that integrates gimbal rates.
    std::string why;
    if (!plant->step(a, &why))
      throw std::runtime_error("the plant refused the actuator state for step " + std::to_string(k) + ": " + why);
  }
  return rec;
}

}  // namespace hil::runner
