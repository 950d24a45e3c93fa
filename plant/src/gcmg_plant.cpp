#include "hil/plant/gcmg_plant.hpp"

#include "hil/core/attitude.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include "hil/core/format.hpp"

#include <stdexcept>

namespace hil::plant {

namespace {

using core::num;
using core::vec;

[[noreturn]] void refuse(const std::string& what) {
  throw std::invalid_argument("GcmgPlant: " + what);
}

// Validates everything before any member is built, so every refusal names a field.
const PlantParams& checked(const PlantParams& p) {
  core::validate(p.cluster, "GcmgPlant");
  const Eigen::Matrix3d& J = p.inertia_B;
  if (!J.allFinite()) refuse("inertia_B must be finite, got " + vec(J));
  const double scale = J.cwiseAbs().maxCoeff();
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(scale, 1e-300))
    refuse("inertia_B must be symmetric, got " + vec(J) + " (row-major)");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J);
  const Eigen::Vector3d m = es.eigenvalues();  // ascending
  if (!(m[0] > 0.0))
    refuse("inertia_B must be positive definite, principal moments " + vec(m) + " kg m^2");
  // A rigid body's principal moments obey the triangle inequality.
  if (m[2] > (m[0] + m[1]) * (1.0 + 1e-9))
    refuse("inertia_B principal moments " + vec(m) +
           " kg m^2 violate the triangle inequality J3 <= J1 + J2");
  const int n = p.cluster.count;
  if (p.gimbal_angle0.size() != n)
    refuse("gimbal_angle0 needs " + std::to_string(n) + " entries (cluster.count), got " +
           std::to_string(p.gimbal_angle0.size()));
  if (!p.gimbal_angle0.allFinite()) refuse("gimbal_angle0 must be finite, got " + vec(p.gimbal_angle0));
  if (!std::isfinite(p.stepper_angle0)) refuse("stepper_angle0 must be finite, got " + num(p.stepper_angle0));
  if (!p.q0_BN.allFinite() || std::abs(p.q0_BN.norm() - 1.0) > 1e-6)
    refuse("q0_BN must be a unit quaternion, got " + vec(p.q0_BN) + " (norm " + num(p.q0_BN.norm()) + ")");
  if (!p.omega0_B.allFinite()) refuse("omega0_B must be finite, got " + vec(p.omega0_B));
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) refuse("dt_s must be > 0 s, got " + num(p.dt_s));
  if (p.substeps < 1 || p.substeps > 100000)
    refuse("substeps must be in [1, 100000], got " + std::to_string(p.substeps));
  if (!std::isfinite(p.duration_s)) refuse("duration_s must be finite, got " + num(p.duration_s));
  return p;
}

}  // namespace

PlantParams loadPlantParams(const hil::config::Node& root) {
  PlantParams p;
  p.cluster = core::loadClusterParams(root);
  const auto run = root.child("run");
  p.dt_s = run.number("dt_s", 0.01, {1e-6, 10.0}, "s");
  p.duration_s = run.number("duration_s", 20.0, {0.0, 1e9}, "s");

  const auto sc = root.child("spacecraft");
  const std::vector<double> j = sc.numbers("inertia_kgm2", {1.0, 1.0, 1.0}, 3, 9, {-1e9, 1e9}, "kg m^2");
  if (j.size() == 3) {
    p.inertia_B = Eigen::Vector3d(j[0], j[1], j[2]).asDiagonal();
  } else if (j.size() == 9) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.inertia_B(r, c) = j[3 * r + c];
  } else {
    sc.fail("inertia_kgm2", "3 (diagonal) or 9 (row-major) numbers", std::to_string(j.size()) + " numbers");
  }
  const Eigen::VectorXd q0 = sc.vector("q0", Eigen::Vector4d(1, 0, 0, 0), {-1.0, 1.0});
  if (q0.size() == 4) {
    if (std::abs(q0.norm() - 1.0) > 1e-6)
      sc.fail("q0", "a unit quaternion (norm 1 +- 1e-6)", "norm " + num(q0.norm()));
    else
      p.q0_BN = q0 / q0.norm();
  }
  const Eigen::VectorXd w0 = sc.vector("omega0_deg_s", Eigen::Vector3d::Zero(), {-1e4, 1e4}, "deg/s");
  if (w0.size() == 3) p.omega0_B = w0 * att::kDeg;

  const auto ini = root.child("initial");
  const int n = p.cluster.count;
  const Eigen::VectorXd g0 = ini.vector("gimbal_deg", static_cast<std::size_t>(n), {-1e4, 1e4}, "deg");
  if (g0.size() == n) p.gimbal_angle0 = g0 * att::kDeg;
  p.stepper_angle0 = ini.number("stepper_deg", 0.0, {-1e4, 1e4}, "deg") * att::kDeg;

  const auto pl = root.optional_child("plant");
  const std::string integ = pl.choice("integrator", "rk4", {"rk4", "euler_exp"});
  p.integrator = integ == "euler_exp" ? Integrator::kEulerExp : Integrator::kRk4;
  p.substeps = static_cast<int>(pl.integer("substeps", 1, {1, 100000}));
  return p;
}

GcmgPlant::GcmgPlant(const PlantParams& p) : p_(checked(p)), cluster_(p.cluster) {
  J_inv_ = p_.inertia_B.inverse();
  x_.q = att::normalized(p_.q0_BN);
  x_.w = p_.omega0_B;
  x_.d = p_.gimbal_angle0;
  x_.th = p_.stepper_angle0;
  gimbal_rate_ = Eigen::VectorXd::Zero(cluster_.count());
  stepper_rate_ = 0.0;
  if (p_.duration_s > 0.0) k_final_ = static_cast<std::uint64_t>(std::llround(p_.duration_s / p_.dt_s));
  refresh();
}

Eigen::Vector3d GcmgPlant::body_momentum() const {
  return p_.inertia_B * x_.w + cluster_.h_cluster_B(x_.d, x_.th, stepper_rate_);
}

Eigen::Vector3d GcmgPlant::inertial_momentum() const {
  return att::body_to_inertial(x_.q) * body_momentum();
}

GcmgPlant::X GcmgPlant::deriv(const X& x, const Eigen::VectorXd& d_dot, double th_dot) const {
  const Eigen::Vector3d h = cluster_.momentum(x.d);
  const Eigen::Matrix3d rz = core::Rz(x.th);
  const Eigen::Vector3d H = p_.inertia_B * x.w + rz * h +
                            Eigen::Vector3d(0, 0, p_.cluster.stepper_inertia * th_dot);
  // P1 eq. 35 with theta_z_ddot = 0 inside the interval (the jump is the impulse).
  const Eigen::Vector3d hdot = rz * (cluster_.jacobian(x.d) * d_dot) + core::dRz(x.th) * h * th_dot;
  X f;
  f.q = att::derivative(x.q, x.w);
  f.w = J_inv_ * (-x.w.cross(H) - hdot);
  f.d = d_dot;
  f.th = th_dot;
  return f;
}

void GcmgPlant::advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt) {
  const int n = cluster_.count();
  if (gimbal_rate.size() != n || !gimbal_rate.allFinite() || !std::isfinite(stepper_rate) ||
      !(dt > 0.0) || !std::isfinite(dt))
    return;
  // Stepper rate jump: impulsive momentum exchange with the body (DESIGN errata).
  x_.w -= J_inv_ * Eigen::Vector3d(0, 0, p_.cluster.stepper_inertia * (stepper_rate - stepper_rate_));
  stepper_rate_ = stepper_rate;
  gimbal_rate_ = gimbal_rate;

  const int m = p_.substeps;
  const double h = dt / m;
  for (int i = 0; i < m; ++i) {
    if (p_.integrator == Integrator::kRk4) {
      const auto add = [](const X& a, const X& b, double s) {
        X r;
        r.q = a.q + s * b.q;
        r.w = a.w + s * b.w;
        r.d = a.d + s * b.d;
        r.th = a.th + s * b.th;
        return r;
      };
      const X k1 = deriv(x_, gimbal_rate, stepper_rate);
      const X k2 = deriv(add(x_, k1, 0.5 * h), gimbal_rate, stepper_rate);
      const X k3 = deriv(add(x_, k2, 0.5 * h), gimbal_rate, stepper_rate);
      const X k4 = deriv(add(x_, k3, h), gimbal_rate, stepper_rate);
      x_.q += h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
      x_.w += h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
      x_.d += h * gimbal_rate;  // held rates: exact
      x_.th += h * stepper_rate;
    } else {
      // P1: explicit Euler on omega and angles, then eq. 86 with the UPDATED omega.
      const X f = deriv(x_, gimbal_rate, stepper_rate);
      x_.w += h * f.w;
      x_.d += h * gimbal_rate;
      x_.th += h * stepper_rate;
      x_.q = att::propagate_exp(x_.q, x_.w, h);
    }
    x_.q = att::normalized(x_.q);
  }
  refresh();
}

void GcmgPlant::sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) {
  if (gimbal_angle.size() != cluster_.count() || !gimbal_angle.allFinite() ||
      !std::isfinite(stepper_angle))
    return;
  x_.d = gimbal_angle;
  x_.th = stepper_angle;
  refresh();
}

bool GcmgPlant::step(const ActuatorStateData& a, std::string* why) {
  const auto fail = [why](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  const int n = cluster_.count();
  if (a.step != k_)
    return fail("actuator state is for step " + std::to_string(a.step) + ", plant is at step " +
                std::to_string(k_));
  if (a.gimbal_rate.size() != n)
    return fail("gimbal_rate has " + std::to_string(a.gimbal_rate.size()) + " entries, expected " +
                std::to_string(n));
  if (a.gimbal_angle.size() != n)
    return fail("gimbal_angle has " + std::to_string(a.gimbal_angle.size()) + " entries, expected " +
                std::to_string(n));
  if (!a.gimbal_rate.allFinite()) return fail("gimbal_rate not finite: " + vec(a.gimbal_rate));
  if (!a.gimbal_angle.allFinite()) return fail("gimbal_angle not finite: " + vec(a.gimbal_angle));
  if (!std::isfinite(a.stepper_rate)) return fail("stepper_rate not finite: " + num(a.stepper_rate));
  if (!std::isfinite(a.stepper_angle)) return fail("stepper_angle not finite: " + num(a.stepper_angle));
  advance(a.gimbal_rate, a.stepper_rate, p_.dt_s);
  x_.d = a.gimbal_angle;
  x_.th = a.stepper_angle;
  ++k_;
  refresh();
  return true;
}

void GcmgPlant::refresh() {
  state_.step = k_;
  state_.t_s = static_cast<double>(k_) * p_.dt_s;
  state_.q_BN = x_.q;
  state_.omega_B = x_.w;
  state_.gimbal_angle = x_.d;
  state_.gimbal_rate = gimbal_rate_;
  state_.stepper_angle = x_.th;
  state_.stepper_rate = stepper_rate_;
  state_.h_cluster_B = cluster_.h_cluster_B(x_.d, x_.th, stepper_rate_);
  state_.wheel_speed = Eigen::VectorXd::Constant(cluster_.count(), p_.cluster.wheel_speed);
  state_.final_sample = k_final_ > 0 && k_ >= k_final_;
}

}  // namespace hil::plant
