#include "hil/plant/plant.hpp"

#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"
#include "hil/core/inertia.hpp"
#include "hil/plant/cluster_plant.hpp"
#include "hil/plant/gcmg_plant.hpp"
#include "hil/plant/sensors.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::plant {

namespace {

using core::num;

}  // namespace

void visit(config::Visitor& v, PlantParams& p) {
  using config::Opt;
  using config::Size;
  using config::units::deg;
  using config::units::deg_s;
  const auto n = static_cast<std::size_t>(std::max(p.cluster.count, 0));
  v.section("spacecraft", "the spacecraft body and its motion at t = 0, read by the plant (the controller reads inertia_kgm2 where its law needs it)", [&] {
    core::visit_spacecraft_inertia(v, p.inertia_B);
    v.vector("q0", p.q0_BN, Size::exactly(4), {-1.0, 1.0}, "-", "attitude q_BN at t = 0, scalar first (P1 q_ini)",
             Opt::unit_vector(1e-6));
    v.vector("omega0_deg_s", p.omega0_B, Size::exactly(3), {-1e4, 1e4}, deg_s, "body rate at t = 0, body frame");
    v.vector("disturbance_torque_Nm", p.disturbance_torque_N, Size::exactly(3), {-1e3, 1e3}, "N m",
             "constant external torque, INERTIAL frame N");
  });
  core::visit_initial(v, p.initial, n);
  v.optional_section("plant", "the plant model, read by the plant", [&] {
    v.choice("integrator", p.integrator, kIntegrators,
             "rk4: classic RK4, q renormalised; euler_exp: P1's explicit Euler with P1 eq. 86 on q");
    v.integer("substeps", p.substeps, {1, 100000}, "integration substeps per plant step");
    v.choice("fidelity", p.fidelity, kFidelities,
             "reduced: the wheels' momentum only (P1 eq. 30-35); full_order: with the CMGs' inertias I_s, I_t, I_g "
             "(P2 eq. 16, 33)");
    v.choice("gimbal_input", p.gimbal_input, kGimbalInputs,
             "rate: the measured gimbal motion drives the model; torque: the applied gimbal torques do (P2 eq. "
             "31-32; full_order, constant-speed wheels)");
    v.choice("vscmg_wheel_model", p.vscmg_wheel_model, kWheelModels,
             "physical: the wheels keep the speed they reach; paper_replication: P1's VSCMG figures, not "
             "momentum-conserving");
    v.optional_section(
        "sensors", "present: the plant publishes a measured attitude and rate beside the truth",
        [&] {
          auto& se = p.sensors;
          v.number("attitude_noise_rad", se.attitude_noise_rad, {0.0, 1.0}, "rad",
                   "attitude sensor noise, 1 sigma per axis (a small rotation)");
          v.number("gyro_noise_rad_s", se.gyro_noise_rad_s, {0.0, 10.0}, "rad/s",
                   "gyro white noise, 1 sigma per axis and sample");
          v.vector("gyro_bias_rad_s", se.gyro_bias_rad_s, Size::exactly(3), {-10.0, 10.0}, "rad/s",
                   "constant gyro bias, body frame");
          v.integer("seed", se.seed, {0.0, 9007199254740992.0}, "random seed: the same seed gives the same readings");
        },
        &p.sensors.enabled);
  });
}

std::vector<config::Issue> check(const PlantParams& p) {
  auto out = core::check(p.cluster);
  const auto mine = config::check(visit, p);
  out.insert(out.end(), mine.begin(), mine.end());
  const auto fail = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back(config::Issue{"", key, expected, found});
  };
  if (auto i = core::inertia_issue(p.inertia_B, "spacecraft.inertia_kgm2")) out.push_back(*i);
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) fail("run.dt_s", "a plant step > 0 s", num(p.dt_s));
  if (!std::isfinite(p.duration_s)) fail("run.duration_s", "a finite run length (<= 0: no final step)", num(p.duration_s));
  if (!p.cluster.has_stepper() && p.initial.stepper_angle != 0.0)
    fail("initial.stepper_deg", std::string("0 (cluster.type ") + core::to_string(p.cluster.type) + " has no stepper)",
         num(p.initial.stepper_angle / att::kDeg));
  if (p.gimbal_input == GimbalInput::kTorque) {
    if (p.fidelity != Fidelity::kFullOrder)
      fail("plant.gimbal_input", "rate unless plant.fidelity is full_order (torque needs the gimbal inertias)",
           std::string("'torque' with fidelity '") + kFidelities.name(p.fidelity) + "'");
    else if (p.cluster.type == core::ClusterType::kVscmg)
      fail("plant.gimbal_input", "rate for cluster.type vscmg (torque: constant-speed wheels only)", "'torque'");
    else if (!(p.cluster.gimbal_inertia > 0.0))
      fail("plant.gimbal_input", "rate unless cluster.gimbal_inertia_kgm2 > 0 (eq. 32 divides by I_g)",
           "'torque' with I_g " + num(p.cluster.gimbal_inertia) + " kg m^2");
  }
  if (p.vscmg_wheel_model == WheelModel::kPaperReplication && p.cluster.type != core::ClusterType::kVscmg)
    fail("plant.vscmg_wheel_model", "physical unless cluster.type is vscmg", "'paper_replication'");
  return out;
}

PlantParams loadPlantParams(const hil::config::Node& root, const RunConfig& run) {
  PlantParams p;
  p.cluster = core::loadClusterParams(root);
  p.dt_s = run.dt_s;
  p.duration_s = run.duration_s;
  config::read(root, visit, p);
  config::record(root, check(p));
  return p;
}

std::unique_ptr<Plant> make_plant(const PlantParams& p) {
  std::unique_ptr<Plant> model;
  if (p.cluster.type == core::ClusterType::kGcmg && p.fidelity == Fidelity::kReduced)
    model = std::make_unique<GcmgPlant>(p);  // the spine's model: P1 runs stay bit-identical
  else
    model = std::make_unique<ClusterPlant>(p);
  if (p.sensors.enabled) return std::make_unique<SensedPlant>(std::move(model));
  return model;
}

bool usable_actuator_state(const ActuatorStateData& a, std::uint64_t k, int n, bool stepper, bool wheels,
                           std::string* why) {
  const auto fail = [why](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  const auto count = [n](const char* field, Eigen::Index size, const char* suffix) {
    return std::string(field) + " has " + std::to_string(size) + " entries, expected " + std::to_string(n) + suffix;
  };
  if (a.step != k)
    return fail("actuator state is for step " + std::to_string(a.step) + ", plant is at step " + std::to_string(k));
  if (a.gimbal_rate.size() != n) return fail(count("gimbal_rate", a.gimbal_rate.size(), ""));
  if (a.gimbal_angle.size() != n) return fail(count("gimbal_angle", a.gimbal_angle.size(), ""));
  if (!a.gimbal_rate.allFinite()) return fail("gimbal_rate not finite: " + core::vec(a.gimbal_rate));
  if (!a.gimbal_angle.allFinite()) return fail("gimbal_angle not finite: " + core::vec(a.gimbal_angle));
  if (stepper && !std::isfinite(a.stepper_rate)) return fail("stepper_rate not finite: " + core::num(a.stepper_rate));
  if (stepper && !std::isfinite(a.stepper_angle)) return fail("stepper_angle not finite: " + core::num(a.stepper_angle));
  if (wheels) {
    if (a.wheel_speed.size() != n) return fail(count("wheel_speed", a.wheel_speed.size(), " (vscmg)"));
    if (!a.wheel_speed.allFinite()) return fail("wheel_speed not finite: " + core::vec(a.wheel_speed));
  }
  return true;
}

bool usable_torque_state(const ActuatorStateData& a, std::uint64_t k, int n, bool stepper, std::string* why) {
  const auto fail = [why](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (a.step != k)
    return fail("actuator state is for step " + std::to_string(a.step) + ", plant is at step " + std::to_string(k));
  if (a.gimbal_torque.size() != n)
    return fail("gimbal_torque has " + std::to_string(a.gimbal_torque.size()) + " entries, expected " +
                std::to_string(n) + " (plant.gimbal_input torque)");
  if (!a.gimbal_torque.allFinite()) return fail("gimbal_torque not finite: " + core::vec(a.gimbal_torque));
  if (stepper && !std::isfinite(a.stepper_rate)) return fail("stepper_rate not finite: " + core::num(a.stepper_rate));
  if (stepper && !std::isfinite(a.stepper_angle)) return fail("stepper_angle not finite: " + core::num(a.stepper_angle));
  return true;
}

}  // namespace hil::plant
