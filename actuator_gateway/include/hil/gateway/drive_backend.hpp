// Drive backends: what the gateway talks to below the safety logic.
//
// The gateway validates commands, runs the watchdog and decides the rate setpoints;
// a backend only realises setpoints and reports what the drives did. `sim` models
// the drives in software; a field-bus backend would send the setpoints and read the
// drives' registers in cycle().
#pragma once

#include "hil/gateway/params.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace hil::gateway {

/// What the drives report after one cycle.
struct DriveReadout {
  Eigen::VectorXd gimbal_angle;  ///< measured gimbal angles at the end of the cycle, rad
  Eigen::VectorXd gimbal_rate;   ///< mean achieved gimbal rates over the cycle, rad/s
  double stepper_angle = 0.0;    ///< stepper angle at the end of the cycle (whole microsteps), rad
  double stepper_rate = 0.0;     ///< (angle_end - angle_start) / dt, rad/s
  std::int64_t stepper_microsteps = 0;  ///< absolute stepper position, microsteps
  bool stepper_limited = false;  ///< a soft limit stopped the stepper during the cycle
  Eigen::VectorXd wheel_speed;   ///< flywheel speeds, rad/s
  bool error = false;            ///< the backend could not complete the cycle
};

/// Minimal driver interface. Implementations never throw after construction.
class DriveBackend {
 public:
  virtual ~DriveBackend() = default;
  /// Rate setpoints for the next cycle: gimbal rates (size N) and stepper rate, rad/s.
  /// A stepper rate of 0 holds the stepper where it is.
  virtual void write_rates(const Eigen::VectorXd& gimbal_rate, double stepper_rate) = 0;
  /// Run one cycle of dt seconds (sim: integrate the drive models; field bus:
  /// exchange one frame) and latch the readout. dt <= 0 or non-finite: nothing moves.
  virtual void cycle(double dt) = 0;
  /// Readout latched by the last cycle() (or the initial position before any cycle).
  virtual const DriveReadout& read() const = 0;
};

/// Software drive models.
///
/// Gimbal: rate servo with acceleration limit. Within a cycle the achieved rate moves
/// towards the setpoint at accel_max and then holds it, so the angle is integrated
/// exactly (angle += mean rate * dt). The measured angle is quantised to the encoder
/// resolution when encoder_counts_per_rev > 0; the true angle keeps full precision.
///
/// Stepper: the setpoint becomes pulses. Whole microsteps are counted and the
/// fractional remainder is carried, so the position tracks the integral of the
/// commanded rate within half a microstep. A soft limit stops it exactly on the
/// limit microstep (the remainder beyond it is dropped, so it does not wind up).
class SimDriveBackend final : public DriveBackend {
 public:
  /// Expects params that passed checkGatewayParams (Gateway guarantees it).
  explicit SimDriveBackend(const GatewayParams& p);

  void write_rates(const Eigen::VectorXd& gimbal_rate, double stepper_rate) override;
  void cycle(double dt) override;
  const DriveReadout& read() const override { return out_; }

  /// True gimbal angles (not quantised), rad. For tests and diagnostics.
  const Eigen::VectorXd& gimbal_angle_true() const { return angle_; }
  /// Fractional microsteps commanded but not yet emitted, in [-0.5, 0.5].
  double stepper_carry() const { return carry_; }
  /// Soft limits as microstep positions.
  std::int64_t stepper_min_microsteps() const { return ms_min_; }
  std::int64_t stepper_max_microsteps() const { return ms_max_; }

 private:
  double measure(double angle) const;

  GatewayParams p_;
  double microstep_ = 0.0;        // rad per microstep
  double encoder_quantum_ = 0.0;  // rad per count, 0 = ideal
  std::int64_t ms_min_ = 0, ms_max_ = 0;

  Eigen::VectorXd rate_cmd_;  // gimbal setpoints, rad/s
  Eigen::VectorXd rate_;      // achieved gimbal rates at the end of the last cycle, rad/s
  Eigen::VectorXd angle_;     // true gimbal angles, rad
  double stepper_cmd_ = 0.0;  // rad/s
  std::int64_t ms_ = 0;       // stepper position, microsteps
  double carry_ = 0.0;        // microsteps
  DriveReadout out_;
};

}  // namespace hil::gateway
