// Controller datasheet and its loader (the scenario's run/cluster/controller sections).
#pragma once

#include "hil/config/config.hpp"
#include "hil/controller/steering.hpp"
#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"

#include <Eigen/Core>

#include <vector>

namespace hil::controller {

/// Steering law (YAML controller.steering).
enum class Steering {
  kMoorePenrose,       ///< moore_penrose:      u = R# b (P1 eq. 42-43)
  kGcmgNullMotion,     ///< gcmg_null_motion:   u = R# b + kappa (R# R - I) Gamma e (P1 eq. 53)
  kVscmgWeighted,      ///< vscmg_weighted:     p_dot = R#w b + rho (R#w R - I) G e (P1 eq. 23-29)
  kSingularityRobust,  ///< singularity_robust: u = R^T (R R^T + alpha I)^-1 b (P2 eq. 60-61)
  kSda,                ///< sda:                u = V S_SDA# U^T b (P2 eq. 71-72)
};

/// YAML name of a steering law.
const char* steering_name(Steering s);

/// What the steering law is asked to produce (YAML controller.torque_law).
enum class TorqueLaw {
  kPd,        ///< pd:        b = T_c - J_zz theta_z_ddot e_z - omega x h, T_c = Kp q_err_v + Kw omega (P1 eq. 17, 42)
  kLyapunov,  ///< lyapunov:  L_r = K omega + k q_err_v + h x omega, h the TOTAL momentum (P2 eq. 47, omega_f = 0)
  kConstant,  ///< constant:  L_r = constant_torque_B from t = 0 (no target needed), no attitude loop (P2 example 1)
};
const char* torque_law_name(TorqueLaw l);

/// Where the attitude and rate the laws use come from (YAML controller.attitude_source).
enum class AttitudeSource {
  kTruth,    ///< truth: PlantState q_BN, omega_B
  kSensors,  ///< sensors: q_BN_meas, omega_B_meas (plant.sensors); a state without readings is unusable
};

/// How the steering output reaches the gimbals (YAML controller.gimbal_loop).
enum class GimbalLoop {
  kRate,          ///< rate: the law's rates are commanded directly (P1)
  /// acceleration: delta_ddot = K_delta (D# L_r - delta_dot) (P2 eq. 56) from the MEASURED
  /// rates, commanded as delta_dot + dt delta_ddot; D of P2 eq. 54 (with the I_t - I_s term);
  /// the gimbal-axis torque of P2 eq. 57 is reported on the status.
  kAcceleration,
};
const char* gimbal_loop_name(GimbalLoop g);

/// What the controller sends to the gimbal drives (YAML controller.gimbal_command).
enum class GimbalCommand {
  kRate,    ///< rate: gimbal rates (rate servos)
  kTorque,  ///< torque: the gimbal-axis torques of P2 eq. 57 (torque-driven gimbals; gimbal_loop acceleration only)
};

/// VSCMG weighted pseudo-inverse datasheet (P1 Table 2).
struct VscmgSteeringParams {
  double zeta = 1e-4;        ///< zeta of eq. 23, 1/(N m s)^3 (W_RW = W_RW0 exp(-zeta m), m of C1)
  double w_rw0 = 6e5;        ///< W_RW0, wheel weight far from singularities, - (P1: 6e5)
  double w_cmg = 10.0;       ///< W_CMG, gimbal weight, - (P1: 10)
  double rho = 1.0;          ///< null-motion gain rho of eq. 26, 1/s (P1: 1)
  double g_rw = 1.0;         ///< G_RW of eq. 27: 1 follows Omega_des, 0 ignores it (P1: 1)
  double g_cmg = 0.0;        ///< G_CMG of eq. 27: 1 follows delta_des, 0 ignores it (P1: 0)
  Eigen::VectorXd omega_des; ///< Omega_des, rad/s (size N; empty: the cluster's wheel_speed)
  /// Request to the steering law: true: b = T_c - omega x h (as P1 eq. 42 for the GCMG; the body
  /// then follows J omega_dot = -Kp q_v - Kw omega exactly); false: b = T_c, P1 eq. 11 and 19 as
  /// printed for the VSCMG (omega x h left to the feedback; P1's pitch/yaw deviations, docs/design.md#erratum-omega-x-h).
  bool compensate_omega_x_h = true;
};

/// Controller datasheet. Defaults are the P1 GCMG case (Tables 1 and 3), no targets.
struct ControllerParams {
  core::ClusterParams cluster;                    ///< cluster geometry and inertias
  double kp = 1.6;                                ///< attitude gain K_p, N m (per unit q_err_v) (P1 Table 1)
  double kw = 3.0;                                ///< rate gain K_omega, N m s/rad (P1 Table 1)
  Steering steering = Steering::kGcmgNullMotion;  ///< steering law
  double kappa = 1.0;                             ///< null-motion gain kappa, 1/s (P1 Table 3)
  Eigen::VectorXd gamma =                         ///< null-motion selection Gamma diagonal, N+1 entries of 0/1 (P1 Table 3)
      (Eigen::VectorXd(5) << 0, 0, 0, 0, 1).finished();
  Eigen::VectorXd gimbal_target = Eigen::VectorXd::Zero(4);  ///< delta_des, rad (size N)
  double stepper_target = -90.0 * att::kDeg;      ///< theta_z,des, rad (P1 Table 3)
  AvoidanceParams avoidance;                      ///< SR/SDA alpha (P2 eq. 61, 85-87); h_ref/n_ref from the cluster
  VscmgSteeringParams vscmg;                      ///< vscmg_weighted only (P1 Table 2)
  double gimbal_rate_max = 50.0 * att::kDeg;      ///< delta_dot_th of P1 eq. 87, rad/s
  double stepper_rate_max = 50.0 * att::kDeg;     ///< theta_z_dot_sat, rad/s (P1 Table 1)
  double stepper_angle_min = -180.0 * att::kDeg;  ///< theta_z lower limit, rad (P1 Table 1)
  double stepper_angle_max = 180.0 * att::kDeg;   ///< theta_z upper limit, rad (P1 Table 1)
  std::vector<AttitudeTargetData> targets;        ///< scheduled targets (any order); none: commands stay zero
  double dt_s = 0.01;                             ///< control step, s (for theta_z_ddot)
  AttitudeSource attitude_source = AttitudeSource::kTruth;  ///< truth or the plant's sensor readings
  TorqueLaw torque_law = TorqueLaw::kPd;          ///< request to the steering law (P1 eq. 42 / P2 eq. 47)
  Eigen::Vector3d constant_torque_B = Eigen::Vector3d::Zero();  ///< torque_law constant: L_r, body frame, N m (P2 Table 2)
  Eigen::Matrix3d spacecraft_inertia_B = Eigen::Matrix3d::Identity();  ///< the controller's model of J, kg m^2 (lyapunov's h, eq. 57's omega_dot)
  GimbalLoop gimbal_loop = GimbalLoop::kRate;     ///< rate (P1) or acceleration steering (P2 eq. 56-57)
  GimbalCommand gimbal_command = GimbalCommand::kRate;  ///< rates, or eq. 57 torques (the rates then for monitoring)
  double k_delta = 100.0;                         ///< K_delta of P2 eq. 56, 1/s (P2 Table 2: 100, Table 3: 1)
  bool has_reference = false;                     ///< reference_steering set: its error is reported beside the law's
  Steering reference_steering = Steering::kSingularityRobust;  ///< shadow law evaluated on the same J and request (P2 eq. 80); never commanded
};

/// Reads run.dt_s, cluster.*, controller.{kp, kw, steering, null_motion.{kappa, gamma,
/// gimbal_target_deg, stepper_target_deg}, avoidance.{lambda0, mu, rule: eq61 | eq87,
/// k_sigma}, vscmg.{zeta, w_rw0, w_cmg, rho, g_rw, g_cmg, omega_des_rad_s,
/// compensate_omega_x_h},
/// gimbal_rate_max_deg_s, stepper_rate_max_deg_s, stepper_angle_limits_deg,
/// targets: [{t_s, euler321_deg: [r, p, y]} | {t_s, q: [4]}], torque_law (pd | lyapunov |
/// constant), constant_torque_Nm, gimbal_loop (rate | acceleration), k_delta_per_s,
/// gimbal_command (rate | torque),
/// reference_steering, attitude_source (truth | sensors)}; spacecraft.inertia_kgm2 when the law needs the body's inertia
/// (lyapunov, acceleration).
/// Problems are recorded on the document.
ControllerParams loadControllerParams(const hil::config::Node& root);

/// Attitude quaternion of 3-2-1 Euler angles [roll, pitch, yaw], rad: q = qz(yaw) qy(pitch) qx(roll).
Eigen::Vector4d quat_from_euler321(const Eigen::Vector3d& rpy);

}  // namespace hil::controller
