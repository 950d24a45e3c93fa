// VSCMG attitude controller: weighted pseudo-inverse with null motion (P1 eq. 11-29).
//
// No DDS, no I/O. Four (N) variable-speed CMGs, no stepper:
//   C0 = [s_i J_s],  C1 = [t_i J_s (Omega_i + omega . s_i)],  t_i = g_i x s_i   (P1 eq. 13-14)
//   R = [C0, C1] (3 x 2N), p_dot = [Omega_dot; delta_dot]                        (P1 eq. 19-21)
//   m = sqrt(det(C1 C1^T)), W = diag(W_RW0 exp(-zeta m) 1_N, W_CMG 1_N)         (P1 eq. 23, 25)
//   R# = W R^T (R W R^T)^-1                                                       (P1 eq. 24)
//   p_dot = R# b + rho (R# R - I) G [Omega - Omega_des; delta - delta_des]        (P1 eq. 26-29)
//   b = T_c - omega x h, h = sum J_s Omega_i s_i (as for the GCMG, docs/design.md#erratum-omega-x-h);
//   vscmg.compensate_omega_x_h false: b = T_c as P1 eq. 11/19 print it (P1's pitch/yaw deviations)
// The gimbal rates are saturated by P1 eq. 87; the wheel command is the speed at the end of
// the step, Omega + Omega_dot dt. The transverse/gimbal inertia terms (C2, B of eq. 11) are
// neglected as in P1 eq. 19.
#pragma once

#include "hil/controller/controller.hpp"
#include "hil/controller/params.hpp"
#include "hil/core/cluster.hpp"

#include <Eigen/Core>

namespace hil::controller {

/// C0 (P1 eq. 13) of a cluster at gimbal angles delta, cluster frame, kg m^2 (core::GcmgCluster::C0).
Eigen::Matrix3Xd vscmg_c0(const core::GcmgCluster& c, const Eigen::VectorXd& delta);
/// C1 (P1 eq. 14) at delta, wheel speeds Omega and rate omega (cluster frame), N m s (core::GcmgCluster::C1).
Eigen::Matrix3Xd vscmg_c1(const core::GcmgCluster& c, const Eigen::VectorXd& delta,
                          const Eigen::VectorXd& omega_wheel, const Eigen::Vector3d& omega_C);

class VscmgController : public Controller {
 public:
  /// Throws std::invalid_argument naming the field and the numbers.
  explicit VscmgController(const ControllerParams& p);

  const ControllerParams& params() const { return p_; }
  const core::GcmgCluster& cluster() const { return cluster_; }

  void set_target(const AttitudeTargetData& t) override;
  /// Never throws, never returns NaN: a state of the wrong size (gimbals or wheels) or not
  /// finite gives zero rates, wheel speeds held, and status->invalid_state.
  ActuatorCommandData compute(const PlantStateData& s, ControllerStatusData* status = nullptr) override;

 private:
  ControllerParams p_;
  core::GcmgCluster cluster_;
  TargetSchedule targets_;
};

}  // namespace hil::controller
