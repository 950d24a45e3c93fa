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
using config::Opt;
using config::Size;

std::string axis_norm_issue(const Eigen::Vector3d& a) {
  return vec(a) + ", norm " + num(a.norm());
}

}  // namespace

void visit(config::Visitor& v, ClusterParams& p) {
  using config::units::deg;
  v.section("cluster", "the CMG cluster, read by the plant and the controller (the gateway reads count and wheel_speed_rad_s)", [&] {
    v.choice("type", p.type, kClusterTypes,
             "gcmg: SGCMGs on a stepper about body z (P1 section 2.2); vscmg: variable-speed wheels, no stepper "
             "(P1 section 2.1); sgcmg: constant-speed wheels, no stepper");
    v.integer("count", p.count, {kMinCmgs, kMaxCmgs}, "number of CMGs N");
    v.choice("geometry", p.geometry, kGeometries,
             "pyramid: skew angle beta, phi_i = 360 i / N (P1 eq. 30); roof: faces tilted +-beta from z in the "
             "x-z plane; custom: the axes of `gimbals`",
             Opt::shown_as("`pyramid`; `custom` when gimbals is given"));
    v.number("skew_angle_deg", p.skew_angle, {1e-3, 89.999}, deg, "pyramid skew / roof face angle beta (P1 Table 1)");
    v.when(p.geometry == Geometry::kCustom, "geometry", "custom", [&] {
      std::size_t count = static_cast<std::size_t>(p.gimbal_axes_C.cols());
      v.list(
          "gimbals", "the axes of each CMG, cluster frame", Size::named(static_cast<std::size_t>(p.count), "N"),
          count,
          [&](std::size_t k) {
            p.gimbal_axes_C = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(k));
            p.spin_axes0_C = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(k));
          },
          [&](std::size_t i) {
            const auto c = static_cast<Eigen::Index>(i);
            const bool g_in = c < p.gimbal_axes_C.cols(), s_in = c < p.spin_axes0_C.cols();
            Eigen::Vector3d g = g_in ? Eigen::Vector3d(p.gimbal_axes_C.col(c)) : Eigen::Vector3d::UnitZ();
            Eigen::Vector3d s = s_in ? Eigen::Vector3d(p.spin_axes0_C.col(c)) : Eigen::Vector3d::UnitX();
            v.vector("gimbal_axis", g, Size::exactly(3), {-1e3, 1e3}, "-", "gimbal axis g_i, unit", Opt::req());
            v.vector("spin_axis0", s, Size::exactly(3), {-1e3, 1e3}, "-",
                     "spin axis at delta = 0, unit and orthogonal to g_i", Opt::req());
            if (g_in) p.gimbal_axes_C.col(c) = g;
            if (s_in) p.spin_axes0_C.col(c) = s;
          });
    });
    v.number("wheel_inertia_kgm2", p.wheel_inertia, {1e-12, 10.0}, "kg m^2",
             "flywheel spin inertia J_s (P2 I_sw; P1 Table 1 prints 9.5e-5, an erratum)");
    v.number("wheel_speed_rad_s", p.wheel_speed, {1e-6, 1e5}, "rad/s",
             "nominal flywheel spin rate Omega relative to its gimbal (10000 rpm)");
    v.number("stepper_inertia_kgm2", p.stepper_inertia, {0.0, 10.0}, "kg m^2",
             "gcmg: cluster inertia about the stepper axis J_cmg_zz (P1 Table 1)");
    v.number("frame_spin_inertia_kgm2", p.frame_spin_inertia, {0.0, 10.0}, "kg m^2",
             "full_order: gimbal frame about the spin axis I_sg (I_s = J_s + I_sg, P2 eq. 3)");
    v.number("transverse_inertia_kgm2", p.transverse_inertia, {0.0, 10.0}, "kg m^2",
             "full_order: one CMG about its transverse axis I_t (P1 J_t)");
    v.number("gimbal_inertia_kgm2", p.gimbal_inertia, {0.0, 10.0}, "kg m^2",
             "full_order: one CMG about its gimbal axis I_g (P1 J_g)");
  });
}

std::vector<config::Issue> check(const ClusterParams& p) {
  auto out = config::check(visit, p);
  if (p.geometry != Geometry::kCustom) return out;
  const auto n = static_cast<Eigen::Index>(p.count);
  if (p.gimbal_axes_C.cols() != n || p.spin_axes0_C.cols() != n) {
    out.push_back({"", "cluster.gimbals", std::to_string(n) + " gimbal and spin axes (cluster.count)",
                   std::to_string(p.gimbal_axes_C.cols()) + " and " + std::to_string(p.spin_axes0_C.cols())});
    return out;
  }
  // Built in code the axes are used as given: exactly unit and orthogonal.
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d g = p.gimbal_axes_C.col(i), s = p.spin_axes0_C.col(i);
    const std::string at = "cluster.gimbals[" + std::to_string(i) + "].";
    if (!g.allFinite() || std::abs(g.norm() - 1.0) > 1e-9)
      out.push_back({"", at + "gimbal_axis", "a unit vector (norm 1 +- 1e-09)", axis_norm_issue(g)});
    if (!s.allFinite() || std::abs(s.norm() - 1.0) > 1e-9)
      out.push_back({"", at + "spin_axis0", "a unit vector (norm 1 +- 1e-09)", axis_norm_issue(s)});
    else if (std::abs(g.dot(s)) > 1e-9)
      out.push_back({"", at + "spin_axis0", "orthogonal to gimbal_axis (|g . s0| <= 1e-09)", "g . s0 = " + num(g.dot(s))});
  }
  return out;
}

void visit_initial(config::Visitor& v, InitialActuators& a, std::size_t n) {
  using config::units::deg;
  using config::units::deg_s;
  v.section("initial", "the actuators at t = 0, read by the plant and the gateway", [&] {
    v.vector("gimbal_deg", a.gimbal_angle, Size::named(n, "N"), {-1e4, 1e4}, deg,
             "gimbal angles delta at t = 0 (P1 Table 1)", Opt::req());
    v.vector("gimbal_rate_deg_s", a.gimbal_rate, Size::named(n, "N").or_empty(), {-1e5, 1e5}, deg_s,
             "gimbal rates at t = 0; the sim drives start moving at them (P2 Table 2)", Opt::shown_as("at rest"));
    v.number("stepper_deg", a.stepper_angle, {-1e4, 1e4}, deg, "stepper angle theta_z at t = 0 (gcmg only)");
  });
}

InitialActuators loadInitialActuators(const hil::config::Node& root, std::size_t n) {
  InitialActuators a;
  config::read(root, [&](config::Visitor& v) { visit_initial(v, a, n); });
  return a;
}

ClusterParams loadClusterParams(const hil::config::Node& root) {
  ClusterParams p;
  if (root.optional_child("cluster").has("gimbals")) p.geometry = Geometry::kCustom;  // unless geometry says otherwise
  config::read(root, visit, p);
  if (p.geometry == Geometry::kCustom && p.gimbal_axes_C.cols() == p.count && p.spin_axes0_C.cols() == p.count) {
    for (Eigen::Index i = 0; i < p.count; ++i) {
      Eigen::Vector3d g = p.gimbal_axes_C.col(i), s = p.spin_axes0_C.col(i);
      const std::string at = "cluster.gimbals[" + std::to_string(i) + "].";
      // Typed to 6 digits in a file: accepted within 1e-6, then made exactly unit/orthogonal.
      // An entry the reader refused already is not checked again.
      const bool fresh = !root.reported(at.substr(0, at.size() - 1));
      bool ok = fresh;
      if (fresh && std::abs(g.norm() - 1.0) > 1e-6) {
        root.fail(at + "gimbal_axis", "a unit vector (norm 1 +- 1e-6)", axis_norm_issue(g));
        ok = false;
      }
      if (fresh && std::abs(s.norm() - 1.0) > 1e-6) {
        root.fail(at + "spin_axis0", "a unit vector (norm 1 +- 1e-6)", axis_norm_issue(s));
        ok = false;
      }
      if (ok && std::abs(g.dot(s)) > 1e-6) {
        root.fail(at + "spin_axis0", "orthogonal to gimbal_axis (|g . s0| <= 1e-6)", "g . s0 = " + num(g.dot(s)));
        ok = false;
      }
      if (!ok) {  // keep the params constructible; the document carries the refusal
        g = Eigen::Vector3d::UnitZ();
        s = Eigen::Vector3d::UnitX();
      }
      g.normalize();
      s = (s - g.dot(s) * g).normalized();
      p.gimbal_axes_C.col(i) = g;
      p.spin_axes0_C.col(i) = s;
    }
  }
  config::record(root, check(p));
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
  config::refuse("GcmgCluster", check(p_));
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
