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
  config::refuse("ClusterPlant", check(p));
  return p;
}

}  // namespace

ClusterPlant::ClusterPlant(const PlantParams& p) : p_(checked(p)), cluster_(p.cluster) {
  const int n = cluster_.count();
  stepper_ = p_.cluster.has_stepper();
  variable_ = p_.cluster.type == core::ClusterType::kVscmg;
  full_ = p_.fidelity == Fidelity::kFullOrder;
  torque_ = p_.gimbal_input == GimbalInput::kTorque;
  q_ = att::normalized(p_.q0_BN);
  y_.d = p_.initial.gimbal_angle;
  y_.d_dot = p_.initial.gimbal_rate.size() == n ? p_.initial.gimbal_rate : Eigen::VectorXd::Zero(n);  // in H (I_g delta_dot g)
  y_.Om = Eigen::VectorXd::Constant(n, p_.cluster.wheel_speed);
  y_.th = stepper_ ? p_.initial.stepper_angle : 0.0;
  y_.th_dot = 0.0;
  Om_dot_ = Eigen::VectorXd::Zero(n);
  Eigen::Matrix3d I_cmg;
  const Eigen::Vector3d h = relative_momentum(y_, &I_cmg);
  H_ = (p_.inertia_B + I_cmg) * p_.omega0_B + h;
  if (torque_)  // h_ga = I_g (g . omega_C + delta_dot) at rest on the stepper (P2 eq. 11)
    hg_ = p_.cluster.gimbal_inertia *
          ((core::Rz(y_.th) * cluster_.gimbal_axes()).transpose() * p_.omega0_B + y_.d_dot);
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

ClusterPlant::Axes ClusterPlant::axes_of(const Config& c) const {
  const Eigen::Matrix3d rz = core::Rz(c.th);
  return {rz * cluster_.spin_axes(c.d), rz * cluster_.torque_axes(c.d), rz * cluster_.gimbal_axes()};
}

Eigen::Vector3d ClusterPlant::omega_torque(const Eigen::Vector3d& H, const Eigen::VectorXd& hg, const Axes& a,
                                           Config* c) const {
  const auto& cp = p_.cluster;
  const Eigen::Matrix3Xd &S = a.S, &T = a.T, &G = a.G;
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  // I_cmg without the gimbal-axis part, which h_ga carries (P2 eq. 33).
  const Eigen::Matrix3d I_st = cp.spin_inertia() * S * S.transpose() + cp.transverse_inertia * T * T.transpose();
  Eigen::Vector3d rhs = H - cp.wheel_inertia * (S * c->Om) - G * hg;
  if (stepper_) rhs -= (cp.stepper_inertia * Eigen::Matrix3d::Identity() + I_st) * (c->th_dot * ez);
  const Eigen::Vector3d w = (p_.inertia_B + I_st).ldlt().solve(rhs);
  c->d_dot = hg / cp.gimbal_inertia - G.transpose() * (w + c->th_dot * ez);  // P2 eq. 32
  return w;
}

Eigen::VectorXd ClusterPlant::gimbal_axis_momentum() const {
  if (torque_) return hg_;
  const Eigen::Matrix3Xd G = core::Rz(y_.th) * cluster_.gimbal_axes();
  return p_.cluster.gimbal_inertia *
         (G.transpose() * (w_ + y_.th_dot * Eigen::Vector3d::UnitZ()) + y_.d_dot);  // P2 eq. 11
}

void ClusterPlant::advance_torque(const Eigen::VectorXd& gimbal_torque, double stepper_rate, double dt) {
  const int n = cluster_.count();
  if (!torque_ || gimbal_torque.size() != n || !gimbal_torque.allFinite() || !std::isfinite(stepper_rate) ||
      !(dt > 0.0) || !std::isfinite(dt))
    return;
  if (!stepper_) stepper_rate = 0.0;
  // The stepper's rate change is an impulse on the body (H_B kept), as in rate mode.
  y_.th_dot = stepper_rate;
  const auto& cp = p_.cluster;
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const bool dist = p_.disturbance_torque_N != Eigen::Vector3d::Zero();
  struct X {
    Eigen::Vector4d q;
    Eigen::Vector3d H;
    Eigen::VectorXd d, hg;
  };
  const double th0 = y_.th;
  Config c = y_;  // the configuration of each evaluation (reused: no allocation per stage)
  // Derivative of the state at time tau into the step (the stepper angle moves kinematically).
  const auto f = [&](const X& x, double tau) {
    c.d = x.d;
    c.th = th0 + tau * y_.th_dot;
    const Axes a = axes_of(c);
    const Eigen::Vector3d w = omega_torque(x.H, x.hg, a, &c);
    const Eigen::Vector3d wc = w + c.th_dot * ez;
    const Eigen::Matrix3Xd &S = a.S, &T = a.T;
    X dx;
    dx.q = att::derivative(x.q, w);
    dx.H = x.H.cross(w);  // P2 eq. 30
    if (dist) dx.H += att::body_to_inertial(att::normalized(x.q)).transpose() * p_.disturbance_torque_N;
    dx.d = c.d_dot;
    const Eigen::VectorXd ws = S.transpose() * wc, wt = T.transpose() * wc;
    dx.hg = gimbal_torque.array() -
            wt.array() * ((cp.transverse_inertia - cp.spin_inertia()) * ws.array() - cluster_.h_f());  // P2 eq. 31
    return dx;
  };
  const auto add = [](const X& x, const X& k, double h) {
    return X{x.q + h * k.q, x.H + h * k.H, x.d + h * k.d, x.hg + h * k.hg};
  };
  X x{q_, H_, y_.d, hg_};
  const int m = p_.substeps;
  const double h = dt / m;
  for (int i = 0; i < m; ++i) {
    const double t0 = i * h;
    if (p_.integrator == Integrator::kRk4) {
      const X k1 = f(x, t0), k2 = f(add(x, k1, 0.5 * h), t0 + 0.5 * h), k3 = f(add(x, k2, 0.5 * h), t0 + 0.5 * h),
              k4 = f(add(x, k3, h), t0 + h);
      x.q += h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
      x.H += h / 6.0 * (k1.H + 2.0 * k2.H + 2.0 * k3.H + k4.H);
      x.d += h / 6.0 * (k1.d + 2.0 * k2.d + 2.0 * k3.d + k4.d);
      x.hg += h / 6.0 * (k1.hg + 2.0 * k2.hg + 2.0 * k3.hg + k4.hg);
    } else {
      const X k1 = f(x, t0);
      x = add(x, k1, h);
    }
    x.q = att::normalized(x.q);
  }
  q_ = x.q;
  H_ = x.H;
  y_.d = x.d;
  hg_ = x.hg;
  y_.th = th0 + dt * y_.th_dot;
  refresh();
}

Eigen::Vector3d ClusterPlant::inertial_momentum() const { return att::body_to_inertial(q_) * H_; }

void ClusterPlant::advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
                           const Eigen::VectorXd& wheel_speed) {
  const int n = cluster_.count();
  if (torque_ || gimbal_rate.size() != n || !gimbal_rate.allFinite() || !std::isfinite(stepper_rate) ||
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
    // P1's bookkeeping (docs/design.md#erratum-vscmg-wheels): the wheels restart from Omega_des with the body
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

void ClusterPlant::resume_at(std::uint64_t k, const ActuatorStateData& a) {
  const int n = cluster_.count();
  const Eigen::Vector3d w = w_;  // kept: the cluster's momenta follow the actuators, as at construction
  if (a.gimbal_angle.size() == n && a.gimbal_angle.allFinite()) y_.d = a.gimbal_angle;
  if (a.gimbal_rate.size() == n && a.gimbal_rate.allFinite()) y_.d_dot = a.gimbal_rate;
  if (stepper_ && std::isfinite(a.stepper_angle)) y_.th = a.stepper_angle;
  if (stepper_ && std::isfinite(a.stepper_rate)) y_.th_dot = a.stepper_rate;
  if (variable_ && a.wheel_speed.size() == n && a.wheel_speed.allFinite()) y_.Om = a.wheel_speed;
  Om_dot_ = Eigen::VectorXd::Zero(n);
  Eigen::Matrix3d I_cmg;
  const Eigen::Vector3d h = relative_momentum(y_, &I_cmg);
  H_ = (p_.inertia_B + I_cmg) * w + h;
  if (torque_) hg_ = p_.cluster.gimbal_inertia * ((core::Rz(y_.th) * cluster_.gimbal_axes()).transpose() * w + y_.d_dot);
  k_ = k;
  refresh();
}

bool ClusterPlant::step(const ActuatorStateData& a, std::string* why) {
  if (torque_) {
    if (!usable_torque_state(a, k_, cluster_.count(), stepper_, why)) return false;
    advance_torque(a.gimbal_torque, stepper_ ? a.stepper_rate : 0.0, p_.dt_s);
    if (stepper_) y_.th = a.stepper_angle;  // measured stepper angle; H_B and h_ga kept
    ++k_;
    refresh();
    return true;
  }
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
  w_ = torque_ ? omega_torque(H_, hg_, axes_of(y_), &y_) : omega_of(H_, y_);  // torque: y_.d_dot from h_ga too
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
