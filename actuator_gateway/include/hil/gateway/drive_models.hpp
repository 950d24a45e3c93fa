// Software drive dynamics, shared by the sim backend and hil-drive-sim so both
// paths move the drives with the same arithmetic. Plain math, no I/O.
#pragma once

#include "hil/gateway/params.hpp"

#include <cstdint>

namespace hil::gateway {

/// Rate servo of one gimbal or wheel: within a cycle the rate moves towards the
/// setpoint at accel_max and then holds it, so the angle integrates exactly
/// (angle += mean rate * dt). With a bandwidth, the rate follows a first-order lag
/// (exact over the cycle) whose change is still capped at accel_max * dt; the mean is
/// then the trapezoid of the two ends.
class RateServo {
 public:
  RateServo(double accel_max, double bandwidth_hz) : a_max_(accel_max), bw_(bandwidth_hz) {}
  /// Runs one cycle towards `cmd`; returns the mean rate over dt.
  double step(double cmd, double dt);
  double rate() const { return rate_; }
  void set_rate(double r) { rate_ = r; }

 private:
  double a_max_, bw_;
  double rate_ = 0.0;
};

/// Stepper pulse accounting. Whole microsteps are emitted and the fractional
/// remainder carried, so the position tracks the integral of the commanded rate
/// within half a microstep (ties wait: a pulse goes out once the command is more than
/// half a microstep ahead). A soft limit stops it exactly on the limit microstep and
/// drops what the command asks beyond it, so it cannot wind up. Optional pulse ramp.
/// Lost steps (fault injection) make the motor position fall behind the pulses.
class StepperModel {
 public:
  /// Expects checked params; starts on the microstep nearest `angle0`, inside the limits.
  StepperModel(const StepperParams& p, double angle0);
  /// One cycle at `rate` (rad/s at the cluster); returns true if a limit stopped it.
  bool step(double rate, double dt);
  /// Every `every`-th pulse from now on does not move the motor (0 = none lost).
  void lose_steps(int every) { lose_every_ = every; }

  std::int64_t pulses() const { return pulses_; }        ///< microsteps sent (demand)
  std::int64_t position() const { return position_; }    ///< microsteps the motor made
  double carry() const { return carry_; }                 ///< fraction not yet sent, [-0.5, 0.5]
  double pulse_rate() const { return f_; }                ///< current pulse rate with ramp, 1/s
  std::int64_t min() const { return ms_min_; }
  std::int64_t max() const { return ms_max_; }

 private:
  StepperParams p_;
  double microstep_;
  std::int64_t ms_min_, ms_max_;
  std::int64_t pulses_ = 0, position_ = 0;
  double carry_ = 0.0, f_ = 0.0;
  int lose_every_ = 0;
  std::int64_t since_lost_ = 0;
};

}  // namespace hil::gateway
