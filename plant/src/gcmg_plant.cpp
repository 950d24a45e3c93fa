#include "hil/plant/gcmg_plant.hpp"

#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>

#include <stdexcept>

namespace hil::plant {

namespace {

using core::num;
using core::vec;

// Validates everything before any member is built, so every refusal names a key.
const PlantParams& checked(const PlantParams& p) {
  auto issues = check(p);
  if (p.cluster.type != core::ClusterType::kGcmg)
    issues.push_back({"", "cluster.type", "gcmg for GcmgPlant (make_plant picks the model)", core::to_string(p.cluster.type)});
  if (p.fidelity != Fidelity::kReduced)
    issues.push_back({"", "plant.fidelity", "reduced for GcmgPlant (make_plant picks the model)", kFidelities.name(p.fidelity)});
  config::refuse("GcmgPlant", issues);
  return p;
}

}  // namespace

GcmgPlant::GcmgPlant(const PlantParams& p) : p_(checked(p)), cluster_(p.cluster) {
  J_inv_ = p_.inertia_B.inverse();
  has_disturbance_ = p_.disturbance_torque_N != Eigen::Vector3d::Zero();
  x_.q = att::normalized(p_.q0_BN);
  x_.w = p_.omega0_B;
  x_.d = p_.initial.gimbal_angle;
  x_.th = p_.initial.stepper_angle;
  // Reported until the first step; the reduced model's momentum does not depend on it.
  gimbal_rate_ = p_.initial.gimbal_rate.size() == cluster_.count() ? p_.initial.gimbal_rate : Eigen::VectorXd::Zero(cluster_.count());
  stepper_rate_ = 0.0;
  if (p_.duration_s > 0.0) k_final_ = static_cast<std::uint64_t>(std::llround(p_.duration_s / p_.dt_s));
  refresh();
}

Eigen::Vector3d GcmgPlant::body_momentum() const {
  return p_.inertia_B * x_.w + cluster_.h_cluster_B(x_.d, x_.th, stepper_rate_);
}

Eigen::Vector3d GcmgPlant::inertial_momentum() const {
  return att::body_to_inertial(x_.q) * body_momentum();
}

GcmgPlant::X GcmgPlant::deriv(const X& x, const Eigen::VectorXd& d_dot, double th_dot) const {
  const Eigen::Vector3d h = cluster_.momentum(x.d);
  const Eigen::Matrix3d rz = core::Rz(x.th);
  const Eigen::Vector3d H = p_.inertia_B * x.w + rz * h +
                            Eigen::Vector3d(0, 0, p_.cluster.stepper_inertia * th_dot);
  // P1 eq. 35 with theta_z_ddot = 0 inside the interval (the jump is the impulse).
  const Eigen::Vector3d hdot = rz * (cluster_.jacobian(x.d) * d_dot) + core::dRz(x.th) * h * th_dot;
  X f;
  f.q = att::derivative(x.q, x.w);
  f.w = J_inv_ * (-x.w.cross(H) - hdot);
  // Disturbance only when configured, so the P1 run stays bit-identical to the spine.
  if (has_disturbance_)
    f.w += J_inv_ * (att::body_to_inertial(x.q).transpose() * p_.disturbance_torque_N);
  f.d = d_dot;
  f.th = th_dot;
  return f;
}

void GcmgPlant::advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
                        const Eigen::VectorXd& /*wheel_speed: constant-speed wheels*/) {
  const int n = cluster_.count();
  if (gimbal_rate.size() != n || !gimbal_rate.allFinite() || !std::isfinite(stepper_rate) ||
      !(dt > 0.0) || !std::isfinite(dt))
    return;
  // Stepper rate jump: impulsive momentum exchange with the body (docs/design.md#erratum-stepper-impulse).
  x_.w -= J_inv_ * Eigen::Vector3d(0, 0, p_.cluster.stepper_inertia * (stepper_rate - stepper_rate_));
  stepper_rate_ = stepper_rate;
  gimbal_rate_ = gimbal_rate;

  const int m = p_.substeps;
  const double h = dt / m;
  for (int i = 0; i < m; ++i) {
    if (p_.integrator == Integrator::kRk4) {
      const auto add = [](const X& a, const X& b, double s) {
        X r;
        r.q = a.q + s * b.q;
        r.w = a.w + s * b.w;
        r.d = a.d + s * b.d;
        r.th = a.th + s * b.th;
        return r;
      };
      const X k1 = deriv(x_, gimbal_rate, stepper_rate);
      const X k2 = deriv(add(x_, k1, 0.5 * h), gimbal_rate, stepper_rate);
      const X k3 = deriv(add(x_, k2, 0.5 * h), gimbal_rate, stepper_rate);
      const X k4 = deriv(add(x_, k3, h), gimbal_rate, stepper_rate);
      x_.q += h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
      x_.w += h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
      x_.d += h * gimbal_rate;  // held rates: exact
      x_.th += h * stepper_rate;
    } else {
      // P1: explicit Euler on omega and angles, then eq. 86 with the UPDATED omega.
      const X f = deriv(x_, gimbal_rate, stepper_rate);
      x_.w += h * f.w;
      x_.d += h * gimbal_rate;
      x_.th += h * stepper_rate;
      x_.q = att::propagate_exp(x_.q, x_.w, h);
    }
    x_.q = att::normalized(x_.q);
  }
  refresh();
}

void GcmgPlant::sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) {
  if (gimbal_angle.size() != cluster_.count() || !gimbal_angle.allFinite() ||
      !std::isfinite(stepper_angle))
    return;
  x_.d = gimbal_angle;
  x_.th = stepper_angle;
  refresh();
}

void GcmgPlant::resume_at(std::uint64_t k, const ActuatorStateData& a) {
  const int n = cluster_.count();
  if (a.gimbal_angle.size() == n && a.gimbal_angle.allFinite()) x_.d = a.gimbal_angle;
  if (a.gimbal_rate.size() == n && a.gimbal_rate.allFinite()) gimbal_rate_ = a.gimbal_rate;
  if (std::isfinite(a.stepper_angle)) x_.th = a.stepper_angle;
  // The stepper already turns: no impulse on the body at the next advance.
  if (std::isfinite(a.stepper_rate)) stepper_rate_ = a.stepper_rate;
  k_ = k;
  refresh();
}

bool GcmgPlant::step(const ActuatorStateData& a, std::string* why) {
  if (!usable_actuator_state(a, k_, cluster_.count(), true, false, why)) return false;
  advance(a.gimbal_rate, a.stepper_rate, p_.dt_s);
  x_.d = a.gimbal_angle;
  x_.th = a.stepper_angle;
  ++k_;
  refresh();
  return true;
}

void GcmgPlant::refresh() {
  state_.step = k_;
  state_.t_s = static_cast<double>(k_) * p_.dt_s;
  state_.q_BN = x_.q;
  state_.omega_B = x_.w;
  state_.gimbal_angle = x_.d;
  state_.gimbal_rate = gimbal_rate_;
  state_.stepper_angle = x_.th;
  state_.stepper_rate = stepper_rate_;
  state_.h_cluster_B = cluster_.h_cluster_B(x_.d, x_.th, stepper_rate_);
  state_.wheel_speed = Eigen::VectorXd::Constant(cluster_.count(), p_.cluster.wheel_speed);
  state_.final_sample = k_final_ > 0 && k_ >= k_final_;
}

}  // namespace hil::plant
