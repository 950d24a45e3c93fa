// Sensor models with a fixed seed: an attitude sensor (small random rotation of the
// true attitude) and a rate gyro (true rate + constant bias + white noise), one draw per
// plant step. SensedPlant wraps any Plant and fills PlantStateData's measured fields;
// the truth fields stay untouched, so a controller chooses what it uses.
// No DDS, no I/O; deterministic: the same seed and the same steps give the same readings.
#pragma once

#include "hil/plant/plant.hpp"

#include <Eigen/Core>

#include <memory>
#include <random>
#include <string>

namespace hil::plant {

/// Draws the readings of one step.
class SensorModel {
 public:
  explicit SensorModel(const SensorParams& p);
  /// Fills s.measured, s.q_BN_meas = q (x) exp(n_att / 2), s.omega_B_meas = omega + b + n_gyro,
  /// n ~ N(0, sigma^2 I3) per axis. A new draw when s.step differs from the last call's.
  void measure(PlantStateData& s);

 private:
  SensorParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  bool drawn_ = false;
  std::uint64_t step_ = 0;
  Eigen::Vector3d n_att_ = Eigen::Vector3d::Zero(), n_gyro_ = Eigen::Vector3d::Zero();
};

/// Any plant with sensors on its published state.
class SensedPlant final : public Plant {
 public:
  /// Throws std::invalid_argument if `inner` is null.
  explicit SensedPlant(std::unique_ptr<Plant> inner);

  const PlantParams& params() const override { return inner_->params(); }
  const core::GcmgCluster& cluster() const override { return inner_->cluster(); }
  const PlantStateData& state() const override { return state_; }
  void advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
               const Eigen::VectorXd& wheel_speed = Eigen::VectorXd()) override;
  void sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) override;
  void resume_at(std::uint64_t k, const ActuatorStateData& a) override;
  bool step(const ActuatorStateData& a, std::string* why = nullptr) override;
  Eigen::Vector3d inertial_momentum() const override { return inner_->inertial_momentum(); }
  const Plant& inner() const { return *inner_; }

 private:
  void refresh();
  std::unique_ptr<Plant> inner_;
  SensorModel sensors_;
  PlantStateData state_;
};

}  // namespace hil::plant
