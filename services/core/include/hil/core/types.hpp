// Core sample types shared by plant, controller and gateway cores.
//
// These are the in-memory twins of the IDL topics (idl/hil.idl). They carry Eigen
// vectors so the math never touches generated code; services/convert is the one
// place that maps between the two. SI units and radians throughout; quaternions
// scalar-first [q0, q1, q2, q3] (Hamilton), body rates (docs/design.md#conventions).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace hil {

/// Upper bound of the CMG count on the wire (IDL sequences are bounded to this).
constexpr int kMaxCmgs = 16;
/// Fewest CMGs a cluster can have: three torque axes span the body (cluster.count).
constexpr int kMinCmgs = 3;

/// Truth state of the spacecraft and cluster at the start of plant step `step`.
struct PlantStateData {
  std::uint64_t step = 0;          ///< plant step index k (t = k * dt)
  double t_s = 0.0;                ///< simulation time, s
  Eigen::Vector4d q_BN{1, 0, 0, 0};  ///< attitude of body B w.r.t. inertial N, scalar-first
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();      ///< body rate in B, rad/s
  Eigen::Vector3d h_cluster_B = Eigen::Vector3d::Zero();  ///< cluster momentum in B incl. stepper term, N m s
  Eigen::VectorXd gimbal_angle;    ///< gimbal angles delta_i, rad (size N)
  Eigen::VectorXd gimbal_rate;     ///< gimbal rates held over the last interval, rad/s (size N); torque-driven gimbals: the rates at this instant
  double stepper_angle = 0.0;      ///< cluster rotation theta_z about body z, rad
  double stepper_rate = 0.0;       ///< theta_z rate held over the last interval, rad/s
  Eigen::VectorXd wheel_speed;     ///< flywheel spin rates Omega_i, rad/s (size N)
  bool final_sample = false;       ///< last sample of the run: peers finish after answering it
  // Sensor readings (plant.sensors); a controller may use them instead of the truth above.
  bool measured = false;           ///< true when the sensors are on and the two fields below hold readings
  Eigen::Vector4d q_BN_meas{1, 0, 0, 0};  ///< attitude sensor reading, scalar-first
  Eigen::Vector3d omega_B_meas = Eigen::Vector3d::Zero();  ///< gyro reading (rate + bias + noise), rad/s
};

/// Controller output for plant step `step`: SI rates the gateway must realise.
struct ActuatorCommandData {
  std::uint64_t step = 0;          ///< the plant step this command answers
  double t_s = 0.0;                ///< simulation time of that step, s
  Eigen::VectorXd gimbal_rate_cmd; ///< commanded gimbal rates, rad/s (size N)
  double stepper_rate_cmd = 0.0;   ///< commanded theta_z rate, rad/s
  Eigen::VectorXd wheel_speed_cmd; ///< commanded flywheel speeds, rad/s (size N; VSCMG)
  /// Torque-driven gimbals (gateway.gimbal.mode torque): gimbal-axis motor torques, N m
  /// (size N; empty for rate-driven gimbals). gimbal_rate_cmd then holds the rates the
  /// controller expects them to produce, for monitoring only.
  Eigen::VectorXd gimbal_torque_cmd;
  std::string source;              ///< publishing process (Header.source); the gateway may check it
};

/// Bit positions of ActuatorStateData::fault_bits; on the wire as FAULT_* in idl/hil.idl
/// (tests/convert keeps the two equal).
enum FaultBit : std::uint32_t {
  kFaultNone = 0,
  kFaultWatchdog = 1u << 0,        ///< no valid command within the watchdog period
  kFaultCommandRejected = 1u << 1, ///< the last command was rejected (see reject counters)
  kFaultStepperLimit = 1u << 2,    ///< stepper soft angle limit reached
  kFaultGimbalRateLimit = 1u << 3, ///< a gimbal drive is at its rate limit
  kFaultBackend = 1u << 4,         ///< drive backend reported an error
  kFaultEstop = 1u << 5,           ///< emergency stop requested
  kFaultDriveError = 1u << 6,      ///< a drive reports an error (statusword fault, error code)
  kFaultStepperSlip = 1u << 7,     ///< the stepper position disagrees with the pulses sent
  kFaultEncoderFrozen = 1u << 8,   ///< a gimbal encoder stopped changing while the drive moves
  kFaultAwaitRearm = 1u << 9,      ///< SAFE cause cleared; waiting for the hold-off or a re-arm
  kFaultGimbalTorqueLimit = 1u << 10,  ///< torque-driven gimbals: a drive is at its torque limit
  kFaultPositionJump = 1u << 11,   ///< a drive's position jumped while unseen (restart, bus loss); SAFE until an EmergencyStop release
  kFaultArming = 1u << 12,         ///< not a fault: no command accepted yet; the drives hold their initial setpoints (bounded by the arming time)
};
constexpr int kFaultBitCount = 13;

/// The bit's short name (the IDL constant FAULT_X as "x"): "watchdog", "estop", ...
inline const char* fault_bit_name(std::uint32_t bit) {
  static const char* const names[kFaultBitCount] = {
      "watchdog", "command_rejected", "stepper_limit", "gimbal_rate_limit", "backend",         "estop",
      "drive_error", "stepper_slip", "encoder_frozen", "await_rearm",   "gimbal_torque_limit", "position_jump",
      "arming"};
  for (int i = 0; i < kFaultBitCount; ++i)
    if (bit == (1u << i)) return names[i];
  return "?";
}
/// "backend, drive_error": the names of a set of bits, in bit order ("none" when empty).
inline std::string fault_bit_names(std::uint32_t bits) {
  std::string s;
  for (int i = 0; i < kFaultBitCount; ++i)
    if (bits & (1u << i)) s += (s.empty() ? "" : ", ") + std::string(fault_bit_name(1u << i));
  return s.empty() ? "none" : s;
}

/// Why a command was refused before it could reach a drive; REJECT_* in idl/hil.idl.
enum class RejectReason : int {
  kNotFinite = 0,   ///< NaN or infinity in any field
  kWrongSize = 1,   ///< wrong number of gimbal or wheel entries
  kOverLimit = 2,   ///< a rate (torque-driven gimbals: a gimbal torque) above the drive limit
  kStale = 3,       ///< step index older than or equal to the last accepted one
  kUnexpectedSource = 4,  ///< written by a participant that is not the run's controller (or not allowed)
  kOutOfSequence = 5,     ///< a step ahead of the one due (lockstep) or far ahead of the plant's (realtime)
  kCount = 6
};

/// The counter's name (RejectCounts field, config and messages): "not_finite", ...
inline const char* reject_reason_name(RejectReason r) {
  static const char* const names[] = {"not_finite", "wrong_size", "over_limit", "stale", "unexpected_source",
                                      "out_of_sequence"};
  const int i = static_cast<int>(r);
  return i >= 0 && i < static_cast<int>(RejectReason::kCount) ? names[i] : "?";
}

/// What the drives achieved while executing the command for step `step`.
struct ActuatorStateData {
  std::uint64_t step = 0;          ///< the plant step whose command was executed
  double t_s = 0.0;                ///< simulation time at the start of that interval, s
  Eigen::VectorXd gimbal_angle;    ///< measured gimbal angles at the END of the interval, rad
  Eigen::VectorXd gimbal_rate;     ///< mean achieved gimbal rates over the interval, rad/s
  double stepper_angle = 0.0;      ///< quantised stepper angle at the end of the interval, rad
  double stepper_rate = 0.0;       ///< mean achieved stepper rate over the interval, rad/s
  std::int64_t stepper_microsteps = 0;  ///< absolute stepper position in microsteps
  Eigen::VectorXd wheel_speed;     ///< achieved flywheel speeds, rad/s
  /// Torque-driven gimbals: the motor torques applied over the interval, N m (size N;
  /// empty for rate-driven gimbals). The gimbal motion is then the plant's (or the rig's):
  /// gimbal_angle and gimbal_rate are empty when the drives do not measure them (sim).
  Eigen::VectorXd gimbal_torque;
  std::uint32_t fault_bits = 0;    ///< FaultBit set
  bool safe = false;               ///< gateway in SAFE state (drives brought to rest)
  std::uint64_t commands_accepted = 0;
  std::uint64_t rejected[static_cast<int>(RejectReason::kCount)] = {};
  std::string safe_reason;         ///< why SAFE (empty when not), e.g. "watchdog: no command for 0.11 s"
};

/// Steering-law diagnostics for one step (never thrown, always reported).
struct ControllerStatusData {
  std::uint64_t step = 0;
  double t_s = 0.0;
  Eigen::Vector3d torque_cmd_B = Eigen::Vector3d::Zero();  ///< T_c of P1 eq. 17, N m
  Eigen::Vector3d attitude_error_B = Eigen::Vector3d::Zero();  ///< q_err vector part
  double manipulability_R = 0.0;   ///< sqrt(det(R R^T)) of the full Jacobian (P1 eq. 25 on R)
  double manipulability_A = 0.0;   ///< sqrt(det(A A^T)) of the gimbal-only Jacobian
  double sigma_min = 0.0;          ///< smallest singular value of R
  // What the steering law was asked and what the cluster is producing (P2 Fig. 3-4).
  Eigen::Vector3d torque_request_B = Eigen::Vector3d::Zero();   ///< b of P1 eq. 42 / L_r of P2 eq. 47-48: torque asked of the steering law, N m
  Eigen::Vector3d torque_produced_B = Eigen::Vector3d::Zero();  ///< J times the MEASURED rates of the state (P2 eq. 73 L_p), N m
  Eigen::Vector3d singular_direction_B = Eigen::Vector3d::Zero();  ///< u3, left singular vector of sigma_min (unit; sign arbitrary)
  double damping = 0.0;            ///< alpha added by SR/SDA (P2 eq. 61/87), or MP's tiny fallback (damped_inverse), (N m s)^2
  double command_error_Nm = 0.0;   ///< |request - J u| of the law's rates before saturation (P2 eq. 74-80)
  bool has_reference = false;      ///< controller.reference_steering set: the field below holds its error
  double reference_error_Nm = 0.0; ///< |request - J u_ref| of the reference (shadow) law for the same J and request
  Eigen::VectorXd gimbal_accel_cmd;   ///< gimbal_loop acceleration: delta_ddot of P2 eq. 56, rad/s^2 (size N; empty otherwise)
  Eigen::VectorXd gimbal_torque_cmd;  ///< gimbal_loop acceleration: gimbal-axis torque g_g of P2 eq. 57, N m (size N; empty otherwise)
  bool gimbal_rate_saturated = false;  ///< P1 eq. 87 scaling active
  bool stepper_rate_saturated = false; ///< stepper rate clipped
  bool stepper_angle_limited = false;  ///< stepper held at a soft angle limit
  bool damped_inverse = false;     ///< R R^T numerically singular: a tiny damping was added to invert it
  bool invalid_state = false;      ///< state of the wrong size or not finite: zero command sent
};

/// Desired attitude; takes effect from t_from_s.
struct AttitudeTargetData {
  double t_from_s = 0.0;
  Eigen::Vector4d q_des{1, 0, 0, 0};  ///< scalar-first
};

/// A tick of the plant's simulation clock (realtime).
struct SimClockData {
  std::uint64_t step = 0;   ///< the plant's latest step
  double t_s = 0.0;         ///< its sim time, s
  double time_scale = 1.0;  ///< simulated s per wall s; 0 = as fast as the plant can step
};

}  // namespace hil
