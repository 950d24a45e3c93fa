// Attitude math on scalar-first Hamilton quaternions [q0, q1, q2, q3] (P1 eq. 16).
#pragma once

#include <Eigen/Core>

namespace hil::att {

using Quat = Eigen::Vector4d;  ///< scalar-first

/// Hamilton product a (x) b.
Quat multiply(const Quat& a, const Quat& b);
/// Conjugate q* = [q0, -q1, -q2, -q3].
Quat conjugate(const Quat& q);
/// q / |q|; returns identity for a zero quaternion.
Quat normalized(const Quat& q);
/// Quaternion rate q_dot = 1/2 q (x) [0, omega] (P1 eq. 16), omega in the body frame.
Quat derivative(const Quat& q, const Eigen::Vector3d& omega_B);
/// Exact exponential-map update of P1 eq. 86: q (x) [cos(|w| dt/2), w/|w| sin(|w| dt/2)].
Quat propagate_exp(const Quat& q, const Eigen::Vector3d& omega_B, double dt);
/// Error quaternion q_err = q_des* (x) q (P1 eq. 18), both normalised first.
Quat error(const Quat& q_des, const Quat& q);
/// Direction cosine matrix C_NB that maps body-frame vectors to the inertial frame.
Eigen::Matrix3d body_to_inertial(const Quat& q);
/// 3-2-1 Euler angles [roll (x), pitch (y), yaw (z)] in rad of the rotation q.
Eigen::Vector3d euler321(const Quat& q);
/// Quaternion of a rotation by `angle_rad` about the unit axis `axis`.
Quat from_axis_angle(const Eigen::Vector3d& axis, double angle_rad);
/// Skew-symmetric cross-product matrix [v x].
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

constexpr double kDeg = 3.14159265358979323846 / 180.0;  ///< rad per degree

}  // namespace hil::att
