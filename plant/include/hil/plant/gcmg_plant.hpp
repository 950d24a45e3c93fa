// GCMG plant core: rigid spacecraft + a pyramid of SGCMGs on a stepper (P1 section 2.2).
//
// Driven by the actuator state the gateway measured (lockstep: one ActuatorStateData
// per step). No DDS, no I/O; loadPlantParams() only reads the configuration tree.
//
// Dynamics (body frame B), with the rates held over each interval:
//   H_B = J omega + Rz(theta_z) h(delta) + J_zz theta_z_dot e_z            (P1 eq. 32-33)
//   J omega_dot = -omega x H_B - (Rz A delta_dot + D theta_z_dot) + C_BN g_e_N
//                                          (P1 eq. 35, theta_z_ddot = 0 inside; g_e: disturbance)
//   q_dot = 1/2 q (x) [0, omega]                                          (P1 eq. 16)
// A change of stepper rate between intervals is an impulse at the start of the interval,
// J delta_omega = -J_zz (theta_z_dot_new - theta_z_dot_old) e_z (docs/design.md#erratum-stepper-impulse), so the
// total momentum is exact across the jump.
#pragma once

#include "hil/config/config.hpp"
#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"
#include "hil/plant/plant.hpp"

#include <Eigen/Core>

#include <string>

namespace hil::plant {

/// Spacecraft with a GCMG cluster, P1's reduced model (cluster.type gcmg, plant.fidelity
/// reduced). Holds the state at step k. The wheels run at the nominal speed; the
/// actuator's wheel speeds are not used.
class GcmgPlant final : public Plant {
 public:
  /// Throws config::ConfigError (an std::invalid_argument) naming the key and the
  /// numbers: check()'s issues, and a cluster type other than gcmg or fidelity
  /// full_order (make_plant picks ClusterPlant for those).
  explicit GcmgPlant(const PlantParams& p);

  const PlantParams& params() const override { return p_; }
  const core::GcmgCluster& cluster() const override { return cluster_; }

  /// State at the current step k (t_s = k dt, computed; h_cluster_B per P1 eq. 32).
  const PlantStateData& state() const override { return state_; }

  /// Integrates body, gimbal angles and theta_z over dt with these rates held constant.
  /// Applies the stepper-rate impulse first. Never throws; ignores inputs of the wrong
  /// size, non-finite inputs or dt <= 0 (step() reports those). wheel_speed is unused.
  void advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
               const Eigen::VectorXd& wheel_speed = Eigen::VectorXd()) override;

  /// Overwrites the actuator positions with measured ones (wrong size/non-finite: ignored).
  void sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) override;
  void resume_at(std::uint64_t k, const ActuatorStateData& a) override;

  /// Lockstep step: a.step must equal state().step, sizes N, all finite. Then
  /// advance(a.gimbal_rate, a.stepper_rate, dt), sync_actuators(a.gimbal_angle,
  /// a.stepper_angle) (measured at the END of the interval, authoritative) and k -> k+1.
  /// On a bad `a`: returns false with the reason in *why, state unchanged.
  bool step(const ActuatorStateData& a, std::string* why = nullptr) override;

  /// Total angular momentum in the inertial frame, C_NB(q) H_B, N m s (invariant tests).
  Eigen::Vector3d inertial_momentum() const override;
  /// Total angular momentum in the body frame H_B, N m s.
  Eigen::Vector3d body_momentum() const;

 private:
  // Integrated state x = (q, omega, delta, theta_z); rates are held inputs.
  struct X {
    Eigen::Vector4d q;
    Eigen::Vector3d w;
    Eigen::VectorXd d;
    double th = 0.0;
  };
  X deriv(const X& x, const Eigen::VectorXd& d_dot, double th_dot) const;
  void refresh();  // recompute derived fields of state_

  PlantParams p_;
  core::GcmgCluster cluster_;
  Eigen::Matrix3d J_inv_;
  bool has_disturbance_ = false;
  X x_;
  Eigen::VectorXd gimbal_rate_;  // held over the last interval
  double stepper_rate_ = 0.0;    // held over the last interval
  std::uint64_t k_ = 0;
  std::uint64_t k_final_ = 0;    // 0: no final sample
  PlantStateData state_;
};

}  // namespace hil::plant
