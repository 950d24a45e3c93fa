#include "hil/plant/cluster_plant.hpp"

#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::plant {

namespace {

using core::num;
using core::vec;

const PlantParams& checked(const PlantParams& p) {
  validate(p, "ClusterPlant");
  if (!p.cluster.has_stepper() && p.stepper_angle0 != 0.0)
    throw std::invalid_argument(std::string("ClusterPlant: stepper_angle0 must be 0 for cluster.type ") +
                                core::to_string(p.cluster.type) + " (no stepper), got " +
                                num(p.stepper_angle0 / att::kDeg) + " deg");
  if (p.vscmg_wheel_model == WheelModel::kPaperReplication && p.cluster.type != core::ClusterType::kVscmg)
    throw std::invalid_argument(std::string("ClusterPlant: vscmg_wheel_model paper_replication needs cluster.type vscmg, got ") +
                                core::to_string(p.cluster.type));
  return p;
}

}  // namespace

ClusterPlant::ClusterPlant(const PlantParams& p) : p_(checked(p)), cluster_(p.cluster) {
  const int n = cluster_.count();
  stepper_ = p_.cluster.has_stepper();
  variable_ = p_.cluster.type == core::ClusterType::kVscmg;
  full_ = p_.fidelity == Fidelity::kFullOrder;
  q_ = att::normalized(p_.q0_BN);
  y_.d = p_.gimbal_angle0;
  y_.d_dot = p_.gimbal_rate0.size() == n ? p_.gimbal_rate0 : Eigen::VectorXd::Zero(n);  // in H (I_g delta_dot g)
  y_.Om = Eigen::VectorXd::Constant(n, p_.cluster.wheel_speed);
  y_.th = stepper_ ? p_.stepper_angle0 : 0.0;
  y_.th_dot = 0.0;
  Om_dot_ = Eigen::VectorXd::Zero(n);
  Eigen::Matrix3d I_cmg;
  const Eigen::Vector3d h = relative_momentum(y_, &I_cmg);
  H_ = (p_.inertia_B + I_cmg) * p_.omega0_B + h;
  if (p_.duration_s > 0.0) k_final_ = static_cast<std::uint64_t>(std::llround(p_.duration_s / p_.dt_s));
  refresh();
}

Eigen::Vector3d ClusterPlant::relative_momentum(const Config& c, Eigen::Matrix3d* I_cmg) const {
  const Eigen::Matrix3d rz = core::Rz(c.th);
  const Eigen::Matrix3Xd S = rz * cluster_.spin_axes(c.d);
  Eigen::Vector3d h = p_.cluster.wheel_inertia * (S * c.Om);  // sum J_s Omega_i s_i (P1 eq. 30-31)
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  if (stepper_) h += p_.cluster.stepper_inertia * c.th_dot * ez;  // P1 eq. 32
  I_cmg->setZero();
  if (full_) {
    // Each CMG about its centre: P2 eq. 11-16 (h_ta = I_t t^T w_C, h_ga = I_g (g^T w_C + delta_dot),
    // h_sa = I_s s^T w_C + h_swr) with w_C = omega + theta_z_dot e_z the cluster frame's rate.
    const Eigen::Matrix3Xd T = rz * cluster_.torque_axes(c.d);
    const Eigen::Matrix3Xd G = rz * cluster_.gimbal_axes();
    *I_cmg = p_.cluster.spin_inertia() * S * S.transpose() +
             p_.cluster.transverse_inertia * T * T.transpose() +
             p_.cluster.gimbal_inertia * G * G.transpose();
    h += p_.cluster.gimbal_inertia * (G * c.d_dot);
    if (stepper_) h += *I_cmg * (c.th_dot * ez);
  }
  return h;
}

Eigen::Vector3d ClusterPlant::omega_of(const Eigen::Vector3d& H, const Config& c) const {
  Eigen::Matrix3d I_cmg;
  const Eigen::Vector3d h = relative_momentum(c, &I_cmg);
  return (p_.inertia_B + I_cmg).ldlt().solve(H - h);  // P2 eq. 33
}

Eigen::Vector3d ClusterPlant::inertial_momentum() const { return att::body_to_inertial(q_) * H_; }

void ClusterPlant::advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
                           const Eigen::VectorXd& wheel_speed) {
  const int n = cluster_.count();
  if (gimbal_rate.size() != n || !gimbal_rate.allFinite() || !std::isfinite(stepper_rate) ||
      !(dt > 0.0) || !std::isfinite(dt))
    return;
  Eigen::VectorXd target = y_.Om;
  if (variable_ && wheel_speed.size() != 0) {
    if (wheel_speed.size() != n || !wheel_speed.allFinite()) return;
    target = wheel_speed;
  }
  if (!stepper_) stepper_rate = 0.0;
  // Achieved wheel acceleration over the interval: from the speed now to the one reached.
  Om_dot_ = (target - y_.Om) / dt;
  if (variable_ && p_.vscmg_wheel_model == WheelModel::kPaperReplication) {
    // P1's bookkeeping (DESIGN errata): the wheels restart from Omega_des with the body
    // rate unchanged, i.e. their momentum change is lost; not momentum-conserving.
    const Eigen::Vector3d w = omega_of(H_, y_);
    y_.Om = Eigen::VectorXd::Constant(n, p_.cluster.wheel_speed);
    Eigen::Matrix3d I_cmg;
    const Eigen::Vector3d h = relative_momentum(y_, &I_cmg);
    H_ = (p_.inertia_B + I_cmg) * w + h;
  }
  // New held rates: H_B is unchanged, so a rate jump is an impulse on the body.
  y_.d_dot = gimbal_rate;
  y_.th_dot = stepper_rate;

  const bool dist = p_.disturbance_torque_N != Eigen::Vector3d::Zero();
  const auto torque_B = [&](const Eigen::Vector4d& q) -> Eigen::Vector3d {
    if (!dist) return Eigen::Vector3d::Zero();
    return att::body_to_inertial(att::normalized(q)).transpose() * p_.disturbance_torque_N;
  };
  const auto at = [&](double tau) {  // configuration tau seconds into the substep
    Config c = y_;
    c.d = y_.d + tau * y_.d_dot;
    c.th = y_.th + tau * y_.th_dot;
    c.Om = y_.Om + tau * Om_dot_;
    return c;
  };
  const int m = p_.substeps;
  const double h = dt / m;
  for (int i = 0; i < m; ++i) {
    if (p_.integrator == Integrator::kRk4) {
      const auto f = [&](const Eigen::Vector4d& q, const Eigen::Vector3d& H, const Config& c,
                         Eigen::Vector4d& q_dot, Eigen::Vector3d& H_dot) {
        const Eigen::Vector3d w = omega_of(H, c);
        q_dot = att::derivative(q, w);
        H_dot = H.cross(w) + torque_B(q);  // P2 eq. 30
      };
      const Config c0 = y_, ch = at(0.5 * h), c1 = at(h);
      Eigen::Vector4d k1q, k2q, k3q, k4q;
      Eigen::Vector3d k1h, k2h, k3h, k4h;
      f(q_, H_, c0, k1q, k1h);
      f(q_ + 0.5 * h * k1q, H_ + 0.5 * h * k1h, ch, k2q, k2h);
      f(q_ + 0.5 * h * k2q, H_ + 0.5 * h * k2h, ch, k3q, k3h);
      f(q_ + h * k3q, H_ + h * k3h, c1, k4q, k4h);
      q_ += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
      H_ += h / 6.0 * (k1h + 2.0 * k2h + 2.0 * k3h + k4h);
      y_ = c1;
    } else {
      // P1's scheme: explicit Euler, then eq. 86 with the UPDATED omega.
      const Eigen::Vector3d w0 = omega_of(H_, y_);
      H_ += h * (H_.cross(w0) + torque_B(q_));
      y_ = at(h);
      q_ = att::propagate_exp(q_, omega_of(H_, y_), h);
    }
    q_ = att::normalized(q_);
  }
  if (!(variable_ && p_.vscmg_wheel_model == WheelModel::kPaperReplication)) y_.Om = target;
  refresh();
}

void ClusterPlant::sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) {
  if (gimbal_angle.size() != cluster_.count() || !gimbal_angle.allFinite() ||
      !std::isfinite(stepper_angle))
    return;
  y_.d = gimbal_angle;
  if (stepper_) y_.th = stepper_angle;
  refresh();
}

bool ClusterPlant::step(const ActuatorStateData& a, std::string* why) {
  if (!usable_actuator_state(a, k_, cluster_.count(), stepper_, variable_, why)) return false;
  advance(a.gimbal_rate, stepper_ ? a.stepper_rate : 0.0, p_.dt_s,
          variable_ ? a.wheel_speed : Eigen::VectorXd());
  y_.d = a.gimbal_angle;  // measured at the END of the interval: authoritative, H_B kept
  if (stepper_) y_.th = a.stepper_angle;
  ++k_;
  refresh();
  return true;
}

void ClusterPlant::refresh() {
  w_ = omega_of(H_, y_);
  state_.step = k_;
  state_.t_s = static_cast<double>(k_) * p_.dt_s;
  state_.q_BN = q_;
  state_.omega_B = w_;
  state_.h_cluster_B = H_ - p_.inertia_B * w_;
  state_.gimbal_angle = y_.d;
  state_.gimbal_rate = y_.d_dot;
  state_.stepper_angle = y_.th;
  state_.stepper_rate = y_.th_dot;
  state_.wheel_speed = y_.Om;
  state_.final_sample = k_final_ > 0 && k_ >= k_final_;
}

}  // namespace hil::plant
