// Drive backends: what the gateway talks to below the safety logic.
//
// The gateway validates commands, runs the watchdog and decides the setpoints; a
// backend only realises setpoints and reports what the drives did. The backends live in
// actuator_gateway/backends/NAME and are found by name (backend_registry.hpp): `sim`
// models the drives in software (drive_models.hpp); `modbus` sends the setpoints to
// CiA 402 drives (or hil-drive-sim) through the CiA 402 layer (actuator_gateway/cia402)
// and reads them back in cycle(). Backends never throw after construction: faults go
// into the readout.
#pragma once

#include "hil/core/types.hpp"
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
  /// Per CMG: gimbal_angle(c) was measured in this cycle. false: the drive did not answer
  /// and the value is its last measured one (or, before any, the configured initial
  /// angle). Empty: every angle measured. The position-jump check compares measured values.
  std::vector<bool> gimbal_measured;
  bool stepper_measured = true;  ///< the same for the stepper position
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
  /// The run is over: leave the drives standing (field bus: zero target, shutdown) at
  /// once, before the process winds down, so no drive watchdog trips on a finished run.
  /// Nothing moves afterwards. Best effort, never throws.
  virtual void park() {}
  /// What the backend drives and how, for the gateway's ready line ("" says nothing more
  /// than the backend's name).
  virtual std::string describe() const { return ""; }

  /// Gimbal and stepper rates; wheels hold their speed.
  void write_rates(const Eigen::VectorXd& gimbal_rate, double stepper_rate) {
    DriveSetpoints s;
    s.gimbal_rate = gimbal_rate;
    s.stepper_rate = stepper_rate;
    write(s);
  }
};

}  // namespace hil::gateway
