// GCMG attitude controller and steering core (P1 eq. 17-18, 38-43, 53-54, 87; P2 eq. 60-61, 71-72, 85-87).
//
// No DDS, no I/O.
//   T_c = Kp q_err_v + Kw omega, q_err = q_des* (x) q                  (P1 eq. 17-18)
//   T_c is the torque the cluster must produce; the body receives -T_c (docs/design.md#erratum-torque-sign).
//   b = T_c - J_zz [0, 0, theta_z_ddot] - omega x h_cmg                (P1 eq. 42)
//   u = [delta_dot; theta_z_dot] = steering(R, b), R = [Rz A, D + M] (P1 eq. 38):
//     moore_penrose       R# b                                          (P1 eq. 43)
//     gcmg_null_motion    R# b + kappa (R# R - I) Gamma [delta - delta_des; theta_z - theta_z_des] (P1 eq. 53-54)
//     singularity_robust  R^T (R R^T + alpha I)^-1 b                    (P2 eq. 60)
//     sda                 V S_SDA# U^T b                                (P2 eq. 71-72)
//   theta_z_ddot = the previous step's value of the commanded stepper rate's derivative
//   (docs/design.md#erratum-eq53: the current one is not known before theta_z_dot).
// A cluster without a stepper (cluster.type sgcmg, or vscmg steered at constant speed) uses
// R = Rz A alone, J_zz = 0, the gimbal part of Gamma, and commands no stepper motion.
// Request (controller.torque_law): pd is P1 eq. 42 above; lyapunov is P2 eq. 47 (adds
// (J + I_cmg) omega x omega, so h is the total momentum); constant is P2 example 1's L_r.
// Gimbal loop (controller.gimbal_loop): rate commands u directly; acceleration is P2
// eq. 54-57 (acceleration.hpp): D in place of A, delta_ddot = K_delta (u - delta_dot_meas),
// command delta_dot_meas + dt delta_ddot, gimbal torques of eq. 57 on the status.
// A reference (shadow) law, if configured, is solved on the same R and b and only its
// torque error is reported (P2 eq. 80 checked live).
// Saturation: gimbal rates scaled by one common factor (P1 eq. 87); stepper rate clipped
// on its own; stepper angle limits stop motion that would cross them.
#pragma once

#include "hil/controller/controller.hpp"
#include "hil/controller/params.hpp"
#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace hil::controller {

/// Attitude controller + GCMG steering. One compute() per plant step.
class GcmgController : public Controller {
 public:
  /// Throws std::invalid_argument naming the field and the numbers (steering must not be
  /// vscmg_weighted: that is VscmgController).
  explicit GcmgController(const ControllerParams& p);

  const ControllerParams& params() const { return p_; }
  const core::GcmgCluster& cluster() const { return cluster_; }

  void set_target(const AttitudeTargetData& t) override;

  /// Never throws, never returns NaN: a state of the wrong size or not finite gives zero
  /// rates and status->invalid_state. Calling it again for the same step recomputes that
  /// step (theta_z_ddot history kept).
  ActuatorCommandData compute(const PlantStateData& s, ControllerStatusData* status = nullptr) override;

 private:
  // The steering output u of `law` for R u = b (e: the null-motion error of P1 eq. 54).
  Eigen::VectorXd steer(Steering law, const Eigen::MatrixXd& R, const Eigen::MatrixXd& Rpinv,
                        const Eigen::Vector3d& b, const Eigen::VectorXd& e, SteeringStatus* ss) const;

  ControllerParams p_;
  core::GcmgCluster cluster_;
  TargetSchedule targets_;
  // Commanded stepper rates of steps last_step_, last_step_-1, last_step_-2 (theta_z_ddot).
  bool have_last_ = false;
  std::uint64_t last_step_ = 0;
  double rate_1_ = 0.0, rate_2_ = 0.0, rate_3_ = 0.0;
};

}  // namespace hil::controller
