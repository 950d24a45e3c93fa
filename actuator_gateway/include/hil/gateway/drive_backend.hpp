// Drive backends: what the gateway talks to below the safety logic.
//
// The gateway validates commands, runs the watchdog and decides the setpoints; a
// backend only realises setpoints and reports what the drives did. `sim` models the
// drives in software (drive_models.hpp); `modbus` (modbus_backend.hpp) sends the
// setpoints to real drives (or hil-drive-sim) and reads their registers in cycle().
// Backends never throw after construction: faults go into the readout.
#pragma once

#include "hil/core/types.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/drive_models.hpp"
#include "hil/gateway/params.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hil::gateway {

/// Setpoints of one cycle, per CMG in SI units.
struct DriveSetpoints {
  Eigen::VectorXd gimbal_rate;  ///< rad/s, size N (rate mode; empty in torque mode)
  double stepper_rate = 0.0;    ///< rad/s; 0 holds the stepper where it is
  Eigen::VectorXd wheel_speed;  ///< rad/s, size N; empty = wheels hold their speed
  Eigen::VectorXd gimbal_torque;  ///< N m, size N (torque mode; empty in rate mode)
};

/// What the drives report after one cycle.
struct DriveReadout {
  /// Measured gimbal angles at the end of the cycle, rad (size N; torque mode: empty when
  /// the drives do not measure them, as in sim).
  Eigen::VectorXd gimbal_angle;
  Eigen::VectorXd gimbal_rate;   ///< mean achieved gimbal rates over the cycle, rad/s (sized as gimbal_angle)
  Eigen::VectorXd gimbal_torque; ///< torque mode: gimbal torques applied over the cycle, N m (size N; empty in rate mode)
  double stepper_angle = 0.0;    ///< stepper angle at the end of the cycle (whole microsteps), rad
  double stepper_rate = 0.0;     ///< (angle_end - angle_start) / dt, rad/s
  std::int64_t stepper_microsteps = 0;  ///< absolute stepper position (feedback), microsteps
  std::int64_t stepper_pulses = 0;      ///< microsteps sent to the stepper (demand)
  bool stepper_limited = false;  ///< a soft limit stopped the stepper during the cycle
  Eigen::VectorXd wheel_speed;   ///< flywheel speeds, rad/s
  bool error = false;            ///< the backend could not complete the cycle
  std::uint32_t fault_bits = 0;  ///< FaultBit set of drive faults (kFaultBackend, kFaultDriveError, ...)
  std::string fault;             ///< the first fault of the cycle named, e.g. "gimbal drive 2 (unit 2): timeout"
};

/// Minimal driver interface. Implementations never throw after construction.
class DriveBackend {
 public:
  virtual ~DriveBackend() = default;
  /// Setpoints for the next cycle.
  virtual void write(const DriveSetpoints& s) = 0;
  /// Run one cycle of dt seconds (sim: integrate the drive models; field bus:
  /// exchange one frame) and latch the readout. dt <= 0 or non-finite: nothing moves.
  virtual void cycle(double dt) = 0;
  /// Readout latched by the last cycle() (or the initial position before any cycle).
  virtual const DriveReadout& read() const = 0;
  /// Clear latched drive faults (CiA 402 fault reset) before the gateway resumes.
  virtual void clear_faults() {}

  /// Gimbal and stepper rates; wheels hold their speed.
  void write_rates(const Eigen::VectorXd& gimbal_rate, double stepper_rate) {
    DriveSetpoints s;
    s.gimbal_rate = gimbal_rate;
    s.stepper_rate = stepper_rate;
    write(s);
  }
};

/// Software drive models: rate servos (RateServo) on the gimbals and wheels, the
/// stepper's pulse accounting (StepperModel), encoders through DriveMap::measure.
/// Faults from GatewayParams::sim_faults are injected at their simulated time.
/// Torque mode: each gimbal drive is an ideal torque amplifier (the setpoint, within
/// torque_max, is applied over the whole cycle, no lag, no ripple). The gimbal motion
/// it causes depends on the gimbal inertia and the body rates, which only the plant
/// knows, so the readout has no gimbal angles or rates, and the frozen-encoder fault
/// does not apply; a silent drive and a drive error code do.
class SimDriveBackend final : public DriveBackend {
 public:
  /// Expects params that passed checkGatewayParams (Gateway guarantees it).
  explicit SimDriveBackend(const GatewayParams& p);

  void write(const DriveSetpoints& s) override;
  void cycle(double dt) override;
  const DriveReadout& read() const override { return out_; }
  void clear_faults() override { error_latched_ = 0; }

  /// True gimbal angles per CMG (not quantised), rad. For tests and diagnostics.
  /// Torque mode: the initial angles, never integrated (see above).
  const Eigen::VectorXd& gimbal_angle_true() const { return angle_; }
  /// Fractional microsteps commanded but not yet emitted, in [-0.5, 0.5].
  double stepper_carry() const { return stepper_.carry(); }
  /// Soft limits as microstep positions.
  std::int64_t stepper_min_microsteps() const { return stepper_.min(); }
  std::int64_t stepper_max_microsteps() const { return stepper_.max(); }
  /// Simulated time: the sum of the cycles' dt.
  double time_s() const { return t_; }

 private:
  GatewayParams p_;
  std::vector<GimbalDriveParams> drives_;
  std::vector<DriveMap> maps_;
  std::vector<RateServo> servos_;  // per drive
  std::vector<RateServo> wheels_;  // per CMG
  StepperModel stepper_;
  StepperMap stepper_map_;

  bool torque_ = false;        // gimbal_mode torque
  Eigen::VectorXd rate_cmd_;   // per CMG, rad/s
  Eigen::VectorXd torque_cmd_; // per CMG, N m (torque mode)
  Eigen::VectorXd wheel_cmd_;  // per CMG, rad/s
  double stepper_cmd_ = 0.0;   // rad/s
  Eigen::VectorXd angle_;      // true gimbal angles per CMG, rad
  double t_ = 0.0;
  bool error_done_ = false;  // the injected error happened (once)
  int error_latched_ = 0;    // its code until clear_faults()
  DriveReadout out_;
};

/// The backend named by p.backend ("sim" or "modbus"). Throws std::invalid_argument
/// on a name it does not know, a bus it cannot open (with the reason), or modbus with
/// gimbal_mode torque.
std::unique_ptr<DriveBackend> make_backend(const GatewayParams& p);

}  // namespace hil::gateway
