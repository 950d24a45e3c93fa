#include "hil/core/cluster.hpp"
#include "hil/core/format.hpp"

#include "hil/core/types.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hil::core {

namespace {

constexpr double kPi = 180.0 * att::kDeg;

[[noreturn]] void refuse(const char* where, const std::string& what) {
  throw std::invalid_argument(std::string(where) + ": " + what);
}

}  // namespace

void validate(const ClusterParams& p, const char* where) {
  if (p.count < 3 || p.count > kMaxCmgs)
    refuse(where, "cluster count must be in [3, " + std::to_string(kMaxCmgs) + "], got " +
                      std::to_string(p.count));
  if (!(p.skew_angle > 0.0 && p.skew_angle < 0.5 * kPi))
    refuse(where, "cluster skew_angle must be in (0, 90) deg, got " +
                      num(p.skew_angle / att::kDeg) + " deg");
  if (!(p.wheel_inertia > 0.0) || !std::isfinite(p.wheel_inertia))
    refuse(where, "cluster wheel_inertia must be > 0 kg m^2, got " + num(p.wheel_inertia));
  if (!(p.wheel_speed > 0.0) || !std::isfinite(p.wheel_speed))
    refuse(where, "cluster wheel_speed must be > 0 rad/s, got " + num(p.wheel_speed));
  if (!(p.stepper_inertia >= 0.0) || !std::isfinite(p.stepper_inertia))
    refuse(where, "cluster stepper_inertia must be >= 0 kg m^2, got " + num(p.stepper_inertia));
}

ClusterParams loadClusterParams(const hil::config::Node& root) {
  ClusterParams p;
  const hil::config::Node c = root.child("cluster");
  c.choice("type", {"gcmg"});
  const std::int64_t n = c.integer("count", 4, {1, static_cast<double>(kMaxCmgs)});
  // The GCMG of P1 section 2.2 is a four-SGCMG pyramid (eq. 30, 36, 37 are written for 4).
  if (n != 4) c.fail("count", "4 gimbal axes", std::to_string(n));
  p.count = 4;
  p.skew_angle = c.number("skew_angle_deg", 54.73, {1e-3, 89.999}, "deg") * att::kDeg;
  p.wheel_inertia = c.number("wheel_inertia_kgm2", 9.5e-4, {1e-12, 10.0}, "kg m^2");
  p.wheel_speed = c.number("wheel_speed_rad_s", 1047.2, {1e-6, 1e5}, "rad/s");
  p.stepper_inertia = c.number("stepper_inertia_kgm2", 38e-4, {0.0, 10.0}, "kg m^2");
  return p;
}

Eigen::Matrix3d Rz(double theta_z) {
  const double c = std::cos(theta_z), s = std::sin(theta_z);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d dRz(double theta_z) {
  const double c = std::cos(theta_z), s = std::sin(theta_z);
  Eigen::Matrix3d r;
  r << -s, -c, 0, c, -s, 0, 0, 0, 0;
  return r;
}

double manipulability(const Eigen::MatrixXd& jac) {
  const double d = (jac * jac.transpose()).determinant();
  return d > 0.0 ? std::sqrt(d) : 0.0;
}

GcmgCluster::GcmgCluster(const ClusterParams& p) : p_(p) {
  validate(p_, "GcmgCluster");
  h_f_ = p_.wheel_momentum();
  const int n = p_.count;
  g_.resize(3, n);
  s0_.resize(3, n);
  t0_.resize(3, n);
  const double sb = std::sin(p_.skew_angle), cb = std::cos(p_.skew_angle);
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    const double cp = std::cos(phi), sp = std::sin(phi);
    g_.col(i) = Eigen::Vector3d(sb * cp, sb * sp, cb);
    s0_.col(i) = Eigen::Vector3d(-sp, cp, 0.0);
    t0_.col(i) = Eigen::Vector3d(g_.col(i)).cross(Eigen::Vector3d(s0_.col(i)));
  }
}

Eigen::Matrix3Xd GcmgCluster::spin_axes(const Eigen::VectorXd& delta) const {
  Eigen::Matrix3Xd s(3, p_.count);
  for (int i = 0; i < p_.count; ++i)
    s.col(i) = std::cos(delta[i]) * s0_.col(i) + std::sin(delta[i]) * t0_.col(i);
  return s;
}

Eigen::Vector3d GcmgCluster::momentum(const Eigen::VectorXd& delta) const {
  return h_f_ * spin_axes(delta).rowwise().sum();
}

Eigen::Matrix3Xd GcmgCluster::jacobian(const Eigen::VectorXd& delta) const {
  // d s_i / d delta_i = -sin d s0 + cos d (g x s0) = g x s_i.
  Eigen::Matrix3Xd a(3, p_.count);
  for (int i = 0; i < p_.count; ++i)
    a.col(i) = h_f_ * (std::cos(delta[i]) * t0_.col(i) - std::sin(delta[i]) * s0_.col(i));
  return a;
}

Eigen::Vector3d GcmgCluster::momentum_B(const Eigen::VectorXd& delta, double theta_z) const {
  return Rz(theta_z) * momentum(delta);
}

Eigen::Matrix3Xd GcmgCluster::jacobian_B(const Eigen::VectorXd& delta, double theta_z) const {
  return Rz(theta_z) * jacobian(delta);
}

Eigen::Vector3d GcmgCluster::stepper_column(const Eigen::VectorXd& delta, double theta_z) const {
  return dRz(theta_z) * momentum(delta);
}

Eigen::Vector3d GcmgCluster::stepper_gyro_column(const Eigen::Vector3d& omega_B) const {
  return p_.stepper_inertia * Eigen::Vector3d(omega_B.y(), -omega_B.x(), 0.0);
}

Eigen::MatrixXd GcmgCluster::full_jacobian(const Eigen::VectorXd& delta, double theta_z,
                                           const Eigen::Vector3d& omega_B) const {
  const Eigen::Vector3d h = momentum(delta);
  Eigen::MatrixXd r(3, p_.count + 1);
  r.leftCols(p_.count) = Rz(theta_z) * jacobian(delta);
  r.col(p_.count) = dRz(theta_z) * h + stepper_gyro_column(omega_B);
  return r;
}

Eigen::Vector3d GcmgCluster::h_cluster_B(const Eigen::VectorXd& delta, double theta_z,
                                         double theta_z_dot) const {
  return Rz(theta_z) * momentum(delta) +
         Eigen::Vector3d(0.0, 0.0, p_.stepper_inertia * theta_z_dot);
}

}  // namespace hil::core
