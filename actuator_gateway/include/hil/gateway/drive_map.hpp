// Mapping between the controller's SI values (CMG side) and a drive's register
// values (motor side). Plain math, no I/O: the sim backend, the modbus backend and
// hil-drive-sim all use these classes, so every path quantises in the same way.
//
//   motor angle  = sign * gear_ratio * (cmg angle - zero_offset)
//   counts       = round(motor angle / (2 pi) * encoder_counts_per_rev)
//   register     = round(motor rate in command_unit / command_lsb)
//   motor torque = sign * cmg torque / gear_ratio   (an ideal gearbox)
//   torque reg.  = round(1000 * motor torque / rated_torque)   (CiA 402 0x6071, 0x6077)
//
// Register values are int64 here; the Modbus register codec (hil/gateway/modbus/registers.hpp) packs them
// into 16/32-bit words and refuses what does not fit.
#pragma once

#include "hil/gateway/params.hpp"

#include <cstdint>
#include <optional>

namespace hil::gateway {

/// rad/s per one `u` (counts/s needs the encoder resolution).
double rad_s_per_unit(VelocityUnit u, std::int64_t counts_per_rev);
/// "rad_s" | "deg_s" | "rpm" | "counts_s".
const char* to_string(VelocityUnit u);

/// One gimbal or wheel drive.
class DriveMap {
 public:
  explicit DriveMap(const DriveMapParams& p);

  /// CMG rate (rad/s) -> target-velocity register value (nearest LSB). Without an LSB
  /// (command_lsb = 0) there is no register: nullopt. Non-finite in -> nullopt.
  std::optional<std::int64_t> velocity_to_register(double cmg_rate) const;
  /// Target-velocity register -> the CMG rate it commands, rad/s (the drive's view).
  double command_register_to_velocity(std::int64_t reg) const;
  /// Actual-velocity register -> CMG rate, rad/s.
  double feedback_register_to_velocity(std::int64_t reg) const;
  /// CMG rate -> actual-velocity register (what a drive reports; emulator side).
  std::optional<std::int64_t> velocity_to_feedback_register(double cmg_rate) const;
  /// The CMG rate a command really asks for after register quantisation (identity without LSB).
  double quantise_command(double cmg_rate) const;

  /// CMG angle -> encoder counts (nearest count). Needs encoder_counts_per_rev > 0.
  std::int64_t angle_to_counts(double cmg_angle) const;
  /// Encoder counts -> CMG angle, rad.
  double counts_to_angle(std::int64_t counts) const;
  /// The angle the encoder reports for a true angle (identity for an ideal encoder).
  double measure(double cmg_angle) const;
  /// CMG angle of one encoder count, rad (0 = ideal).
  double angle_quantum() const { return quantum_; }

  /// Gimbal torque (N m at the CMG) -> torque register (per mille of the rated torque,
  /// nearest). Without a rated torque, or non-finite in: nullopt.
  std::optional<std::int64_t> torque_to_register(double cmg_torque) const;
  /// Torque register (target or actual) -> gimbal torque at the CMG, N m (0 without a rated torque).
  double register_to_torque(std::int64_t reg) const;
  /// Gimbal torque of one torque-register LSB, N m (0 without a rated torque).
  double torque_quantum() const { return torque_scale_ < 0.0 ? -torque_scale_ : torque_scale_; }

  const DriveMapParams& params() const { return p_; }

 private:
  DriveMapParams p_;
  double cmd_scale_ = 0.0;  // rad/s at the CMG per command LSB (sign included)
  double fb_scale_ = 0.0;   // rad/s at the CMG per feedback LSB (sign included)
  double quantum_ = 0.0;    // rad at the CMG per count
  double torque_scale_ = 0.0;  // N m at the CMG per torque LSB (sign included)
};

/// The cluster stepper: cluster angle <-> microsteps, rate <-> pulse rate.
class StepperMap {
 public:
  explicit StepperMap(const StepperParams& p);
  /// Cluster angle of a microstep position.
  double angle(std::int64_t microsteps) const;
  /// Nearest microstep position of a cluster angle.
  std::int64_t microsteps(double angle) const;
  /// Cluster rate (rad/s) -> pulse rate (microsteps/s, sign = direction).
  double pulse_rate(double rate) const { return rate / microstep_; }
  /// Pulse rate -> register value (nearest command_lsb); nullopt without an LSB or non-finite.
  std::optional<std::int64_t> pulse_rate_to_register(double pulses_per_s) const;
  /// Register -> pulse rate the drive executes (microsteps/s, in cluster direction).
  double register_to_pulse_rate(std::int64_t reg) const;
  /// Position register (drive direction) <-> microsteps (cluster direction).
  std::int64_t register_to_microsteps(std::int64_t reg) const { return p_.sign * reg; }
  std::int64_t microsteps_to_register(std::int64_t ms) const { return p_.sign * ms; }
  double microstep_angle() const { return microstep_; }
  const StepperParams& params() const { return p_; }

 private:
  StepperParams p_;
  double microstep_;
};

}  // namespace hil::gateway
