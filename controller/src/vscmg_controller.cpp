#include "hil/controller/vscmg_controller.hpp"

#include "hil/controller/steering.hpp"
#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::controller {

namespace {

using core::num;
using core::vec;

const ControllerParams& checked(const ControllerParams& p) {
  auto issues = check(p);
  if (p.steering != Steering::kVscmgWeighted)
    issues.push_back({"", "controller.steering", "vscmg_weighted for VscmgController (make_controller picks the law)",
                      steering_name(p.steering)});
  config::refuse("VscmgController", issues);
  return p;
}

}  // namespace

Eigen::Matrix3Xd vscmg_c0(const core::GcmgCluster& c, const Eigen::VectorXd& delta) {
  return c.C0(delta);  // P1 eq. 13
}

Eigen::Matrix3Xd vscmg_c1(const core::GcmgCluster& c, const Eigen::VectorXd& delta,
                          const Eigen::VectorXd& omega_wheel, const Eigen::Vector3d& omega_C) {
  return c.C1(delta, omega_wheel, omega_C);  // P1 eq. 14
}

VscmgController::VscmgController(const ControllerParams& p) : p_(checked(p)), cluster_(p.cluster) {
  if (p_.vscmg.omega_des.size() == 0) p_.vscmg.omega_des = Eigen::VectorXd::Constant(p_.cluster.count, p_.cluster.wheel_speed);
  for (const auto& t : p_.targets) set_target(t);
}

void VscmgController::set_target(const AttitudeTargetData& t) { targets_.set(t); }

ActuatorCommandData VscmgController::compute(const PlantStateData& s, ControllerStatusData* status) {
  const int n = cluster_.count();
  ActuatorCommandData cmd;
  cmd.step = s.step;
  cmd.t_s = s.t_s;
  cmd.gimbal_rate_cmd = Eigen::VectorXd::Zero(n);
  cmd.wheel_speed_cmd = s.wheel_speed.size() == n && s.wheel_speed.allFinite() ? s.wheel_speed : p_.vscmg.omega_des;
  ControllerStatusData st;
  st.step = s.step;
  st.t_s = s.t_s;
  const auto finish = [&] {
    if (status) *status = st;
    return cmd;
  };
  Eigen::Vector4d q;  // truth or sensor readings (controller.attitude_source)
  Eigen::Vector3d w;
  const bool valid = attitude_input(s, p_.attitude_source, &q, &w) && s.gimbal_angle.size() == n &&
                     s.gimbal_angle.allFinite() && s.wheel_speed.size() == n && s.wheel_speed.allFinite() &&
                     std::isfinite(s.stepper_angle) && std::isfinite(s.t_s);
  if (!valid) {
    st.invalid_state = true;
    return finish();
  }
  const Eigen::VectorXd& delta = s.gimbal_angle;
  const Eigen::VectorXd& Om = s.wheel_speed;
  const Eigen::Matrix3d Rz = core::Rz(s.stepper_angle);  // zero for a VSCMG cluster
  Eigen::MatrixXd R(3, 2 * n);
  const Eigen::Matrix3Xd C1 = cluster_.C1(delta, Om, w, s.stepper_angle);
  R << cluster_.C0(delta, s.stepper_angle), C1;  // P1 eq. 20
  const double m = core::manipulability(C1);  // P1 eq. 25
  Eigen::VectorXd wdiag(2 * n);
  wdiag << Eigen::VectorXd::Constant(n, p_.vscmg.w_rw0 * std::exp(-p_.vscmg.zeta * m)),  // P1 eq. 23
      Eigen::VectorXd::Constant(n, p_.vscmg.w_cmg);
  SteeringStatus ss;
  const Eigen::MatrixXd Rp = weighted_inverse(R, wdiag, &ss);  // P1 eq. 24
  st.sigma_min = ss.sigma_min;
  st.manipulability_R = ss.manipulability;
  st.manipulability_A = m;
  st.damped_inverse = ss.damped_inverse;

  const AttitudeTargetData* tgt = targets_.active(s.t_s);
  if (!tgt) return finish();  // before the first target: wheel speeds held, gimbals still

  const Eigen::Vector4d qe = att::error(tgt->q_des, q);  // P1 eq. 18
  const Eigen::Vector3d Tc = p_.kp * qe.tail<3>() + p_.kw * w;  // P1 eq. 17
  st.attitude_error_B = qe.tail<3>();
  st.torque_cmd_B = Tc;
  const Eigen::Vector3d h = Rz * cluster_.momentum(delta, Om);
  // P1 eq. 11/19 request T_c itself; compensate_omega_x_h (default) also cancels omega x h.
  const Eigen::Vector3d b = p_.vscmg.compensate_omega_x_h ? Eigen::Vector3d(Tc - w.cross(h)) : Tc;
  st.torque_request_B = b;
  st.singular_direction_B = ss.singular_direction;

  Eigen::VectorXd e(2 * n), g(2 * n);
  e << Om - p_.vscmg.omega_des, delta - p_.gimbal_target;  // P1 eq. 28-29
  g << Eigen::VectorXd::Constant(n, p_.vscmg.g_rw), Eigen::VectorXd::Constant(n, p_.vscmg.g_cmg);  // eq. 27
  Eigen::VectorXd pdot = Rp * b;
  pdot += null_motion(R, Rp, p_.vscmg.rho, g, e);  // P1 eq. 26
  if (ss.invalid || !pdot.allFinite()) {
    st.invalid_state = true;
    return finish();
  }
  st.command_error_Nm = (b - R * pdot).norm();
  Eigen::VectorXd gr = pdot.tail(n);
  st.gimbal_rate_saturated = saturate_common(gr, p_.gimbal_rate_max);  // P1 eq. 87
  cmd.gimbal_rate_cmd = gr;
  cmd.wheel_speed_cmd = Om + pdot.head(n) * p_.dt_s;
  return finish();
}

}  // namespace hil::controller
