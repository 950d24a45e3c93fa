#include "hil/gateway/drive_backend.hpp"

#include <algorithm>
#include <cmath>

namespace hil::gateway {

namespace {

// Rate servo over one cycle: accelerate at a_max towards the setpoint, then hold it.
// Returns the mean rate over dt and updates `rate` to the rate at the end of the cycle.
double servo(double& rate, double cmd, double a_max, double dt) {
  const double diff = cmd - rate;
  const double t_reach = std::abs(diff) / a_max;  // 0 for a_max = inf (ideal)
  double mean;
  // The slack lets a ramp of exactly k * a_max * dt end on the setpoint despite rounding.
  if (t_reach <= dt * (1.0 + 1e-9)) {
    // Ramp for t_reach at the mean of the two rates, then hold the setpoint.
    const double t_r = std::min(t_reach, dt);
    mean = (0.5 * (rate + cmd) * t_r + cmd * (dt - t_r)) / dt;
    rate = cmd;
  } else {
    const double end = rate + std::copysign(a_max * dt, diff);
    mean = 0.5 * (rate + end);
    rate = end;
  }
  return mean;
}

// Whole microsteps to emit from an accumulated fraction, rounding half towards zero:
// a pulse is only sent once the command is more than half a microstep ahead.
std::int64_t whole_microsteps(double c) {
  return static_cast<std::int64_t>(c >= 0.0 ? std::ceil(c - 0.5) : std::floor(c + 0.5));
}

}  // namespace

SimDriveBackend::SimDriveBackend(const GatewayParams& p)
    : p_(p),
      microstep_(p.stepper.microstep_angle()),
      encoder_quantum_(p.gimbal.encoder_counts_per_rev > 0
                           ? 2.0 * detail::kPi / static_cast<double>(p.gimbal.encoder_counts_per_rev)
                           : 0.0),
      ms_min_(p.stepper.microsteps_min()),
      ms_max_(p.stepper.microsteps_max()) {
  const Eigen::Index n = p.count;
  rate_cmd_ = Eigen::VectorXd::Zero(n);
  rate_ = Eigen::VectorXd::Zero(n);
  angle_ = p.gimbal_angle_init.size() == n ? p.gimbal_angle_init : Eigen::VectorXd::Zero(n);
  // The hardware sits on a whole microstep: the nearest one inside the soft limits.
  const double m0 = (p.stepper_angle_init - p.stepper.home_offset) / microstep_;
  ms_ = std::clamp(static_cast<std::int64_t>(std::llround(m0)), ms_min_, ms_max_);

  out_.gimbal_angle = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) out_.gimbal_angle(i) = measure(angle_(i));
  out_.gimbal_rate = Eigen::VectorXd::Zero(n);
  out_.stepper_microsteps = ms_;
  out_.stepper_angle = static_cast<double>(ms_) * microstep_ + p.stepper.home_offset;
  out_.wheel_speed = Eigen::VectorXd::Constant(n, p.wheel_speed_nominal);
}

double SimDriveBackend::measure(double angle) const {
  if (encoder_quantum_ <= 0.0) return angle;
  return std::round(angle / encoder_quantum_) * encoder_quantum_;
}

void SimDriveBackend::write_rates(const Eigen::VectorXd& gimbal_rate, double stepper_rate) {
  // Anything malformed stops the drive it is meant for (the gateway never sends it).
  for (Eigen::Index i = 0; i < rate_cmd_.size(); ++i) {
    const double r = i < gimbal_rate.size() ? gimbal_rate(i) : 0.0;
    rate_cmd_(i) = std::isfinite(r) ? std::clamp(r, -p_.gimbal.rate_max, p_.gimbal.rate_max) : 0.0;
  }
  stepper_cmd_ = std::isfinite(stepper_rate) ? std::clamp(stepper_rate, -p_.stepper.rate_max, p_.stepper.rate_max)
                                             : 0.0;
}

void SimDriveBackend::cycle(double dt) {
  out_.stepper_limited = false;
  out_.error = false;
  if (!std::isfinite(dt) || dt <= 0.0) {
    out_.gimbal_rate.setZero();
    out_.stepper_rate = 0.0;
    return;
  }

  for (Eigen::Index i = 0; i < angle_.size(); ++i) {
    const double mean = servo(rate_(i), rate_cmd_(i), p_.gimbal.accel_max, dt);
    angle_(i) += mean * dt;
    out_.gimbal_rate(i) = mean;
    out_.gimbal_angle(i) = measure(angle_(i));
  }

  // Stepper: accumulate the commanded motion in microsteps, emit the whole ones.
  if (stepper_cmd_ != 0.0) {
    carry_ += stepper_cmd_ * dt / microstep_;
    const std::int64_t n = whole_microsteps(carry_);
    carry_ -= static_cast<double>(n);
    const std::int64_t wanted = ms_ + n;
    const std::int64_t target = std::clamp(wanted, ms_min_, ms_max_);
    // Stop exactly on the limit; whatever the command asks beyond it (whole
    // microsteps or the remainder) is dropped, not carried, so it cannot wind up.
    if (wanted != target || (target == ms_max_ && carry_ > 0.0) || (target == ms_min_ && carry_ < 0.0)) {
      carry_ = 0.0;
      out_.stepper_limited = true;
    }
    ms_ = target;
  }
  const double angle_start = out_.stepper_angle;
  out_.stepper_microsteps = ms_;
  out_.stepper_angle = static_cast<double>(ms_) * microstep_ + p_.stepper.home_offset;
  // Exactly what the plant sees: the rate that carries the reported angle from start to end.
  out_.stepper_rate = (out_.stepper_angle - angle_start) / dt;
}

}  // namespace hil::gateway
