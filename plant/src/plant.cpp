#include "hil/plant/plant.hpp"

#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"
#include "hil/core/inertia.hpp"
#include "hil/plant/cluster_plant.hpp"
#include "hil/plant/gcmg_plant.hpp"
#include "hil/plant/sensors.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::plant {

namespace {

using core::num;
using core::vec;

}  // namespace

void validate(const PlantParams& p, const char* where) {
  const auto refuse = [where](const std::string& what) {
    throw std::invalid_argument(std::string(where) + ": " + what);
  };
  core::validate(p.cluster, where);
  const std::string jp = core::inertia_problem(p.inertia_B);
  if (!jp.empty()) refuse("inertia_B " + jp);
  const int n = p.cluster.count;
  if (p.gimbal_angle0.size() != n)
    refuse("gimbal_angle0 needs " + std::to_string(n) + " entries (cluster.count), got " +
           std::to_string(p.gimbal_angle0.size()));
  if (!p.gimbal_angle0.allFinite()) refuse("gimbal_angle0 must be finite, got " + vec(p.gimbal_angle0));
  if (p.gimbal_rate0.size() != 0 && p.gimbal_rate0.size() != n)
    refuse("gimbal_rate0 needs " + std::to_string(n) + " entries (cluster.count) or none, got " +
           std::to_string(p.gimbal_rate0.size()));
  if (!p.gimbal_rate0.allFinite()) refuse("gimbal_rate0 must be finite, got " + vec(p.gimbal_rate0));
  if (!std::isfinite(p.stepper_angle0)) refuse("stepper_angle0 must be finite, got " + num(p.stepper_angle0));
  if (!p.q0_BN.allFinite() || std::abs(p.q0_BN.norm() - 1.0) > 1e-6)
    refuse("q0_BN must be a unit quaternion, got " + vec(p.q0_BN) + " (norm " + num(p.q0_BN.norm()) + ")");
  if (!p.omega0_B.allFinite()) refuse("omega0_B must be finite, got " + vec(p.omega0_B));
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) refuse("dt_s must be > 0 s, got " + num(p.dt_s));
  if (p.substeps < 1 || p.substeps > 100000)
    refuse("substeps must be in [1, 100000], got " + std::to_string(p.substeps));
  if (!std::isfinite(p.duration_s)) refuse("duration_s must be finite, got " + num(p.duration_s));
  if (!p.disturbance_torque_N.allFinite())
    refuse("disturbance_torque_N must be finite, got " + vec(p.disturbance_torque_N));
  if (p.gimbal_input == GimbalInput::kTorque &&
      (p.fidelity != Fidelity::kFullOrder || p.cluster.type == core::ClusterType::kVscmg ||
       !(p.cluster.gimbal_inertia > 0.0)))
    refuse("gimbal_input torque needs fidelity full_order, constant-speed wheels and gimbal_inertia > 0, got " +
           std::string(p.fidelity == Fidelity::kFullOrder ? "full_order" : "reduced") + ", " +
           core::to_string(p.cluster.type) + ", I_g " + num(p.cluster.gimbal_inertia) + " kg m^2");
  const SensorParams& s = p.sensors;
  if (!(s.attitude_noise_rad >= 0.0) || !std::isfinite(s.attitude_noise_rad))
    refuse("sensors.attitude_noise_rad must be >= 0 rad, got " + num(s.attitude_noise_rad));
  if (!(s.gyro_noise_rad_s >= 0.0) || !std::isfinite(s.gyro_noise_rad_s))
    refuse("sensors.gyro_noise_rad_s must be >= 0 rad/s, got " + num(s.gyro_noise_rad_s));
  if (!s.gyro_bias_rad_s.allFinite())
    refuse("sensors.gyro_bias_rad_s must be finite, got " + vec(s.gyro_bias_rad_s));
}

PlantParams loadPlantParams(const hil::config::Node& root) {
  PlantParams p;
  p.cluster = core::loadClusterParams(root);
  const auto run = root.child("run");
  p.dt_s = run.number("dt_s", 0.01, {1e-6, 10.0}, "s");
  p.duration_s = run.number("duration_s", 20.0, {0.0, 1e9}, "s");

  const auto sc = root.child("spacecraft");
  p.inertia_B = core::loadInertia(sc, "inertia_kgm2");
  const Eigen::VectorXd q0 = sc.vector("q0", Eigen::Vector4d(1, 0, 0, 0), {-1.0, 1.0});
  if (q0.size() == 4) {
    if (std::abs(q0.norm() - 1.0) > 1e-6)
      sc.fail("q0", "a unit quaternion (norm 1 +- 1e-6)", "norm " + num(q0.norm()));
    else
      p.q0_BN = q0 / q0.norm();
  }
  const Eigen::VectorXd w0 = sc.vector("omega0_deg_s", Eigen::Vector3d::Zero(), {-1e4, 1e4}, "deg/s");
  if (w0.size() == 3) p.omega0_B = w0 * att::kDeg;
  const Eigen::VectorXd tau = sc.vector("disturbance_torque_Nm", Eigen::Vector3d::Zero(), {-1e3, 1e3}, "N m");
  if (tau.size() == 3) p.disturbance_torque_N = tau;

  const auto ini = root.child("initial");
  const int n = p.cluster.count;
  const Eigen::VectorXd g0 = ini.vector("gimbal_deg", static_cast<std::size_t>(n), {-1e4, 1e4}, "deg");
  if (g0.size() == n) p.gimbal_angle0 = g0 * att::kDeg;
  if (ini.has("gimbal_rate_deg_s")) {
    const Eigen::VectorXd r0 = ini.vector("gimbal_rate_deg_s", static_cast<std::size_t>(n), {-1e5, 1e5}, "deg/s");
    if (r0.size() == n) p.gimbal_rate0 = r0 * att::kDeg;
  }
  p.stepper_angle0 = ini.number("stepper_deg", 0.0, {-1e4, 1e4}, "deg") * att::kDeg;
  if (!p.cluster.has_stepper() && p.stepper_angle0 != 0.0)
    ini.fail("stepper_deg", std::string("0 (cluster.type ") + core::to_string(p.cluster.type) + " has no stepper)",
             num(p.stepper_angle0 / att::kDeg));

  const auto pl = root.optional_child("plant");
  const std::string integ = pl.choice("integrator", "rk4", {"rk4", "euler_exp"});
  p.integrator = integ == "euler_exp" ? Integrator::kEulerExp : Integrator::kRk4;
  p.substeps = static_cast<int>(pl.integer("substeps", 1, {1, 100000}));
  const std::string fid = pl.choice("fidelity", "reduced", {"reduced", "full_order"});
  p.fidelity = fid == "full_order" ? Fidelity::kFullOrder : Fidelity::kReduced;
  if (pl.choice("gimbal_input", "rate", {"rate", "torque"}) == "torque") {
    p.gimbal_input = GimbalInput::kTorque;
    if (p.fidelity != Fidelity::kFullOrder)
      pl.fail("gimbal_input", "rate unless plant.fidelity is full_order (torque needs the gimbal inertias)",
              "'torque' with fidelity '" + fid + "'");
    else if (p.cluster.type == core::ClusterType::kVscmg)
      pl.fail("gimbal_input", "rate for cluster.type vscmg (torque: constant-speed wheels only)", "'torque'");
    else if (!(p.cluster.gimbal_inertia > 0.0))
      pl.fail("gimbal_input", "rate unless cluster.gimbal_inertia_kgm2 > 0 (eq. 32 divides by I_g)",
              "'torque' with I_g " + num(p.cluster.gimbal_inertia) + " kg m^2");
  }
  const std::string wm = pl.choice("vscmg_wheel_model", "physical", {"physical", "paper_replication"});
  p.vscmg_wheel_model = wm == "paper_replication" ? WheelModel::kPaperReplication : WheelModel::kPhysical;
  if (p.vscmg_wheel_model == WheelModel::kPaperReplication && p.cluster.type != core::ClusterType::kVscmg)
    pl.fail("vscmg_wheel_model", "physical unless cluster.type is vscmg", "'paper_replication'");

  if (pl.has("sensors")) {
    const auto se = pl.child("sensors");
    p.sensors.enabled = true;
    p.sensors.attitude_noise_rad = se.number("attitude_noise_rad", 0.0, {0.0, 1.0}, "rad");
    p.sensors.gyro_noise_rad_s = se.number("gyro_noise_rad_s", 0.0, {0.0, 10.0}, "rad/s");
    const Eigen::VectorXd b = se.vector("gyro_bias_rad_s", Eigen::Vector3d::Zero(), {-10.0, 10.0}, "rad/s");
    if (b.size() == 3) p.sensors.gyro_bias_rad_s = b;
    p.sensors.seed = static_cast<std::uint64_t>(se.integer("seed", 1, {0.0, 9007199254740992.0}));
  }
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
