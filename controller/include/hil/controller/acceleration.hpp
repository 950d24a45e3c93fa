// P2's acceleration steering (Ford & Hall 2000, eq. 54-57) on any cluster: the torque
// Jacobian with the gimbal-frame inertia term, the gimbal acceleration law, the body
// acceleration it implies and the gimbal-axis torques a torque-driven gimbal would need.
//
// Frames and signs: body frame B; the cluster axes rotated by Rz(theta_z) (no stepper:
// theta_z = 0); t_i = g_i x s_i is P1's transverse axis, the NEGATIVE of P2's a_t
// (docs/design.md#erratum-p2-geometry), so P2's -A_t diag(h_swr) is our A. omega_C = omega + theta_z_dot e_z
// is the rate of the cluster frame (P2 has no stepper: omega_C = omega).
//   D        = A + 1/2 (I_s - I_t) [(s_i t_i^T + t_i s_i^T) omega_C]_i           (P2 eq. 54, omega_f = 0)
//   delta_dd = K_delta (D# L_r - delta_dot)                                      (P2 eq. 56)
//   g_g,i    = I_g (d/dt(g_i . omega_C) + delta_dd_i)
//              + (t_i . omega_C) [(I_t - I_s)(s_i . omega_C) - h_w]               (P2 eq. 31-32, 57)
//   omega_dot from H_dot = H x omega with H = (J + I_cmg) omega + h_rel          (P2 eq. 30, 33),
//   differentiated with the gimbal accelerations (P2 eq. 57 solved with omega_dot, docs/design.md#erratum-eq57).
// h_w = J_s Omega (wheel relative momentum), I_s = J_s + I_sg, I_t, I_g of the cluster
// datasheet; constant wheel speeds. No I/O; never throws.
#pragma once

#include "hil/core/cluster.hpp"

#include <Eigen/Core>

namespace hil::controller {

/// Positions, rates and accelerations of the actuators at one instant.
struct ActuatorMotion {
  Eigen::VectorXd delta;       ///< gimbal angles, rad (size N)
  Eigen::VectorXd delta_dot;   ///< gimbal rates, rad/s (size N)
  Eigen::VectorXd delta_ddot;  ///< gimbal accelerations, rad/s^2 (size N)
  double theta_z = 0.0;        ///< stepper angle, rad (0 without a stepper)
  double theta_z_dot = 0.0;    ///< stepper rate, rad/s
  double theta_z_ddot = 0.0;   ///< stepper acceleration, rad/s^2
};

/// D of P2 eq. 54 in the body frame (3 x N), N m s. Equals jacobian_B() when I_s = I_t.
Eigen::Matrix3Xd p2_torque_jacobian(const core::GcmgCluster& c, const Eigen::VectorXd& delta, double theta_z,
                                    const Eigen::Vector3d& omega_C_B);

/// P2 eq. 56: K_delta (rates_des - rates).
Eigen::VectorXd gimbal_acceleration(double k_delta, const Eigen::VectorXd& rates_des,
                                    const Eigen::VectorXd& rates);

/// Central inertia of the CMGs I_cmg = sum I_s s s^T + I_t t t^T + I_g g g^T, body frame, kg m^2.
Eigen::Matrix3d cmg_inertia(const core::GcmgCluster& c, const Eigen::VectorXd& delta, double theta_z);

/// Body angular acceleration with no external torque, rad/s^2, for spacecraft inertia
/// J (without the CMGs' central inertias) moving with `m` (the wheels at nominal speed).
Eigen::Vector3d body_acceleration(const core::GcmgCluster& c, const Eigen::Matrix3d& J,
                                  const ActuatorMotion& m, const Eigen::Vector3d& omega_B);

/// Gimbal-axis torques g_g (P2 eq. 57), N m (size N), given the body rate and acceleration.
Eigen::VectorXd gimbal_torque(const core::GcmgCluster& c, const ActuatorMotion& m, const Eigen::Vector3d& omega_B,
                              const Eigen::Vector3d& omega_dot_B);

}  // namespace hil::controller
