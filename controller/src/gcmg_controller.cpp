#include "hil/controller/gcmg_controller.hpp"

#include "hil/controller/acceleration.hpp"
#include "hil/controller/steering.hpp"
#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"
#include "hil/core/inertia.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::controller {

namespace {

using core::num;
using core::vec;

[[noreturn]] void refuse(const std::string& what) {
  throw std::invalid_argument("GcmgController: " + what);
}

const ControllerParams& checked(const ControllerParams& p) {
  core::validate(p.cluster, "GcmgController");
  const int n = p.cluster.count;
  if (p.steering == Steering::kVscmgWeighted)
    refuse("steering vscmg_weighted needs a VSCMG cluster: use make_controller() / VscmgController");
  if (!(p.kp >= 0.0) || !std::isfinite(p.kp)) refuse("kp must be >= 0 N m, got " + num(p.kp));
  if (!(p.kw >= 0.0) || !std::isfinite(p.kw)) refuse("kw must be >= 0 N m s/rad, got " + num(p.kw));
  if (!(p.kappa >= 0.0) || !std::isfinite(p.kappa)) refuse("kappa must be >= 0 1/s, got " + num(p.kappa));
  if (p.gamma.size() != n + 1)
    refuse("gamma needs " + std::to_string(n + 1) + " diagonal entries (N gimbals + stepper), got " +
           std::to_string(p.gamma.size()));
  if (!p.gamma.allFinite() || (p.gamma.array() < 0.0).any())
    refuse("gamma entries must be finite and >= 0, got " + vec(p.gamma));
  if (p.gimbal_target.size() != n)
    refuse("gimbal_target needs " + std::to_string(n) + " entries, got " +
           std::to_string(p.gimbal_target.size()));
  if (!p.gimbal_target.allFinite()) refuse("gimbal_target must be finite, got " + vec(p.gimbal_target));
  if (!std::isfinite(p.stepper_target)) refuse("stepper_target must be finite, got " + num(p.stepper_target));
  const auto& a = p.avoidance;
  if (!(a.lambda0 >= 0.0) || !std::isfinite(a.lambda0))
    refuse("avoidance.lambda0 must be >= 0 (N m s)^2, got " + num(a.lambda0));
  if (!(a.mu >= 0.0) || !std::isfinite(a.mu)) refuse("avoidance.mu must be >= 0, got " + num(a.mu));
  if (!(a.k_sigma >= 0.0) || !std::isfinite(a.k_sigma))
    refuse("avoidance.k_sigma must be >= 0, got " + num(a.k_sigma));
  if (a.rule == Avoidance::kSigma && (!(a.h_ref > 0.0) || !std::isfinite(a.h_ref) || a.n_ref < 1))
    refuse("avoidance eq87 needs h_ref > 0 N m s and n_ref >= 1, got " + num(a.h_ref) + ", " +
           std::to_string(a.n_ref));
  if (!(p.gimbal_rate_max > 0.0) || !std::isfinite(p.gimbal_rate_max))
    refuse("gimbal_rate_max must be > 0 rad/s, got " + num(p.gimbal_rate_max));
  if (!(p.stepper_rate_max >= 0.0) || !std::isfinite(p.stepper_rate_max))
    refuse("stepper_rate_max must be >= 0 rad/s, got " + num(p.stepper_rate_max));
  if (!(p.stepper_angle_min < p.stepper_angle_max) || !std::isfinite(p.stepper_angle_min) ||
      !std::isfinite(p.stepper_angle_max))
    refuse("stepper angle limits must be finite with min < max, got [" + num(p.stepper_angle_min) +
           ", " + num(p.stepper_angle_max) + "] rad");
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) refuse("dt_s must be > 0 s, got " + num(p.dt_s));
  if (!(p.k_delta > 0.0) || !std::isfinite(p.k_delta)) refuse("k_delta must be > 0 1/s, got " + num(p.k_delta));
  if (!p.constant_torque_B.allFinite()) refuse("constant_torque_B must be finite, got " + vec(p.constant_torque_B));
  if (p.gimbal_command == GimbalCommand::kTorque && p.gimbal_loop != GimbalLoop::kAcceleration)
    refuse("gimbal_command torque needs gimbal_loop acceleration (the torques are P2 eq. 57's)");
  if (p.has_reference && p.reference_steering == Steering::kVscmgWeighted)
    refuse("reference_steering vscmg_weighted is not a gimbal-only law");
  if (p.torque_law == TorqueLaw::kLyapunov || p.gimbal_loop == GimbalLoop::kAcceleration) {
    const std::string jp = core::inertia_problem(p.spacecraft_inertia_B);
    if (!jp.empty()) refuse("spacecraft_inertia_B " + jp);
  }
  for (std::size_t i = 0; i < p.targets.size(); ++i)
    if (!TargetSchedule::usable(p.targets[i]))
      refuse("targets[" + std::to_string(i) + "] needs a finite time and a non-zero quaternion, got t " +
             num(p.targets[i].t_from_s) + " s, q " + vec(p.targets[i].q_des));
  return p;
}

}  // namespace

GcmgController::GcmgController(const ControllerParams& p) : p_(checked(p)), cluster_(p.cluster) {
  for (const auto& t : p_.targets) set_target(t);
}

void GcmgController::set_target(const AttitudeTargetData& t) { targets_.set(t); }

Eigen::VectorXd GcmgController::steer(Steering law, const Eigen::MatrixXd& R, const Eigen::MatrixXd& Rpinv,
                                      const Eigen::Vector3d& b, const Eigen::VectorXd& e, SteeringStatus* ss) const {
  const int n = cluster_.count();
  switch (law) {
    case Steering::kMoorePenrose:
    case Steering::kVscmgWeighted:  // refused by the constructor
      return Rpinv * b;
    case Steering::kGcmgNullMotion:  // P1 eq. 53-54
      if (R.cols() == n + 1) return Rpinv * b + null_motion(R, Rpinv, p_.kappa, p_.gamma, e);
      return Rpinv * b + null_motion(R, Rpinv, p_.kappa, p_.gamma.head(n), e.head(n));
    case Steering::kSingularityRobust:  // P2 eq. 60-61
      return singularity_robust(R, b, p_.avoidance, ss);
    case Steering::kSda:  // P2 eq. 71-72
      return singular_direction_avoidance(R, b, p_.avoidance, ss);
  }
  return Eigen::VectorXd::Zero(R.cols());
}

ActuatorCommandData GcmgController::compute(const PlantStateData& s, ControllerStatusData* status) {
  const int n = cluster_.count();
  ActuatorCommandData cmd;
  cmd.step = s.step;
  cmd.t_s = s.t_s;
  cmd.gimbal_rate_cmd = Eigen::VectorXd::Zero(n);
  if (p_.gimbal_command == GimbalCommand::kTorque) cmd.gimbal_torque_cmd = Eigen::VectorXd::Zero(n);
  cmd.stepper_rate_cmd = 0.0;
  ControllerStatusData st;
  st.step = s.step;
  st.t_s = s.t_s;

  // theta_z_ddot of the previous step (docs/design.md#erratum-eq53), from our own commanded rates.
  const bool same_step = have_last_ && s.step == last_step_;
  const double theta_ddot = same_step ? (rate_2_ - rate_3_) / p_.dt_s : (rate_1_ - rate_2_) / p_.dt_s;
  const auto record = [&](double rate) {
    if (!same_step) {
      rate_3_ = rate_2_;
      rate_2_ = rate_1_;
    }
    rate_1_ = rate;
    last_step_ = s.step;
    have_last_ = true;
  };
  const auto finish = [&](double rate) {
    record(rate);
    if (status) *status = st;
    return cmd;
  };

  const bool accel = p_.gimbal_loop == GimbalLoop::kAcceleration;
  const bool rates_known = s.gimbal_rate.size() == n && s.gimbal_rate.allFinite() && std::isfinite(s.stepper_rate);
  Eigen::Vector4d q;  // truth or sensor readings (controller.attitude_source)
  Eigen::Vector3d w;
  const bool valid = attitude_input(s, p_.attitude_source, &q, &w) && s.gimbal_angle.size() == n &&
                     s.gimbal_angle.allFinite() && std::isfinite(s.stepper_angle) && std::isfinite(s.t_s) &&
                     (rates_known || !accel);  // eq. 56 needs the measured rates
  if (!valid) {
    st.invalid_state = true;
    return finish(0.0);
  }

  const Eigen::VectorXd& delta = s.gimbal_angle;
  const double theta = s.stepper_angle;
  // P1 eq. 38; without a stepper (sgcmg, vscmg at constant speed) the gimbals alone, A.
  // The acceleration loop steers with P2's D (eq. 54) in place of A.
  const bool stepper = p_.cluster.has_stepper();
  const double theta_dot = stepper && rates_known ? s.stepper_rate : 0.0;
  Eigen::MatrixXd R = stepper ? cluster_.full_jacobian(delta, theta, w)
                              : Eigen::MatrixXd(cluster_.jacobian_B(delta, theta));
  if (accel) R.leftCols(n) = p2_torque_jacobian(cluster_, delta, theta, w + theta_dot * Eigen::Vector3d::UnitZ());
  Eigen::VectorXd rates_meas = Eigen::VectorXd::Zero(R.cols());
  if (rates_known) {
    rates_meas.head(n) = s.gimbal_rate;
    if (stepper) rates_meas[n] = s.stepper_rate;
    st.torque_produced_B = R * rates_meas;  // P2 eq. 73 (P1 eq. 38 with the stepper column)
  }
  // R# (and the diagnostics) of P1 eq. 43; the other laws reuse only the diagnostics.
  SteeringStatus ss;
  const Eigen::MatrixXd Rpinv = moore_penrose_inverse(R, &ss);
  const auto report = [&](const SteeringStatus& x) {
    st.sigma_min = x.sigma_min;
    st.manipulability_R = x.manipulability;
    st.manipulability_A = core::manipulability(R.leftCols(n));
    st.singular_direction_B = x.singular_direction;
    st.damping = x.damping;
  };
  report(ss);

  const AttitudeTargetData* tgt = targets_.active(s.t_s);
  const bool constant = p_.torque_law == TorqueLaw::kConstant;
  if (!tgt && !constant) return finish(0.0);  // all zero before the first target (docs/design.md#erratum-error-quaternion)

  const Eigen::Vector3d h_cmg = cluster_.momentum_B(delta, theta);
  const double jzz = stepper ? p_.cluster.stepper_inertia : 0.0;
  Eigen::Vector3d b = p_.constant_torque_B;  // P2 example 1: L_r constant, no attitude loop
  if (!constant) {
    const Eigen::Vector4d qe = att::error(tgt->q_des, q);  // P1 eq. 18 (= G^T(q_f) q of P2 eq. 47)
    const Eigen::Vector3d qv = qe.tail<3>();
    const Eigen::Vector3d Tc = p_.kp * qv + p_.kw * w;  // P1 eq. 17, torque the cluster must produce
    st.attitude_error_B = qv;
    st.torque_cmd_B = Tc;
    b = Tc - Eigen::Vector3d(0, 0, jzz * theta_ddot) - w.cross(h_cmg);  // P1 eq. 42
    if (p_.torque_law == TorqueLaw::kLyapunov) {
      // P2 eq. 47: h x omega with the TOTAL momentum; P1's b already holds h_cmg x omega,
      // so the body's (J + I_cmg) omega, the gimbal frames' I_g delta_dot g and the
      // stepper's momentum are added.
      const Eigen::Matrix3d I_cmg = cmg_inertia(cluster_, delta, theta);
      Eigen::Vector3d h_rest = (p_.spacecraft_inertia_B + I_cmg) * w;
      if (rates_known) h_rest += p_.cluster.gimbal_inertia * (core::Rz(theta) * cluster_.gimbal_axes() * s.gimbal_rate);
      if (stepper)  // the cluster turning on the stepper (P1 eq. 32, full order: + I_cmg theta_z_dot e_z)
        h_rest += (jzz * Eigen::Matrix3d::Identity() + I_cmg) * (theta_dot * Eigen::Vector3d::UnitZ());
      b += h_rest.cross(w);
    }
  } else {
    st.torque_cmd_B = b;
  }
  st.torque_request_B = b;

  Eigen::VectorXd e(n + 1);  // null-motion error (P1 eq. 54)
  e.head(n) = delta - p_.gimbal_target;
  e[n] = theta - p_.stepper_target;
  Eigen::VectorXd u = steer(p_.steering, R, Rpinv, b, e, &ss);
  report(ss);
  st.damped_inverse = ss.damped_inverse;
  if (ss.invalid || !u.allFinite()) {  // cannot happen with a finite state; never send NaN anyway
    st.invalid_state = true;
    return finish(0.0);
  }
  st.command_error_Nm = (b - R * u).norm();
  if (p_.has_reference) {  // shadow law on the same R and b (P2 eq. 80); never commanded
    SteeringStatus rs;
    const Eigen::VectorXd ur = steer(p_.reference_steering, R, Rpinv, b, e, &rs);
    st.has_reference = ur.allFinite();
    st.reference_error_Nm = st.has_reference ? (b - R * ur).norm() : 0.0;
  }

  Eigen::VectorXd gr = u.head(n);
  if (accel) gr = s.gimbal_rate + p_.dt_s * gimbal_acceleration(p_.k_delta, gr, s.gimbal_rate);  // P2 eq. 56
  st.gimbal_rate_saturated = saturate_common(gr, p_.gimbal_rate_max);  // P1 eq. 87
  const StepperLimit sl = limit_stepper(stepper ? u[n] : 0.0, theta, p_.dt_s, p_.stepper_rate_max,
                                        p_.stepper_angle_min, p_.stepper_angle_max);
  st.stepper_rate_saturated = sl.rate_saturated;
  st.stepper_angle_limited = sl.angle_limited;
  if (accel) {
    // The acceleration actually commanded (after eq. 87) and the gimbal torques that
    // realise it (P2 eq. 57), with omega_dot solved from the same motion.
    ActuatorMotion m{delta, s.gimbal_rate, (gr - s.gimbal_rate) / p_.dt_s, theta, theta_dot, theta_ddot};
    const Eigen::Vector3d w_dot = body_acceleration(cluster_, p_.spacecraft_inertia_B, m, w);
    st.gimbal_accel_cmd = m.delta_ddot;
    st.gimbal_torque_cmd = gimbal_torque(cluster_, m, w, w_dot);
  }

  cmd.gimbal_rate_cmd = gr;
  if (p_.gimbal_command == GimbalCommand::kTorque) cmd.gimbal_torque_cmd = st.gimbal_torque_cmd;
  cmd.stepper_rate_cmd = sl.rate;
  return finish(sl.rate);
}

}  // namespace hil::controller
