#include "ideal_loop.hpp"

#include <stdexcept>
#include <string>

namespace hil::physics_test {

std::vector<Sample> run_ideal(const plant::PlantParams& pp, const controller::ControllerParams& cp,
                              std::uint64_t steps) {
  const auto plant = plant::make_plant(pp);
  controller::GcmgController ctrl(cp);
  std::vector<Sample> trace;
  trace.reserve(steps + 1);
  for (std::uint64_t k = 0; k <= steps; ++k) {
    Sample s;
    s.state = plant->state();
    s.command = ctrl.compute(s.state, &s.status);
    trace.push_back(s);
    if (k == steps) break;
    // Ideal actuator: the commanded rates are achieved, angles integrate exactly.
    ActuatorStateData a;
    a.step = s.state.step;
    a.t_s = s.state.t_s;
    a.gimbal_rate = s.command.gimbal_rate_cmd;
    a.stepper_rate = s.command.stepper_rate_cmd;
    a.gimbal_angle = s.state.gimbal_angle + pp.dt_s * a.gimbal_rate;
    a.stepper_angle = s.state.stepper_angle + pp.dt_s * a.stepper_rate;
    std::string why;
    if (!plant->step(a, &why)) throw std::runtime_error("ideal loop: plant refused step: " + why);
  }
  return trace;
}

plant::PlantParams p1_plant_params() {
  plant::PlantParams p;  // the defaults are the P1 GCMG case
  p.cluster.wheel_inertia = 9.5e-4;  // docs/design.md#erratum-js (Table 1 prints 9.5e-5)
  p.integrator = plant::Integrator::kRk4;
  p.substeps = 1;
  p.dt_s = 0.01;
  p.duration_s = 20.0;
  return p;
}

controller::ControllerParams p1_controller_params() {
  controller::ControllerParams c;  // the defaults are P1 Tables 1 and 3
  c.cluster = p1_plant_params().cluster;
  AttitudeTargetData t;
  t.t_from_s = 2.0;
  t.q_des = controller::quat_from_euler321(Eigen::Vector3d(-90.0 * att::kDeg, 0.0, 0.0));
  c.targets = {t};
  return c;
}

}  // namespace hil::physics_test
