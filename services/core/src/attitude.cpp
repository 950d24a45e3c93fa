#include "hil/core/attitude.hpp"

#include <cmath>

namespace hil::att {

Quat multiply(const Quat& a, const Quat& b) {
  Quat r;
  r[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  r[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  r[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  r[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  return r;
}

Quat conjugate(const Quat& q) { return Quat(q[0], -q[1], -q[2], -q[3]); }

Quat normalized(const Quat& q) {
  const double n = q.norm();
  if (!(n > 0.0)) return Quat(1, 0, 0, 0);
  return q / n;
}

Quat derivative(const Quat& q, const Eigen::Vector3d& omega_B) {
  return 0.5 * multiply(q, Quat(0.0, omega_B.x(), omega_B.y(), omega_B.z()));
}

Quat propagate_exp(const Quat& q, const Eigen::Vector3d& omega_B, double dt) {
  const double w = omega_B.norm();
  if (w < 1e-300) return q;
  const double half = 0.5 * w * dt;
  const Eigen::Vector3d axis = omega_B / w;
  const double s = std::sin(half);
  return multiply(q, Quat(std::cos(half), axis.x() * s, axis.y() * s, axis.z() * s));
}

Quat error(const Quat& q_des, const Quat& q) {
  return multiply(conjugate(normalized(q_des)), normalized(q));
}

Eigen::Matrix3d body_to_inertial(const Quat& qin) {
  const Quat q = normalized(qin);
  const double q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3];
  Eigen::Matrix3d C;
  C << 1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2),
      2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1),
      2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2);
  return C;
}

Eigen::Vector3d euler321(const Quat& qin) {
  const Quat q = normalized(qin);
  const double q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3];
  const double roll = std::atan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2));
  double sp = 2 * (q0 * q2 - q3 * q1);
  sp = sp > 1 ? 1 : (sp < -1 ? -1 : sp);
  const double pitch = std::asin(sp);
  const double yaw = std::atan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3));
  return Eigen::Vector3d(roll, pitch, yaw);
}

Quat from_axis_angle(const Eigen::Vector3d& axis, double angle_rad) {
  const Eigen::Vector3d a = axis.normalized();
  const double s = std::sin(0.5 * angle_rad);
  return Quat(std::cos(0.5 * angle_rad), a.x() * s, a.y() * s, a.z() * s);
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace hil::att
