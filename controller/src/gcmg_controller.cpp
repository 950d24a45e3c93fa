#include "hil/controller/gcmg_controller.hpp"

#include "hil/core/attitude.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <sstream>
#include "hil/core/format.hpp"

#include <stdexcept>
#include <string>

namespace hil::controller {

namespace {

using core::num;
using core::vec;

[[noreturn]] void refuse(const std::string& what) {
  throw std::invalid_argument("GcmgController: " + what);
}

bool usable(const AttitudeTargetData& t) {
  return std::isfinite(t.t_from_s) && t.q_des.allFinite() && t.q_des.norm() > 1e-9;
}

const ControllerParams& checked(const ControllerParams& p) {
  core::validate(p.cluster, "GcmgController");
  const int n = p.cluster.count;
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
  if (!(p.gimbal_rate_max > 0.0) || !std::isfinite(p.gimbal_rate_max))
    refuse("gimbal_rate_max must be > 0 rad/s, got " + num(p.gimbal_rate_max));
  if (!(p.stepper_rate_max >= 0.0) || !std::isfinite(p.stepper_rate_max))
    refuse("stepper_rate_max must be >= 0 rad/s, got " + num(p.stepper_rate_max));
  if (!(p.stepper_angle_min < p.stepper_angle_max) || !std::isfinite(p.stepper_angle_min) ||
      !std::isfinite(p.stepper_angle_max))
    refuse("stepper angle limits must be finite with min < max, got [" + num(p.stepper_angle_min) +
           ", " + num(p.stepper_angle_max) + "] rad");
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) refuse("dt_s must be > 0 s, got " + num(p.dt_s));
  for (std::size_t i = 0; i < p.targets.size(); ++i)
    if (!usable(p.targets[i]))
      refuse("targets[" + std::to_string(i) + "] needs a finite time and a non-zero quaternion, got t " +
             num(p.targets[i].t_from_s) + " s, q " + vec(p.targets[i].q_des));
  return p;
}

}  // namespace

Eigen::Vector4d quat_from_euler321(const Eigen::Vector3d& rpy) {
  const Eigen::Vector4d qx = att::from_axis_angle(Eigen::Vector3d::UnitX(), rpy[0]);
  const Eigen::Vector4d qy = att::from_axis_angle(Eigen::Vector3d::UnitY(), rpy[1]);
  const Eigen::Vector4d qz = att::from_axis_angle(Eigen::Vector3d::UnitZ(), rpy[2]);
  return att::multiply(qz, att::multiply(qy, qx));
}

ControllerParams loadControllerParams(const hil::config::Node& root) {
  ControllerParams p;
  p.cluster = core::loadClusterParams(root);
  const int n = p.cluster.count;
  p.dt_s = root.child("run").number("dt_s", 0.01, {1e-6, 10.0}, "s");
  const auto c = root.child("controller");
  p.kp = c.number("kp", 1.6, {0.0, 1e6}, "N m");
  p.kw = c.number("kw", 3.0, {0.0, 1e6}, "N m s/rad");
  const std::string st = c.choice("steering", "gcmg_null_motion", {"moore_penrose", "gcmg_null_motion"});
  p.steering = st == "moore_penrose" ? Steering::kMoorePenrose : Steering::kGcmgNullMotion;

  const auto nm = c.optional_child("null_motion");
  p.kappa = nm.number("kappa", 1.0, {0.0, 1e6}, "1/s");
  Eigen::VectorXd gamma_def = Eigen::VectorXd::Zero(n + 1);
  gamma_def[n] = 1.0;
  const Eigen::VectorXd gamma = nm.vector("gamma", gamma_def, {0.0, 1.0});
  if (gamma.size() == n + 1) p.gamma = gamma;
  else nm.fail("gamma", std::to_string(n + 1) + " numbers (N gimbals + stepper)", std::to_string(gamma.size()));
  const Eigen::VectorXd gt = nm.vector("gimbal_target_deg", Eigen::VectorXd::Zero(n), {-1e4, 1e4}, "deg");
  if (gt.size() == n) p.gimbal_target = gt * att::kDeg;
  else nm.fail("gimbal_target_deg", std::to_string(n) + " numbers", std::to_string(gt.size()));
  p.stepper_target = nm.number("stepper_target_deg", -90.0, {-1e4, 1e4}, "deg") * att::kDeg;

  p.gimbal_rate_max = c.number("gimbal_rate_max_deg_s", 50.0, {1e-9, 1e5}, "deg/s") * att::kDeg;
  p.stepper_rate_max = c.number("stepper_rate_max_deg_s", 50.0, {0.0, 1e5}, "deg/s") * att::kDeg;
  const std::vector<double> lim =
      c.numbers("stepper_angle_limits_deg", {-180.0, 180.0}, 2, 2, {-1e6, 1e6}, "deg");
  if (lim.size() == 2) {
    if (!(lim[0] < lim[1])) {
      c.fail("stepper_angle_limits_deg", "[min, max] with min < max",
             "[" + num(lim[0]) + ", " + num(lim[1]) + "]");
    } else {
      p.stepper_angle_min = lim[0] * att::kDeg;
      p.stepper_angle_max = lim[1] * att::kDeg;
    }
  }
  if (c.has("targets")) {
    const auto list = c.list("targets", 0, 100000);
    for (const auto& t : list) {
      AttitudeTargetData a;
      a.t_from_s = t.number("t_s", {0.0, 1e9}, "s");
      const bool e = t.has("euler321_deg"), q = t.has("q");
      if (e == q) {
        t.fail("euler321_deg", "exactly one of euler321_deg: [roll, pitch, yaw] or q: [q0, q1, q2, q3]",
               e ? "both" : "neither");
        continue;
      }
      if (e) {
        const Eigen::VectorXd rpy = t.vector("euler321_deg", 3, {-360.0, 360.0}, "deg");
        if (rpy.size() != 3) continue;
        a.q_des = quat_from_euler321(rpy * att::kDeg);
      } else {
        const Eigen::VectorXd qq = t.vector("q", 4, {-1.0, 1.0});
        if (qq.size() != 4) continue;
        if (std::abs(qq.norm() - 1.0) > 1e-6) {
          t.fail("q", "a unit quaternion (norm 1 +- 1e-6)", "norm " + num(qq.norm()));
          continue;
        }
        a.q_des = qq / qq.norm();
      }
      p.targets.push_back(a);
    }
  }
  return p;
}

GcmgController::GcmgController(const ControllerParams& p) : p_(checked(p)), cluster_(p.cluster) {
  for (const auto& t : p_.targets) set_target(t);
}

void GcmgController::set_target(const AttitudeTargetData& t) {
  if (!usable(t)) return;
  AttitudeTargetData a = t;
  a.q_des = att::normalized(t.q_des);
  auto it = std::find_if(targets_.begin(), targets_.end(),
                         [&](const AttitudeTargetData& x) { return x.t_from_s == a.t_from_s; });
  if (it != targets_.end()) {
    *it = a;
    return;
  }
  targets_.insert(std::upper_bound(targets_.begin(), targets_.end(), a,
                                   [](const AttitudeTargetData& x, const AttitudeTargetData& y) {
                                     return x.t_from_s < y.t_from_s;
                                   }),
                  a);
}

const AttitudeTargetData* GcmgController::active_target(double t_s) const {
  // t_s = k dt is computed, so a target at 2.0 s is hit by k = 200 within rounding.
  const double eps = 1e-9 * std::max(1.0, std::abs(t_s));
  const AttitudeTargetData* a = nullptr;
  for (const auto& t : targets_)
    if (t.t_from_s <= t_s + eps) a = &t;
  return a;
}

ActuatorCommandData GcmgController::compute(const PlantStateData& s, ControllerStatusData* status) {
  const int n = cluster_.count();
  ActuatorCommandData cmd;
  cmd.step = s.step;
  cmd.t_s = s.t_s;
  cmd.gimbal_rate_cmd = Eigen::VectorXd::Zero(n);
  cmd.stepper_rate_cmd = 0.0;
  ControllerStatusData st;
  st.step = s.step;
  st.t_s = s.t_s;

  // theta_z_ddot of the previous step (DESIGN errata), from our own commanded rates.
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

  const bool valid = s.gimbal_angle.size() == n && s.gimbal_angle.allFinite() && s.q_BN.allFinite() &&
                     s.q_BN.norm() > 1e-9 && s.omega_B.allFinite() && std::isfinite(s.stepper_angle) &&
                     std::isfinite(s.t_s);
  if (!valid) {
    st.invalid_state = true;
    record(0.0);
    if (status) *status = st;
    return cmd;
  }

  const Eigen::VectorXd& delta = s.gimbal_angle;
  const double theta = s.stepper_angle;
  const Eigen::Vector3d& w = s.omega_B;
  const Eigen::MatrixXd R = cluster_.full_jacobian(delta, theta, w);  // P1 eq. 38
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R);
  const Eigen::VectorXd sv = svd.singularValues();
  st.sigma_min = sv[sv.size() - 1];
  st.manipulability_R = core::manipulability(R);
  st.manipulability_A = core::manipulability(R.leftCols(n));

  const AttitudeTargetData* tgt = active_target(s.t_s);
  if (!tgt) {  // before the first target: everything zero (DESIGN errata)
    record(0.0);
    if (status) *status = st;
    return cmd;
  }

  const Eigen::Vector4d qe = att::error(tgt->q_des, s.q_BN);  // P1 eq. 18
  const Eigen::Vector3d qv = qe.tail<3>();
  const Eigen::Vector3d Tc = p_.kp * qv + p_.kw * w;  // P1 eq. 17, torque the cluster must produce
  st.attitude_error_B = qv;
  st.torque_cmd_B = Tc;

  const Eigen::Vector3d h_cmg = cluster_.momentum_B(delta, theta);
  const Eigen::Vector3d b =
      Tc - Eigen::Vector3d(0, 0, p_.cluster.stepper_inertia * theta_ddot) - w.cross(h_cmg);

  // R# = R^T (R R^T)^-1 (P1 eq. 43). Only when R R^T is numerically singular a tiny
  // damping keeps the rates finite (they are then bounded by eq. 87 below).
  Eigen::Matrix3d RRt = R * R.transpose();
  const double smax = sv[0];
  if (!(st.sigma_min > 1e-6 * smax)) {
    st.damped_inverse = true;
    const double lambda = smax > 0.0 ? 1e-6 * smax * smax : 1e-300;
    RRt += lambda * Eigen::Matrix3d::Identity();
  }
  const Eigen::MatrixXd Rpinv = R.transpose() * RRt.ldlt().solve(Eigen::Matrix3d::Identity());
  Eigen::VectorXd u = Rpinv * b;
  if (p_.steering == Steering::kGcmgNullMotion) {  // P1 eq. 53-54
    Eigen::VectorXd e(n + 1);
    e.head(n) = delta - p_.gimbal_target;
    e[n] = theta - p_.stepper_target;
    const Eigen::MatrixXd P = Rpinv * R - Eigen::MatrixXd::Identity(n + 1, n + 1);
    u += p_.kappa * (P * (p_.gamma.asDiagonal() * e));
  }
  if (!u.allFinite()) {  // cannot happen with a finite state; never send NaN anyway
    st.invalid_state = true;
    record(0.0);
    if (status) *status = st;
    return cmd;
  }

  // P1 eq. 87: one common factor for the gimbal rates keeps the torque direction.
  Eigen::VectorXd gr = u.head(n);
  const double gmax = gr.cwiseAbs().maxCoeff();
  if (gmax > p_.gimbal_rate_max) {
    gr *= p_.gimbal_rate_max / gmax;
    st.gimbal_rate_saturated = true;
  }
  // Stepper: clipped on its own (DESIGN errata), then kept inside its angle limits.
  double sr = u[n];
  if (std::abs(sr) > p_.stepper_rate_max) {
    sr = std::copysign(p_.stepper_rate_max, sr);
    st.stepper_rate_saturated = true;
  }
  const double next = theta + sr * p_.dt_s;
  if (sr > 0.0 && next > p_.stepper_angle_max) {
    sr = std::max(0.0, (p_.stepper_angle_max - theta) / p_.dt_s);
    st.stepper_angle_limited = true;
  } else if (sr < 0.0 && next < p_.stepper_angle_min) {
    sr = std::min(0.0, (p_.stepper_angle_min - theta) / p_.dt_s);
    st.stepper_angle_limited = true;
  }

  cmd.gimbal_rate_cmd = gr;
  cmd.stepper_rate_cmd = sr;
  record(sr);
  if (status) *status = st;
  return cmd;
}

}  // namespace hil::controller
