#include "hil/gateway/drive_models.hpp"

#include <algorithm>
#include <cmath>

namespace hil::gateway {

namespace {

// Whole microsteps to emit from an accumulated fraction, rounding half towards zero.
std::int64_t whole_microsteps(double c) {
  return static_cast<std::int64_t>(c >= 0.0 ? std::ceil(c - 0.5) : std::floor(c + 0.5));
}

}  // namespace

double RateServo::step(double cmd, double dt) {
  if (bw_ > 0.0) {
    const double lag = 1.0 - std::exp(-2.0 * detail::kPi * bw_ * dt);
    const double max_change = a_max_ * dt;  // inf for an ideal servo
    const double change = std::clamp((cmd - rate_) * lag, -max_change, max_change);
    const double end = rate_ + change;
    const double mean = 0.5 * (rate_ + end);
    rate_ = end;
    return mean;
  }
  const double diff = cmd - rate_;
  const double t_reach = std::abs(diff) / a_max_;  // 0 for a_max = inf (ideal)
  double mean;
  // The slack lets a ramp of exactly k * a_max * dt end on the setpoint despite rounding.
  if (t_reach <= dt * (1.0 + 1e-9)) {
    // Ramp for t_reach at the mean of the two rates, then hold the setpoint.
    const double t_r = std::min(t_reach, dt);
    mean = (0.5 * (rate_ + cmd) * t_r + cmd * (dt - t_r)) / dt;
    rate_ = cmd;
  } else {
    const double end = rate_ + std::copysign(a_max_ * dt, diff);
    mean = 0.5 * (rate_ + end);
    rate_ = end;
  }
  return mean;
}

StepperModel::StepperModel(const StepperParams& p, double angle0)
    : p_(p), microstep_(p.microstep_angle()), ms_min_(p.microsteps_min()), ms_max_(p.microsteps_max()) {
  // The hardware sits on a whole microstep: the nearest one inside the soft limits.
  const double m0 = (angle0 - p.home_offset) / microstep_;
  pulses_ = std::clamp(static_cast<std::int64_t>(std::llround(m0)), ms_min_, ms_max_);
  position_ = pulses_;
}

bool StepperModel::step(double rate, double dt) {
  double advance;  // microsteps asked for over this cycle
  if (p_.pulse_ramp > 0.0) {
    const double f_cmd = rate / microstep_;
    const double f_end = f_ + std::clamp(f_cmd - f_, -p_.pulse_ramp * dt, p_.pulse_ramp * dt);
    advance = 0.5 * (f_ + f_end) * dt;
    f_ = f_end;
  } else {
    // Kept as rate * dt / microstep: the P1 result is pinned to this arithmetic.
    advance = rate * dt / microstep_;
    f_ = rate / microstep_;
  }
  bool limited = false;
  if (advance != 0.0) {
    carry_ += advance;
    const std::int64_t n = whole_microsteps(carry_);
    carry_ -= static_cast<double>(n);
    const std::int64_t wanted = pulses_ + n;
    const std::int64_t target = std::clamp(wanted, ms_min_, ms_max_);
    // Stop exactly on the limit; whatever the command asks beyond it (whole
    // microsteps or the remainder) is dropped, not carried, so it cannot wind up.
    if (wanted != target || (target == ms_max_ && carry_ > 0.0) || (target == ms_min_ && carry_ < 0.0)) {
      carry_ = 0.0;
      f_ = 0.0;
      limited = true;
    }
    const std::int64_t sent = target - pulses_;
    std::int64_t moved = sent;
    if (lose_every_ > 0) {
      for (std::int64_t i = 0; i < std::abs(sent); ++i)
        if (++since_lost_ % lose_every_ == 0) moved -= sent > 0 ? 1 : -1;
    }
    pulses_ = target;
    position_ += moved;
  }
  return limited;
}

}  // namespace hil::gateway
