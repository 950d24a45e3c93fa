// General CMG plant in momentum form: rigid spacecraft + N CMGs (any axes), variable-
// or constant-speed wheels, optional cluster stepper, optional gimbal-frame inertias.
// Serves cluster.type vscmg and sgcmg, and gcmg with plant.fidelity full_order.
//
// State: attitude q and the total angular momentum in body axes H_B (P2 eq. 30).
// The actuator positions y = (delta, theta_z, Omega) are inputs: over each interval
// delta and theta_z move at the held measured rates and the wheels go linearly from
// their speed at the start to the achieved speed at the end (constant Omega_dot).
// All vectors in the body frame B; s_i, t_i = g_i x s_i, g_i rotated by Rz(theta_z):
//   H_B = (J + I_cmg) omega + (J_zz e_z + I_cmg e_z) theta_z_dot
//         + sum_i (I_g delta_dot_i g_i + J_s Omega_i s_i)                (P1 eq. 32-33; P2 eq. 16)
//   I_cmg = sum_i (I_s s_i s_i^T + I_t t_i t_i^T + I_g g_i g_i^T)   (full_order; 0 when reduced)
//   dH_B/dt = H_B x omega + C_BN(q) g_e_N                              (P2 eq. 30, g_e: disturbance)
//   q_dot = 1/2 q (x) [0, omega]                                        (P1 eq. 16)
//   omega = (J + I_cmg)^-1 (H_B - ...)                                  (P2 eq. 33)
// With no external torque the inertial momentum C_NB H_B is constant by construction of
// the equations; a rate or speed that changes between intervals changes omega, not H
// (the impulse of docs/design.md#erratum-stepper-impulse, for the stepper, the gimbal frames and the wheels).
// Measured positions overwrite the integrated ones at the end of each step with H_B
// kept, so quantised stepper angles cannot create momentum either.
//
// Inputs, and why: the plant takes the gimbal rates (and hence accelerations, as rate
// changes at the step boundaries) and the wheel speeds that the actuator MEASURED, not
// gimbal torques as P2 eq. 31 does. On the bench the gimbal drives are rate servos
// whose torque is set by their own loop and is not measured; the gateway reports
// angles, mean rates and wheel speeds. Driving the full-order model kinematically keeps
// every term of P2 eq. 30-35 (the gimbal-frame momentum I_g (g^T omega + delta_dot)
// of P2 eq. 11 and the variable inertia of P2 eq. 33); the torque the drives had to
// supply (P2 eq. 31/57) follows from the motion and is not needed to close the loop.
//
// plant.gimbal_input torque (full_order, constant-speed wheels): the gimbals are driven by
// their motor torques g_g instead, and their motion is a state (P2 eq. 30-35):
//   h_ga,i     = I_g (g_i . omega_C + delta_dot_i)                         (P2 eq. 11, 32)
//   dh_ga,i/dt = g_g,i - (t_i . omega_C) [(I_t - I_s)(s_i . omega_C) - h_w] (P2 eq. 31, t = -a_t)
//   omega      = (J + I_s S S^T + I_t T T^T)^-1 (H - h_w S 1 - G h_ga - stepper terms)  (P2 eq. 33)
// The stepper stays kinematic (its measured rate and angle), the wheels at constant speed.
// No DDS, no I/O; never throws after construction.
#pragma once

#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"
#include "hil/plant/plant.hpp"

#include <Eigen/Core>

#include <string>

namespace hil::plant {

class ClusterPlant final : public Plant {
 public:
  /// Throws config::ConfigError (an std::invalid_argument) with check()'s issues.
  explicit ClusterPlant(const PlantParams& p);

  const PlantParams& params() const override { return p_; }
  const core::GcmgCluster& cluster() const override { return cluster_; }
  const PlantStateData& state() const override { return state_; }

  /// Held gimbal rates, stepper rate (ignored without a stepper), wheels linear to
  /// wheel_speed (vscmg; empty or ignored otherwise). paper_replication: the wheels
  /// first restart from Omega_des without reaction on the body (P1, not conserving).
  void advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
               const Eigen::VectorXd& wheel_speed = Eigen::VectorXd()) override;
  /// Overwrites delta and theta_z keeping H_B (omega adjusts).
  void sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) override;
  void resume_at(std::uint64_t k, const ActuatorStateData& a) override;
  bool step(const ActuatorStateData& a, std::string* why = nullptr) override;
  /// gimbal_input torque: integrates over dt with these gimbal torques (N m) and the stepper
  /// rate held. Ignored (no change) in rate mode, for inputs of the wrong size, non-finite
  /// inputs or dt <= 0. advance() is ignored in torque mode.
  void advance_torque(const Eigen::VectorXd& gimbal_torque, double stepper_rate, double dt);
  /// Gimbal-axis angular momenta h_ga (torque mode; rate mode: I_g (g . omega_C + delta_dot)), N m s.
  Eigen::VectorXd gimbal_axis_momentum() const;
  Eigen::Vector3d inertial_momentum() const override;

  /// Total angular momentum in the body frame H_B, N m s.
  const Eigen::Vector3d& body_momentum() const { return H_; }
  /// Wheel speeds Omega_i at the current step, rad/s.
  const Eigen::VectorXd& wheel_speed() const { return y_.Om; }

 private:
  // Actuator configuration and its (held) rates at one instant of an interval.
  struct Config {
    Eigen::VectorXd d, d_dot, Om;
    double th = 0.0, th_dot = 0.0;
  };
  Eigen::Vector3d omega_of(const Eigen::Vector3d& H, const Config& c) const;
  // Body-frame spin, torque and gimbal axes of configuration c.
  struct Axes {
    Eigen::Matrix3Xd S, T, G;
  };
  Axes axes_of(const Config& c) const;
  // Torque mode: omega (and delta_dot into c->d_dot) from H and h_ga (P2 eq. 32-33), a = axes_of(*c).
  Eigen::Vector3d omega_torque(const Eigen::Vector3d& H, const Eigen::VectorXd& hg, const Axes& a, Config* c) const;
  Eigen::Vector3d relative_momentum(const Config& c, Eigen::Matrix3d* I_cmg) const;
  void refresh();

  PlantParams p_;
  core::GcmgCluster cluster_;
  bool stepper_ = false;     // gcmg: the cluster turns about z
  bool variable_ = false;    // vscmg: the wheels follow the actuator
  bool full_ = false;        // full_order: CMG inertias
  bool torque_ = false;      // gimbal_input torque: h_ga is a state
  Eigen::VectorXd hg_;       // torque mode: gimbal-axis momenta h_ga (P2 eq. 11)
  Eigen::Vector4d q_;
  Eigen::Vector3d H_;        // total momentum, body frame
  Config y_;                 // positions now, rates held over the last interval
  Eigen::VectorXd Om_dot_;   // wheel acceleration over the last interval
  Eigen::Vector3d w_;        // body rate now (from H_ and y_)
  std::uint64_t k_ = 0;
  std::uint64_t k_final_ = 0;
  PlantStateData state_;
};

}  // namespace hil::plant
