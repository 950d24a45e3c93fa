#include "hil/core/cluster.hpp"
#include "hil/core/format.hpp"

#include "hil/core/types.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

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
  const std::pair<const char*, double> frame[] = {{"frame_spin_inertia", p.frame_spin_inertia},
                                                  {"transverse_inertia", p.transverse_inertia},
                                                  {"gimbal_inertia", p.gimbal_inertia}};
  for (const auto& [name, v] : frame)
    if (!(v >= 0.0) || !std::isfinite(v))
      refuse(where, std::string("cluster ") + name + " must be >= 0 kg m^2, got " + num(v));
  if (p.geometry != Geometry::kCustom) return;
  if (p.gimbal_axes_C.cols() != p.count || p.spin_axes0_C.cols() != p.count)
    refuse(where, "cluster custom geometry needs " + std::to_string(p.count) +
                      " gimbal and spin axes (count), got " + std::to_string(p.gimbal_axes_C.cols()) +
                      " and " + std::to_string(p.spin_axes0_C.cols()));
  for (int i = 0; i < p.count; ++i) {
    const Eigen::Vector3d g = p.gimbal_axes_C.col(i), s = p.spin_axes0_C.col(i);
    const std::string at = "cluster gimbal " + std::to_string(i + 1) + ": ";
    if (!g.allFinite() || std::abs(g.norm() - 1.0) > 1e-9)
      refuse(where, at + "gimbal axis must be a unit vector, got " + vec(g) + " (norm " + num(g.norm()) + ")");
    if (!s.allFinite() || std::abs(s.norm() - 1.0) > 1e-9)
      refuse(where, at + "spin axis at delta = 0 must be a unit vector, got " + vec(s) + " (norm " +
                        num(s.norm()) + ")");
    if (std::abs(g.dot(s)) > 1e-9)
      refuse(where, at + "spin axis must be orthogonal to the gimbal axis, g . s0 = " + num(g.dot(s)));
  }
}

const char* to_string(ClusterType t) {
  switch (t) {
    case ClusterType::kVscmg: return "vscmg";
    case ClusterType::kSgcmg: return "sgcmg";
    case ClusterType::kGcmg: break;
  }
  return "gcmg";
}

ClusterParams loadClusterParams(const hil::config::Node& root) {
  ClusterParams p;
  const hil::config::Node c = root.child("cluster");
  const std::string type = c.choice("type", "gcmg", {"gcmg", "vscmg", "sgcmg"});
  p.type = type == "vscmg" ? ClusterType::kVscmg : type == "sgcmg" ? ClusterType::kSgcmg : ClusterType::kGcmg;
  p.count = static_cast<int>(c.integer("count", 4, {3, static_cast<double>(kMaxCmgs)}));
  const bool given = c.has("gimbals");
  const std::string geom = c.choice("geometry", given ? "custom" : "pyramid", {"pyramid", "roof", "custom"});
  p.geometry = geom == "roof" ? Geometry::kRoof : geom == "custom" ? Geometry::kCustom : Geometry::kPyramid;
  p.skew_angle = c.number("skew_angle_deg", 54.73, {1e-3, 89.999}, "deg") * att::kDeg;
  if (p.geometry == Geometry::kCustom && !given)
    c.fail("gimbals", "a list of {gimbal_axis, spin_axis0} for geometry custom", "missing");
  if (given) {
    if (p.geometry != Geometry::kCustom)
      c.fail("geometry", "custom when gimbals are given", "'" + geom + "'");
    const auto list = c.list("gimbals", static_cast<std::size_t>(p.count), static_cast<std::size_t>(p.count));
    p.gimbal_axes_C = Eigen::Matrix3Xd::Zero(3, p.count);
    p.spin_axes0_C = Eigen::Matrix3Xd::Zero(3, p.count);
    for (std::size_t i = 0; i < list.size() && static_cast<int>(i) < p.count; ++i) {
      const auto& e = list[i];
      Eigen::Vector3d g = e.vector("gimbal_axis", 3, {-1e3, 1e3});
      Eigen::Vector3d s = e.vector("spin_axis0", 3, {-1e3, 1e3});
      // Typed to 6 digits in a file: accepted within 1e-6, then made exactly unit/orthogonal.
      bool ok = true;
      if (std::abs(g.norm() - 1.0) > 1e-6) {
        e.fail("gimbal_axis", "a unit vector (norm 1 +- 1e-6)", vec(g) + ", norm " + num(g.norm()));
        ok = false;
      }
      if (std::abs(s.norm() - 1.0) > 1e-6) {
        e.fail("spin_axis0", "a unit vector (norm 1 +- 1e-6)", vec(s) + ", norm " + num(s.norm()));
        ok = false;
      }
      if (ok && std::abs(g.dot(s)) > 1e-6) {
        e.fail("spin_axis0", "orthogonal to gimbal_axis (|g . s0| <= 1e-6)", "g . s0 = " + num(g.dot(s)));
        ok = false;
      }
      if (!ok) {  // keep the params constructible; the document carries the refusal
        g = Eigen::Vector3d::UnitZ();
        s = Eigen::Vector3d::UnitX();
      }
      g.normalize();
      s = (s - g.dot(s) * g).normalized();
      p.gimbal_axes_C.col(static_cast<Eigen::Index>(i)) = g;
      p.spin_axes0_C.col(static_cast<Eigen::Index>(i)) = s;
    }
  }
  p.wheel_inertia = c.number("wheel_inertia_kgm2", 9.5e-4, {1e-12, 10.0}, "kg m^2");
  p.wheel_speed = c.number("wheel_speed_rad_s", 1047.2, {1e-6, 1e5}, "rad/s");
  p.stepper_inertia = c.number("stepper_inertia_kgm2", 38e-4, {0.0, 10.0}, "kg m^2");
  p.frame_spin_inertia = c.number("frame_spin_inertia_kgm2", 0.0, {0.0, 10.0}, "kg m^2");
  p.transverse_inertia = c.number("transverse_inertia_kgm2", 0.0, {0.0, 10.0}, "kg m^2");
  p.gimbal_inertia = c.number("gimbal_inertia_kgm2", 0.0, {0.0, 10.0}, "kg m^2");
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
    if (p_.geometry == Geometry::kCustom) {
      g_.col(i) = p_.gimbal_axes_C.col(i);
      s0_.col(i) = p_.spin_axes0_C.col(i);
    } else if (p_.geometry == Geometry::kRoof) {
      // Face f = i mod 2 at phi_f = 0 or 180 deg; the CMGs of a face share the gimbal
      // axis and their spin axes at delta = 0 are spread evenly about it.
      const int face = i % 2, on_face = (n + 1 - face) / 2, k = i / 2;
      const double phi = face * kPi, cp = std::cos(phi), sp = std::sin(phi);
      const Eigen::Vector3d g(sb * cp, sb * sp, cb), s(-sp, cp, 0.0);
      const double a = 2.0 * kPi * k / on_face;
      g_.col(i) = g;
      s0_.col(i) = std::cos(a) * s + std::sin(a) * g.cross(s);
    } else {
      const double phi = 2.0 * kPi * i / n;
      const double cp = std::cos(phi), sp = std::sin(phi);
      g_.col(i) = Eigen::Vector3d(sb * cp, sb * sp, cb);
      s0_.col(i) = Eigen::Vector3d(-sp, cp, 0.0);
    }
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

Eigen::Matrix3Xd GcmgCluster::torque_axes(const Eigen::VectorXd& delta) const {
  Eigen::Matrix3Xd t(3, p_.count);
  for (int i = 0; i < p_.count; ++i)
    t.col(i) = std::cos(delta[i]) * t0_.col(i) - std::sin(delta[i]) * s0_.col(i);
  return t;
}

Eigen::Vector3d GcmgCluster::momentum(const Eigen::VectorXd& delta, const Eigen::VectorXd& Omega) const {
  return p_.wheel_inertia * (spin_axes(delta) * Omega);
}

Eigen::Matrix3Xd GcmgCluster::C0(const Eigen::VectorXd& delta, double theta_z) const {
  return p_.wheel_inertia * (Rz(theta_z) * spin_axes(delta));
}

Eigen::Matrix3Xd GcmgCluster::C1(const Eigen::VectorXd& delta, const Eigen::VectorXd& Omega,
                                 const Eigen::Vector3d& omega_B, double theta_z) const {
  const Eigen::Matrix3d rz = Rz(theta_z);
  const Eigen::Matrix3Xd s = rz * spin_axes(delta), t = rz * torque_axes(delta);
  Eigen::Matrix3Xd c(3, p_.count);
  for (int i = 0; i < p_.count; ++i)
    c.col(i) = t.col(i) * (p_.wheel_inertia * (Omega[i] + s.col(i).dot(omega_B)));
  return c;
}

Eigen::Matrix3Xd GcmgCluster::C2(const Eigen::VectorXd& delta, const Eigen::Vector3d& omega_B,
                                 double theta_z) const {
  const Eigen::Matrix3d rz = Rz(theta_z);
  const Eigen::Matrix3Xd s = rz * spin_axes(delta), t = rz * torque_axes(delta);
  Eigen::Matrix3Xd c(3, p_.count);
  for (int i = 0; i < p_.count; ++i) c.col(i) = t.col(i) * (p_.transverse_inertia * s.col(i).dot(omega_B));
  return c;
}

Eigen::Matrix3Xd GcmgCluster::B(double theta_z) const {
  return p_.gimbal_inertia * (Rz(theta_z) * g_);
}

}  // namespace hil::core
