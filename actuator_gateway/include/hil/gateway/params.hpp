// Actuator gateway parameters, datasheet style: default, unit, meaning.
//
// SI units and radians inside; the YAML keys that carry degrees say so
// (rate_max_deg_s) and loadGatewayParams converts them. "Drive units" are what a
// drive's registers hold (rpm, counts/s, 0.1 deg/s, ...) on the MOTOR side of its
// gearbox; the mapping (drive_map.hpp) converts them to the CMG's SI values.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "hil/run/run_config.hpp"

namespace hil::config {
class Node;
}

namespace hil::gateway {

namespace detail {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace detail

/// Unit of a drive's velocity registers (motor side).
enum class VelocityUnit {
  kRadS,     ///< "rad_s"
  kDegS,     ///< "deg_s"
  kRpm,      ///< "rpm"
  kCountsS,  ///< "counts_s": encoder counts per second (needs encoder_counts_per_rev > 0)
};

/// How one drive is mounted and what its registers mean (gimbal or wheel drive).
struct DriveMapParams {
  /// -1 = the drive's own index, 1. Which CMG (0-based) this drive moves (yaml: cmg, 1-based).
  int cmg = -1;
  /// +1, 1. Motor direction relative to the CMG's positive direction (P1 eq. 30 signs).
  int sign = 1;
  /// 0 deg, rad. CMG angle when the drive's position register reads 0 counts.
  double zero_offset = 0.0;
  /// 1, motor revs per CMG rev. Gearbox between motor (drive units) and gimbal/wheel.
  double gear_ratio = 1.0;
  /// 0, counts per MOTOR rev. Encoder resolution; 0 = ideal (sim only, no quantisation).
  std::int64_t encoder_counts_per_rev = 0;
  /// rad_s. Unit of the target-velocity register.
  VelocityUnit command_unit = VelocityUnit::kRadS;
  /// 0, command_unit per LSB. Register resolution; 0 = continuous (sim only).
  double command_lsb = 0.0;
  /// rad_s. Unit of the actual-velocity register.
  VelocityUnit feedback_unit = VelocityUnit::kRadS;
  /// 0, feedback_unit per LSB; 0 = continuous (sim only).
  double feedback_lsb = 0.0;
  /// 1, 1. Modbus unit id (slave address) of this drive (modbus backend only).
  int unit_id = 1;
};

/// How the gimbal drives are commanded (yaml: gateway.gimbal.mode).
enum class GimbalMode {
  kRate,    ///< "rate" (default): rate servos execute gimbal_rate_cmd
  kTorque,  ///< "torque": torque amplifiers execute gimbal_torque_cmd; the plant holds the gimbal dynamics
};

/// One SGCMG gimbal drive: a rate servo, or a torque amplifier in torque mode
/// (yaml: gateway.gimbal, per drive gateway.gimbal_drives[i]).
struct GimbalDriveParams {
  /// 60 deg/s, rad/s. Largest gimbal rate the drive accepts (|cmd| above it is over limit).
  /// Rate mode only: in torque mode the rates of a command are for monitoring.
  double rate_max = 60.0 * detail::kDeg;
  /// 1 N m. Torque mode: largest gimbal-axis torque the drive accepts (|cmd| above it is
  /// over limit); its amplifier never applies more.
  double torque_max = 1.0;
  /// 1e5 deg/s^2, rad/s^2. Largest rate change of the servo. +inf = ideal (rate steps at
  /// once); only from code, the YAML reader takes finite numbers (use a large one).
  double accel_max = 1.0e5 * detail::kDeg;
  /// 0 Hz. Velocity-loop bandwidth of the servo (first-order lag after the accel limit);
  /// 0 = infinite (the rate follows the accel-limited ramp exactly).
  double bandwidth_hz = 0.0;
  /// 1 deg. SAFE when a moving drive's encoder shows no change although the setpoints
  /// integrate to more than this since its last change (frozen encoder); 0 = off.
  /// Rate mode only (torque mode has no rate setpoints to integrate).
  double freeze_check = 1.0 * detail::kDeg;
  DriveMapParams map;  ///< mounting and register scaling
  /// 0, counts/rev of the CMG. Legacy alias of map.encoder_counts_per_rev with gear 1
  /// (yaml: gateway.gimbal.encoder_counts_per_rev); the loader stores it in map.
  std::int64_t encoder_counts_per_rev = 0;
};

/// The stepper that rotates the whole cluster about body z (yaml: gateway.stepper).
struct StepperParams {
  /// 1.8 deg, rad. Full-step angle of the motor.
  double step_angle = 1.8 * detail::kDeg;
  /// 256, 1. Microsteps per full step; the position is counted in whole microsteps.
  std::int64_t microsteps = 256;
  /// 1, motor revs per cluster rev. Gearbox between stepper motor and cluster.
  double gear_ratio = 1.0;
  /// 60 deg/s, rad/s. Largest stepper rate (pulse rate * microstep angle) accepted.
  double rate_max = 60.0 * detail::kDeg;
  /// 0 Hz (microsteps/s); 0 = no limit beyond rate_max. Pulse generator limit; rate_max
  /// must not ask for more.
  double pulse_rate_max = 0.0;
  /// 0 Hz/s (microsteps/s^2); 0 = none (the pulse rate steps, P1's impulsive stepper).
  /// Ramp of the pulse rate, so the motor does not stall when the rate changes.
  double pulse_ramp = 0.0;
  /// -180 deg, rad. Lower soft limit of the reported angle; the stepper stops exactly there.
  double angle_min = -180.0 * detail::kDeg;
  /// +180 deg, rad. Upper soft limit of the reported angle; the stepper stops exactly there.
  double angle_max = 180.0 * detail::kDeg;
  /// 0 deg, rad. Angle at microstep 0: angle = microsteps * microstep_angle + home_offset.
  double home_offset = 0.0;
  /// 16 microsteps; 0 = off. SAFE when the position feedback and the pulses sent differ
  /// by more than this (lost steps).
  std::int64_t slip_limit = 16;
  /// +1. Direction of the position register relative to the cluster angle (modbus only).
  int sign = 1;
  /// 0 pulses/s per LSB; 0 = continuous. Resolution of the pulse-rate register (modbus).
  double command_lsb = 0.0;
  /// 5, 1. Modbus unit id of the stepper drive (modbus backend only).
  int unit_id = 5;

  /// step_angle / (microsteps * gear_ratio), rad at the cluster.
  double microstep_angle() const {
    return step_angle / (static_cast<double>(microsteps) * gear_ratio);
  }
  /// Soft limits as whole microstep positions: the innermost microsteps within
  /// [angle_min, angle_max] (a limit on a microstep, to rounding, is that microstep).
  std::int64_t microsteps_min() const;
  std::int64_t microsteps_max() const;
};

/// Flywheel drives (yaml: gateway.wheels). GCMG: fixed at the nominal speed; VSCMG:
/// the command's wheel_speed_cmd is executed.
struct WheelParams {
  /// false. true: wheel_speed_cmd (size N) drives the wheels (VSCMG); false: commands are
  /// checked but the wheels hold cluster.wheel_speed_rad_s (GCMG).
  bool commanded = false;
  /// 1200 rad/s. Largest wheel speed accepted (|cmd| above it is over limit).
  double speed_max = 1200.0;
  /// 100 rad/s^2. Largest wheel speed change.
  double accel_max = 100.0;
  /// Mounting and scaling of every wheel drive (unit id of wheel i = map.unit_id + i).
  DriveMapParams map{-1, 1, 0.0, 1.0, 0, VelocityUnit::kRpm, 0.0, VelocityUnit::kRpm, 0.0, 11};
};

/// What to do with a command whose rate exceeds a drive limit (yaml: gateway.over_limit).
enum class OverLimitPolicy {
  kReject,  ///< "reject" (default): refuse the whole command, count kOverLimit
  kClamp,   ///< "clamp": clamp each rate to its drive's limit, accept, flag it
};

/// How the gateway leaves SAFE once its cause is gone (yaml: gateway.resume).
enum class ResumePolicy {
  kHoldoff,  ///< "holdoff" (default): after valid commands for resume_holdoff_s
  kRearm,    ///< "rearm": only on an EmergencyStop release (engaged = false)
};

/// One CiA 402 object as Modbus holding registers.
struct RegisterObject {
  int address = -1;    ///< first holding register; -1 = the drive has no such object
  int words = 1;       ///< 1 (16 bit) or 2 (32 bit)
  bool is_signed = true;
};

/// Word order of 32-bit objects.
enum class WordOrder { kHighFirst, kLowFirst };

/// CiA 402 velocity-mode objects as a register layout (yaml: gateway.modbus.layout).
/// Defaults: the object index is the register address (a common CiA 402 over Modbus mapping).
struct RegisterLayout {
  RegisterObject controlword{0x6040, 1, false};      ///< 0x6040 UINT16
  RegisterObject statusword{0x6041, 1, false};       ///< 0x6041 UINT16
  RegisterObject error_code{0x603F, 1, false};       ///< 0x603F UINT16, 0 = no error
  RegisterObject mode{0x6060, 1, true};              ///< 0x6060 modes of operation (3 = profile velocity)
  RegisterObject target_velocity{0x60FF, 2, true};   ///< 0x60FF INT32, drive units / LSB
  RegisterObject actual_position{0x6064, 2, true};   ///< 0x6064 INT32, counts (stepper: microsteps)
  RegisterObject actual_velocity{0x606C, 2, true};   ///< 0x606C INT32, drive units / LSB
  RegisterObject demand_position{0x6062, 2, true};   ///< 0x6062 INT32, stepper pulses sent (slip check)
  RegisterObject limit_min{0x607D, 2, true};         ///< 0x607D sub 1: software position limit min
  RegisterObject limit_max{0x607F, 2, true};         ///< 0x607D sub 2 (here 0x607F): limit max
  WordOrder word_order = WordOrder::kHighFirst;
};

/// The Modbus field bus (yaml: gateway.modbus).
struct ModbusParams {
  /// "tcp". tcp | rtu.
  std::string transport = "tcp";
  /// 127.0.0.1. TCP: address of the drives' Modbus server (a lab sets its bench's).
  std::string host = "127.0.0.1";
  /// 1502. TCP port.
  int port = 1502;
  /// RTU: serial device, baud, parity (N | E | O), data and stop bits.
  std::string device = "/dev/ttyUSB0";
  int baud = 115200;
  std::string parity = "N";
  int data_bits = 8;
  int stop_bits = 1;
  /// 0.05 s. Response timeout of one request; a timeout is a fault, never silent.
  double timeout_s = 0.05;
  RegisterLayout layout;
  /// Lockstep: unit id and address of the emulator's cycle registers (hil-drive-sim):
  /// [dt_us hi, dt_us lo, cycle hi, cycle lo]; writing them steps every emulated drive.
  int sync_unit_id = 247;
  int sync_address = 0x7000;
  /// true. Step the drives through the cycle registers (lockstep); false: the drives
  /// run on their own clock (real hardware, realtime). The loader sets it from run.clock.
  bool lockstep_sync = true;
};

/// Software drive faults for tests (yaml: gateway.sim.faults), at simulated time t_s.
struct SimFaults {
  /// -1 = never. From this time on, gimbal drive `silent_drive` does not answer.
  double silent_from_s = -1.0;
  int silent_drive = 0;
  /// -1 = never. From this time on, the stepper loses one microstep in every `slip_every`.
  double slip_from_s = -1.0;
  int slip_every = 4;
  /// -1 = never. From this time on, the encoder of gimbal drive `frozen_drive` holds its value.
  double freeze_from_s = -1.0;
  int frozen_drive = 0;
  /// -1 = never. At this time gimbal drive `error_drive` latches error code `error_code`
  /// (statusword fault) until a fault reset.
  double error_from_s = -1.0;
  int error_drive = 0;
  int error_code = 0x7500;  ///< CiA 402 0x7500: communication error
};

/// Everything the gateway needs.
struct GatewayParams {
  /// 4, 1. Number of SGCMGs N (yaml: cluster.count, kMinCmgs..kMaxCmgs as for the core).
  int count = 4;
  /// empty = all zero, rad (size N). Gimbal angles at start (yaml: initial.gimbal_deg).
  Eigen::VectorXd gimbal_angle_init;
  /// empty = at rest, rad/s (size N). Gimbal rates at start; the sim drives start
  /// moving at them (yaml: initial.gimbal_rate_deg_s, P2 Table 2).
  Eigen::VectorXd gimbal_rate_init;
  /// 0, rad. Stepper angle at start, rounded to a whole microstep (yaml: initial.stepper_deg).
  double stepper_angle_init = 0.0;
  /// 1047.2 rad/s. Flywheel speed at start, constant for the GCMG (yaml: cluster.wheel_speed_rad_s).
  double wheel_speed_nominal = 1047.2;
  /// rate. How every gimbal drive is commanded (yaml: gateway.gimbal.mode: rate | torque).
  /// torque: sim backend only (CiA 402 cyclic synchronous torque is not implemented); the
  /// sim applies the torques and measures no gimbal motion, the plant integrates it.
  GimbalMode gimbal_mode = GimbalMode::kRate;
  GimbalDriveParams gimbal;  ///< every gimbal drive, unless gimbal_drives says otherwise
  /// empty = N copies of `gimbal` (drive i moves CMG i). Else exactly N drives.
  std::vector<GimbalDriveParams> gimbal_drives;
  StepperParams stepper;
  WheelParams wheels;
  /// 0.1 s. No accepted command for longer than this -> SAFE (yaml: gateway.watchdog_s).
  double watchdog_s = 0.1;
  /// holdoff. How SAFE is left once its cause is gone (yaml: gateway.resume).
  ResumePolicy resume = ResumePolicy::kHoldoff;
  /// 0.2 s. holdoff: valid commands must have been accepted this long (yaml: gateway.resume_holdoff_s).
  double resume_holdoff_s = 0.2;
  /// reject. Over-limit command handling (yaml: gateway.over_limit: reject | clamp).
  OverLimitPolicy over_limit = OverLimitPolicy::kReject;
  /// empty = any. Header.source values accepted (yaml: gateway.allowed_sources).
  std::vector<std::string> allowed_sources;
  /// "sim". Drive backend: sim | modbus (yaml: gateway.backend).
  std::string backend = "sim";
  ModbusParams modbus;
  SimFaults sim_faults;

  /// Gimbal drive i (0 <= i < count): gimbal_drives[i], or `gimbal` moving CMG i.
  GimbalDriveParams drive(int i) const;
};

/// One refused parameter: the YAML key it comes from, what was expected, what was found.
struct ParamProblem {
  std::string key;       ///< e.g. "gateway.stepper.microsteps"
  std::string expected;  ///< e.g. "microsteps >= 1"
  std::string found;     ///< e.g. "0"
  /// "expected EXPECTED, got FOUND (KEY)"
  std::string str() const;
};

/// Every problem of `p` (empty when the gateway can be built from it). Never throws.
std::vector<ParamProblem> checkGatewayParams(const GatewayParams& p);

/// Reads cluster.count, cluster.wheel_speed_rad_s, section `initial` (gimbal_deg,
/// stepper_deg) and section `gateway` (README "Actuator gateway and drives" lists every
/// key); run.clock comes from `run` (lockstep: the modbus backend steps the drives).
/// Problems are recorded on the document (Node::fail); nothing is thrown. Other keys
/// of `cluster` belong to other components and are not read here.
GatewayParams loadGatewayParams(const hil::config::Node& root, const RunConfig& run);

}  // namespace hil::gateway
