#include "hil/controller/params.hpp"

#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"
#include "hil/core/inertia.hpp"

#include <cmath>
#include <string>

namespace hil::controller {

using core::num;

const char* steering_name(Steering s) {
  switch (s) {
    case Steering::kMoorePenrose: return "moore_penrose";
    case Steering::kGcmgNullMotion: return "gcmg_null_motion";
    case Steering::kVscmgWeighted: return "vscmg_weighted";
    case Steering::kSingularityRobust: return "singularity_robust";
    case Steering::kSda: return "sda";
  }
  return "?";
}

const char* torque_law_name(TorqueLaw l) {
  switch (l) {
    case TorqueLaw::kPd: return "pd";
    case TorqueLaw::kLyapunov: return "lyapunov";
    case TorqueLaw::kConstant: return "constant";
  }
  return "?";
}

const char* gimbal_loop_name(GimbalLoop g) {
  switch (g) {
    case GimbalLoop::kRate: return "rate";
    case GimbalLoop::kAcceleration: return "acceleration";
  }
  return "?";
}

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
  const std::vector<Steering> laws = {Steering::kMoorePenrose, Steering::kGcmgNullMotion,
                                      Steering::kVscmgWeighted, Steering::kSingularityRobust, Steering::kSda};
  std::vector<std::string> names;
  for (Steering s : laws) names.push_back(steering_name(s));
  const std::string st = c.choice("steering", "gcmg_null_motion", names);
  for (Steering s : laws)
    if (st == steering_name(s)) p.steering = s;

  p.attitude_source = c.choice("attitude_source", "truth", {"truth", "sensors"}) == "sensors"
                          ? AttitudeSource::kSensors
                          : AttitudeSource::kTruth;
  const std::string tl = c.choice("torque_law", "pd", {"pd", "lyapunov", "constant"});
  for (TorqueLaw l : {TorqueLaw::kPd, TorqueLaw::kLyapunov, TorqueLaw::kConstant})
    if (tl == torque_law_name(l)) p.torque_law = l;
  if (p.torque_law == TorqueLaw::kConstant) {
    const Eigen::VectorXd lr = c.vector("constant_torque_Nm", 3, {-1e6, 1e6}, "N m");
    if (lr.size() == 3) p.constant_torque_B = lr;
  }
  p.gimbal_loop = c.choice("gimbal_loop", "rate", {"rate", "acceleration"}) == "acceleration"
                      ? GimbalLoop::kAcceleration
                      : GimbalLoop::kRate;
  if (p.gimbal_loop == GimbalLoop::kAcceleration)
    p.k_delta = c.number("k_delta_per_s", 100.0, {1e-9, 1e6}, "1/s");
  if (c.choice("gimbal_command", "rate", {"rate", "torque"}) == "torque") {
    p.gimbal_command = GimbalCommand::kTorque;
    if (p.gimbal_loop != GimbalLoop::kAcceleration)
      c.fail("gimbal_command", "rate unless gimbal_loop is acceleration (the torques are P2 eq. 57's)",
             "'torque' with gimbal_loop 'rate'");
  }
  if (c.has("reference_steering")) {
    const std::string rs = c.choice("reference_steering", names);
    for (Steering s : laws)
      if (rs == steering_name(s)) p.reference_steering = s;
    p.has_reference = !rs.empty();
    if (p.reference_steering == Steering::kVscmgWeighted)
      c.fail("reference_steering", "a gimbal-only law (moore_penrose, gcmg_null_motion, singularity_robust, sda)",
             "vscmg_weighted");
  }
  // The body's inertia, where the law needs it: the same key the plant reads.
  if (p.torque_law == TorqueLaw::kLyapunov || p.gimbal_loop == GimbalLoop::kAcceleration)
    p.spacecraft_inertia_B = core::loadInertia(root.child("spacecraft"), "inertia_kgm2");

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

  // P2 eq. 61 / 85-87 (singularity_robust, sda).
  const auto av = c.optional_child("avoidance");
  p.avoidance.lambda0 = av.number("lambda0", p.avoidance.lambda0, {0.0, 1e9}, "(N m s)^2");
  p.avoidance.mu = av.number("mu", p.avoidance.mu, {0.0, 1e9}, "1/(N m s)^6");
  p.avoidance.rule = av.choice("rule", "eq61", {"eq61", "eq87"}) == "eq87" ? Avoidance::kSigma
                                                                            : Avoidance::kDeterminant;
  p.avoidance.k_sigma = av.number("k_sigma", p.avoidance.k_sigma, {0.0, 1e6}, "-");
  p.avoidance.h_ref = p.cluster.wheel_momentum();
  p.avoidance.n_ref = n;

  // P1 Table 2 (vscmg_weighted).
  const auto vs = c.optional_child("vscmg");
  auto& v = p.vscmg;
  v.zeta = vs.number("zeta", v.zeta, {0.0, 1e9}, "1/(N m s)^3");
  v.w_rw0 = vs.number("w_rw0", v.w_rw0, {1e-12, 1e15}, "-");
  v.w_cmg = vs.number("w_cmg", v.w_cmg, {1e-12, 1e15}, "-");
  v.rho = vs.number("rho", v.rho, {0.0, 1e6}, "1/s");
  v.g_rw = vs.number("g_rw", v.g_rw, {0.0, 1.0}, "-");
  v.g_cmg = vs.number("g_cmg", v.g_cmg, {0.0, 1.0}, "-");
  v.compensate_omega_x_h = vs.boolean("compensate_omega_x_h", v.compensate_omega_x_h);
  const Eigen::VectorXd od = vs.vector("omega_des_rad_s", Eigen::VectorXd::Constant(n, p.cluster.wheel_speed),
                                       {0.0, 1e6}, "rad/s");
  if (od.size() == n) v.omega_des = od;
  else vs.fail("omega_des_rad_s", std::to_string(n) + " numbers", std::to_string(od.size()));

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

}  // namespace hil::controller
