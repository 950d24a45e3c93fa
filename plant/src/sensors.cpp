#include "hil/plant/sensors.hpp"

#include "hil/core/attitude.hpp"

#include <stdexcept>

namespace hil::plant {

SensorModel::SensorModel(const SensorParams& p) : p_(p), rng_(p.seed) {}

void SensorModel::measure(PlantStateData& s) {
  if (!drawn_ || s.step != step_) {
    // Fixed order of draws (attitude x, y, z, then gyro x, y, z): reproducible by seed.
    for (int i = 0; i < 3; ++i) n_att_[i] = p_.attitude_noise_rad * unit_(rng_);
    for (int i = 0; i < 3; ++i) n_gyro_[i] = p_.gyro_noise_rad_s * unit_(rng_);
    drawn_ = true;
    step_ = s.step;
  }
  s.measured = true;
  const double a = n_att_.norm();
  s.q_BN_meas = a > 0.0 ? att::normalized(att::multiply(s.q_BN, att::from_axis_angle(n_att_ / a, a)))
                        : s.q_BN;
  s.omega_B_meas = s.omega_B + p_.gyro_bias_rad_s + n_gyro_;
}

SensedPlant::SensedPlant(std::unique_ptr<Plant> inner)
    : inner_(std::move(inner)),
      sensors_(inner_ ? inner_->params().sensors : SensorParams{}) {
  if (!inner_) throw std::invalid_argument("SensedPlant: no plant to measure");
  refresh();
}

void SensedPlant::refresh() {
  state_ = inner_->state();
  sensors_.measure(state_);
}

void SensedPlant::advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
                          const Eigen::VectorXd& wheel_speed) {
  inner_->advance(gimbal_rate, stepper_rate, dt, wheel_speed);
  refresh();
}

void SensedPlant::sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) {
  inner_->sync_actuators(gimbal_angle, stepper_angle);
  refresh();
}

void SensedPlant::resume_at(std::uint64_t k, const ActuatorStateData& a) {
  inner_->resume_at(k, a);
  refresh();
}

bool SensedPlant::step(const ActuatorStateData& a, std::string* why) {
  const bool ok = inner_->step(a, why);
  if (ok) refresh();
  return ok;
}

}  // namespace hil::plant
