// GCMG attitude controller and steering core (P1 eq. 17-18, 38-43, 53-54, 87).
//
// No DDS, no I/O; loadControllerParams() only reads the configuration tree.
//   T_c = Kp q_err_v + Kw omega, q_err = q_des* (x) q                  (P1 eq. 17-18)
//   T_c is the torque the cluster must produce; the body receives -T_c (DESIGN sign).
//   u = [delta_dot; theta_z_dot]
//     = R# (T_c - J_zz [0, 0, theta_z_ddot] - omega x h_cmg)
//       + kappa (R# R - I) Gamma [delta - delta_des; theta_z - theta_z_des]  (P1 eq. 53-54)
//   R = [Rz A, D + M] (eq. 38), R# = R^T (R R^T)^-1 (eq. 43), h_cmg = Rz h,
//   theta_z_ddot = the previous step's value of the commanded stepper rate's derivative
//   (DESIGN errata: the current one is not known before theta_z_dot).
// Saturation: gimbal rates scaled by one common factor (P1 eq. 87); stepper rate clipped
// on its own; stepper angle limits stop motion that would cross them.
#pragma once

#include "hil/config/config.hpp"
#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hil::controller {

/// Steering law.
enum class Steering {
  kMoorePenrose,    ///< u = R# b (P1 eq. 42-43)
  kGcmgNullMotion,  ///< u = R# b + kappa (R# R - I) Gamma e (P1 eq. 53)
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
  double gimbal_rate_max = 50.0 * att::kDeg;      ///< delta_dot_th of P1 eq. 87, rad/s
  double stepper_rate_max = 50.0 * att::kDeg;     ///< theta_z_dot_sat, rad/s (P1 Table 1)
  double stepper_angle_min = -180.0 * att::kDeg;  ///< theta_z lower limit, rad (P1 Table 1)
  double stepper_angle_max = 180.0 * att::kDeg;   ///< theta_z upper limit, rad (P1 Table 1)
  std::vector<AttitudeTargetData> targets;        ///< scheduled targets (any order); none: commands stay zero
  double dt_s = 0.01;                             ///< control step, s (for theta_z_ddot)
};

/// Reads run.dt_s, cluster.*, controller.{kp, kw, steering, null_motion.{kappa, gamma,
/// gimbal_target_deg, stepper_target_deg}, gimbal_rate_max_deg_s, stepper_rate_max_deg_s,
/// stepper_angle_limits_deg, targets: [{t_s, euler321_deg: [r, p, y]} | {t_s, q: [4]}]}.
/// Problems are recorded on the document.
ControllerParams loadControllerParams(const hil::config::Node& root);

/// Attitude quaternion of 3-2-1 Euler angles [roll, pitch, yaw], rad: q = qz(yaw) qy(pitch) qx(roll).
Eigen::Vector4d quat_from_euler321(const Eigen::Vector3d& rpy);

/// Attitude controller + GCMG steering. One compute() per plant step.
class GcmgController {
 public:
  /// Throws std::invalid_argument naming the field and the numbers.
  explicit GcmgController(const ControllerParams& p);

  const ControllerParams& params() const { return p_; }
  const core::GcmgCluster& cluster() const { return cluster_; }

  /// Adds an externally commanded target, effective from its t_from_s (a target with the
  /// same t_from_s is replaced). Non-finite or zero quaternions are ignored.
  void set_target(const AttitudeTargetData& t);

  /// The command for state s (copies s.step, s.t_s). Never throws, never returns NaN:
  /// a state of the wrong size or not finite gives zero rates and status->invalid_state.
  /// Calling it again for the same step recomputes that step (theta_z_ddot history kept).
  ActuatorCommandData compute(const PlantStateData& s, ControllerStatusData* status = nullptr);

 private:
  const AttitudeTargetData* active_target(double t_s) const;

  ControllerParams p_;
  core::GcmgCluster cluster_;
  std::vector<AttitudeTargetData> targets_;  // sorted by t_from_s
  // Commanded stepper rates of steps last_step_, last_step_-1, last_step_-2 (theta_z_ddot).
  bool have_last_ = false;
  std::uint64_t last_step_ = 0;
  double rate_1_ = 0.0, rate_2_ = 0.0, rate_3_ = 0.0;
};

}  // namespace hil::controller
