#include "hil/controller/acceleration.hpp"

#include <Eigen/Dense>

namespace hil::controller {

namespace {

struct Axes {
  Eigen::Matrix3Xd s, t, g;  // body frame
};

Axes axes(const core::GcmgCluster& c, const Eigen::VectorXd& delta, double theta_z) {
  const Eigen::Matrix3d rz = core::Rz(theta_z);
  return {rz * c.spin_axes(delta), rz * c.torque_axes(delta), rz * c.gimbal_axes()};
}

}  // namespace

Eigen::Matrix3Xd p2_torque_jacobian(const core::GcmgCluster& c, const Eigen::VectorXd& delta, double theta_z,
                                    const Eigen::Vector3d& omega_C_B) {
  const Axes a = axes(c, delta, theta_z);
  const auto& p = c.params();
  const double k = 0.5 * (p.spin_inertia() - p.transverse_inertia);
  Eigen::Matrix3Xd D = c.h_f() * a.t;  // -A_t diag(h_swr) in P2's signs
  for (int i = 0; i < c.count(); ++i)
    D.col(i) += k * (a.s.col(i) * a.t.col(i).dot(omega_C_B) + a.t.col(i) * a.s.col(i).dot(omega_C_B));
  return D;
}

Eigen::VectorXd gimbal_acceleration(double k_delta, const Eigen::VectorXd& rates_des, const Eigen::VectorXd& rates) {
  return k_delta * (rates_des - rates);
}

Eigen::Matrix3d cmg_inertia(const core::GcmgCluster& c, const Eigen::VectorXd& delta, double theta_z) {
  const Axes a = axes(c, delta, theta_z);
  const auto& p = c.params();
  return p.spin_inertia() * a.s * a.s.transpose() + p.transverse_inertia * a.t * a.t.transpose() +
         p.gimbal_inertia * a.g * a.g.transpose();
}

Eigen::Vector3d body_acceleration(const core::GcmgCluster& c, const Eigen::Matrix3d& J, const ActuatorMotion& m,
                                  const Eigen::Vector3d& w) {
  const auto& p = c.params();
  const Axes a = axes(c, m.delta, m.theta_z);
  const bool stepper = p.has_stepper();
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const double th_dot = stepper ? m.theta_z_dot : 0.0, th_ddot = stepper ? m.theta_z_ddot : 0.0;
  const Eigen::Matrix3d I = cmg_inertia(c, m.delta, m.theta_z);
  // Axis rates in B: s_dot = delta_dot t + theta_dot e_z x s, t_dot = -delta_dot s + ..., g_dot = theta_dot e_z x g.
  Eigen::Matrix3d I_dot = Eigen::Matrix3d::Zero();
  Eigen::Vector3d h_rel = Eigen::Vector3d::Zero(), h_rel_dot = Eigen::Vector3d::Zero();
  for (int i = 0; i < c.count(); ++i) {
    const Eigen::Vector3d s = a.s.col(i), t = a.t.col(i), g = a.g.col(i);
    const Eigen::Vector3d sd = m.delta_dot[i] * t + th_dot * ez.cross(s);
    const Eigen::Vector3d td = -m.delta_dot[i] * s + th_dot * ez.cross(t);
    const Eigen::Vector3d gd = th_dot * ez.cross(g);
    I_dot += p.spin_inertia() * (sd * s.transpose() + s * sd.transpose()) +
             p.transverse_inertia * (td * t.transpose() + t * td.transpose()) +
             p.gimbal_inertia * (gd * g.transpose() + g * gd.transpose());
    h_rel += c.h_f() * s + p.gimbal_inertia * m.delta_dot[i] * g;
    h_rel_dot += c.h_f() * sd + p.gimbal_inertia * (m.delta_ddot[i] * g + m.delta_dot[i] * gd);
  }
  if (stepper) {  // the cluster turning on the stepper (P1 eq. 32; ClusterPlant's full-order term)
    h_rel += (p.stepper_inertia * Eigen::Matrix3d::Identity() + I) * (th_dot * ez);
    h_rel_dot += p.stepper_inertia * th_ddot * ez + I_dot * (th_dot * ez) + I * (th_ddot * ez);
  }
  const Eigen::Matrix3d Jt = J + I;
  const Eigen::Vector3d H = Jt * w + h_rel;
  return Jt.ldlt().solve(H.cross(w) - I_dot * w - h_rel_dot);  // P2 eq. 30 differentiated through eq. 33
}

Eigen::VectorXd gimbal_torque(const core::GcmgCluster& c, const ActuatorMotion& m, const Eigen::Vector3d& w,
                              const Eigen::Vector3d& w_dot) {
  const auto& p = c.params();
  const Axes a = axes(c, m.delta, m.theta_z);
  const bool stepper = p.has_stepper();
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const double th_dot = stepper ? m.theta_z_dot : 0.0, th_ddot = stepper ? m.theta_z_ddot : 0.0;
  const Eigen::Vector3d wc = w + th_dot * ez, wc_dot = w_dot + th_ddot * ez;
  Eigen::VectorXd gg(c.count());
  for (int i = 0; i < c.count(); ++i) {
    const Eigen::Vector3d s = a.s.col(i), t = a.t.col(i), g = a.g.col(i);
    const double g_wc_dot = th_dot * ez.cross(g).dot(w) + g.dot(wc_dot);  // d/dt (g . omega_C)
    gg[i] = p.gimbal_inertia * (g_wc_dot + m.delta_ddot[i]) +
            t.dot(wc) * ((p.transverse_inertia - p.spin_inertia()) * s.dot(wc) - c.h_f());  // P2 eq. 57
  }
  return gg;
}

}  // namespace hil::controller
