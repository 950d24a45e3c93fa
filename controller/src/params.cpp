#include "hil/controller/params.hpp"

#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"
#include "hil/core/inertia.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hil::controller {

using core::num;

Eigen::Vector4d quat_from_euler321(const Eigen::Vector3d& rpy) {
  const Eigen::Vector4d qx = att::from_axis_angle(Eigen::Vector3d::UnitX(), rpy[0]);
  const Eigen::Vector4d qy = att::from_axis_angle(Eigen::Vector3d::UnitY(), rpy[1]);
  const Eigen::Vector4d qz = att::from_axis_angle(Eigen::Vector3d::UnitZ(), rpy[2]);
  return att::multiply(qz, att::multiply(qy, qx));
}

namespace {

bool needs_inertia(const ControllerParams& p) {
  return p.torque_law == TorqueLaw::kLyapunov || p.gimbal_loop == GimbalLoop::kAcceleration;
}

}  // namespace

void visit(config::Visitor& v, ControllerParams& p) {
  using config::Opt;
  using config::Size;
  using config::units::deg;
  using config::units::deg_s;
  const auto n = static_cast<std::size_t>(std::max(p.cluster.count, 0));
  v.section("controller", "attitude law and steering, read by the controller", [&] {
    v.number("kp", p.kp, {0.0, 1e6}, "N m", "attitude gain K_p per unit q_err_v (P1 Table 1)");
    v.number("kw", p.kw, {0.0, 1e6}, "N m s/rad", "rate gain K_omega (P1 Table 1)");
    v.choice("steering", p.steering, kSteerings,
             "moore_penrose: P1 eq. 42-43; gcmg_null_motion: with null motion, P1 eq. 53; vscmg_weighted: P1 eq. "
             "23-29; singularity_robust: P2 eq. 60-61; sda: P2 eq. 71-72");
    v.choice("attitude_source", p.attitude_source, kAttitudeSources,
             "truth: the plant's true attitude and rate; sensors: its readings (plant.sensors)");
    v.choice("torque_law", p.torque_law, kTorqueLaws,
             "pd: T_c = Kp q_err_v + Kw omega (P1 eq. 17, 42); lyapunov: P2 eq. 47; constant: constant_torque_Nm "
             "from t = 0 (P2 example 1)");
    v.when(p.torque_law == TorqueLaw::kConstant, "torque_law", "constant", [&] {
      v.vector("constant_torque_Nm", p.constant_torque_B, Size::exactly(3), {-1e6, 1e6}, "N m",
               "the requested torque L_r, body frame (P2 Table 2)", Opt::req());
    });
    v.choice("gimbal_loop", p.gimbal_loop, kGimbalLoops,
             "rate: the law's rates are commanded (P1); acceleration: P2 eq. 56 from the measured rates");
    v.when(p.gimbal_loop == GimbalLoop::kAcceleration, "gimbal_loop", "acceleration", [&] {
      v.number("k_delta_per_s", p.k_delta, {1e-9, 1e6}, "1/s", "K_delta of P2 eq. 56 (P2 Table 2: 100, Table 3: 1)");
    });
    v.choice("gimbal_command", p.gimbal_command, kGimbalCommands,
             "rate: gimbal rates (rate servos); torque: P2 eq. 57's gimbal torques (gimbal_loop acceleration)");
    v.choice("reference_steering", p.has_reference, p.reference_steering, kSteerings,
             "a gimbal-only law evaluated beside the commanded one, its error reported (P2 eq. 80); never commanded");
    v.optional_section("null_motion", "null motion (P1 eq. 53)", [&] {
      v.number("kappa", p.kappa, {0.0, 1e6}, "1/s", "null-motion gain kappa (P1 Table 3)");
      v.vector("gamma", p.gamma, Size::named(n + 1, "N+1"), {0.0, 1.0}, "-",
               "selection Gamma, diagonal: N gimbals then the stepper (P1 Table 3)",
               Opt::shown_as("N zeros, then 1 (the stepper only)"));
      v.vector("gimbal_target_deg", p.gimbal_target, Size::named(n, "N"), {-1e4, 1e4}, deg,
               "gimbal angles the null motion steers to, delta_des", Opt::shown_as("N zeros"));
      v.number("stepper_target_deg", p.stepper_target, {-1e4, 1e4}, deg,
               "stepper angle the null motion steers to, theta_z,des (P1 Table 3)");
    });
    v.optional_section("avoidance", "singularity avoidance of singularity_robust and sda (P2 eq. 61, 85-87)", [&] {
      auto& a = p.avoidance;
      v.number("lambda0", a.lambda0, {0.0, 1e9}, "(N m s)^2", "alpha_0 (P2 Table 3: 0.1; Table 2: 0.5)");
      v.number("mu", a.mu, {0.0, 1e9}, "1/(N m s)^6", "exponent scale of eq. 61");
      v.choice("rule", a.rule, kAvoidanceRules,
               "eq61: alpha = lambda0 exp(-mu det(J J^T)); eq87: alpha = lambda0 exp(-k_sigma sigma33^2)");
      v.number("k_sigma", a.k_sigma, {0.0, 1e6}, "-", "k_sigma of eq. 87 (P2 example 2, case 2: 10)");
    });
    v.optional_section("vscmg", "the weighted pseudo-inverse of vscmg_weighted (P1 Table 2)", [&] {
      auto& w = p.vscmg;
      v.number("zeta", w.zeta, {0.0, 1e9}, "1/(N m s)^3", "zeta of eq. 23: W_RW = W_RW0 exp(-zeta m)");
      v.number("w_rw0", w.w_rw0, {1e-12, 1e15}, "-", "W_RW0, the wheels' weight far from singularities");
      v.number("w_cmg", w.w_cmg, {1e-12, 1e15}, "-", "W_CMG, the gimbals' weight");
      v.number("rho", w.rho, {0.0, 1e6}, "1/s", "null-motion gain rho of eq. 26");
      v.number("g_rw", w.g_rw, {0.0, 1.0}, "-", "G_RW of eq. 27: 1 follows Omega_des, 0 ignores it");
      v.number("g_cmg", w.g_cmg, {0.0, 1.0}, "-", "G_CMG of eq. 27: 1 follows delta_des, 0 ignores it");
      v.vector("omega_des_rad_s", w.omega_des, Size::named(n, "N").or_empty(), {0.0, 1e6}, "rad/s",
               "wheel speeds the null motion steers to, Omega_des", Opt::shown_as("cluster.wheel_speed_rad_s each"));
      v.boolean("compensate_omega_x_h", w.compensate_omega_x_h,
                "b = T_c - omega x h (the body follows the PD law exactly); false: b = T_c, P1 eq. 11 and 19 as "
                "printed");
    });
    v.number("gimbal_rate_max_deg_s", p.gimbal_rate_max, {1e-9, 1e5}, deg_s,
             "delta_dot_th: above it all gimbal rates are scaled by one factor (P1 eq. 87)");
    v.number("stepper_rate_max_deg_s", p.stepper_rate_max, {0.0, 1e5}, deg_s, "theta_z_dot_sat (P1 Table 1)");
    v.interval("stepper_angle_limits_deg", p.stepper_angle_min, p.stepper_angle_max, {-1e6, 1e6}, deg,
               "stepper angle limits theta_z (P1 Table 1)");
    v.list<AttitudeTargetData>(
        "targets", p.targets, Size::between(0, config::kMaxEntries),
        "attitude targets, any order; the last with t_s <= t holds; none: the commands stay zero",
        [&](AttitudeTargetData& t) {
          v.number("t_s", t.t_from_s, {0.0, 1e9}, "s", "time from which the target holds", Opt::req());
          v.one_of("the target attitude", [&] {
            v.vector_into("euler321_deg", Size::exactly(3), {-360.0, 360.0}, deg, "[roll, pitch, yaw], 3-2-1",
                          [&](const Eigen::VectorXd& rpy) { t.q_des = quat_from_euler321(rpy); });
            v.vector("q", t.q_des, Size::exactly(4), {-1.0, 1.0}, "-", "q_BN, scalar first", Opt::unit_vector(1e-6));
          });
        });
  });
  // The body's inertia, where the law needs it: the plant's key.
  if (needs_inertia(p))
    v.section("spacecraft", "the spacecraft body", [&] { core::visit_spacecraft_inertia(v, p.spacecraft_inertia_B); });
}

std::vector<config::Issue> check(const ControllerParams& p) {
  auto out = core::check(p.cluster);
  const auto mine = config::check(visit, p);
  out.insert(out.end(), mine.begin(), mine.end());
  const auto fail = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back(config::Issue{"", key, expected, found});
  };
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) fail("run.dt_s", "a control step > 0 s", num(p.dt_s));
  if (p.gimbal_command == GimbalCommand::kTorque && p.gimbal_loop != GimbalLoop::kAcceleration)
    fail("controller.gimbal_command", "rate unless gimbal_loop is acceleration (the torques are P2 eq. 57's)",
         std::string("'torque' with gimbal_loop '") + gimbal_loop_name(p.gimbal_loop) + "'");
  if (p.has_reference && p.reference_steering == Steering::kVscmgWeighted)
    fail("controller.reference_steering",
         "a gimbal-only law (moore_penrose, gcmg_null_motion, singularity_robust, sda)", "vscmg_weighted");
  if (p.steering == Steering::kVscmgWeighted) {
    // P1's VSCMG law is a rate law on P1 eq. 17: the P2 options would be silently ignored.
    const std::string why = " with steering vscmg_weighted (P1's rate law)";
    if (p.torque_law != TorqueLaw::kPd) fail("controller.torque_law", "pd" + why, torque_law_name(p.torque_law));
    if (p.gimbal_loop != GimbalLoop::kRate) fail("controller.gimbal_loop", "rate" + why, gimbal_loop_name(p.gimbal_loop));
    if (p.gimbal_command != GimbalCommand::kRate)
      fail("controller.gimbal_command", "rate" + why, gimbal_command_name(p.gimbal_command));
    if (p.has_reference)
      fail("controller.reference_steering", "none" + why, steering_name(p.reference_steering));
  }
  const auto& a = p.avoidance;
  if (a.rule == Avoidance::kSigma && (!(a.h_ref > 0.0) || !std::isfinite(a.h_ref) || a.n_ref < 1))
    fail("controller.avoidance.rule", "eq87 with h_ref > 0 N m s and n_ref >= 1 (set from the cluster)",
         "h_ref " + num(a.h_ref) + ", n_ref " + std::to_string(a.n_ref));
  if (needs_inertia(p))
    if (auto i = core::inertia_issue(p.spacecraft_inertia_B, "spacecraft.inertia_kgm2")) out.push_back(*i);
  return out;
}

ControllerParams loadControllerParams(const hil::config::Node& root, const RunConfig& run) {
  ControllerParams p;
  p.cluster = core::loadClusterParams(root);
  p.dt_s = run.dt_s;
  // Defaults sized by the cluster: the null motion selects the stepper only, steers the
  // gimbals to zero and the wheels to their nominal speed.
  const int n = p.cluster.count;
  p.gamma = Eigen::VectorXd::Zero(n + 1);
  p.gamma[n] = 1.0;
  p.gimbal_target = Eigen::VectorXd::Zero(n);
  p.vscmg.omega_des = Eigen::VectorXd::Constant(n, p.cluster.wheel_speed);
  config::read(root, visit, p);
  p.avoidance.h_ref = p.cluster.wheel_momentum();
  p.avoidance.n_ref = n;
  config::record(root, check(p));
  return p;
}

}  // namespace hil::controller
