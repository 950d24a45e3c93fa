// Actuator gateway core: command validation, watchdog, SAFE state, drives. No DDS, no I/O.
//
// Usage (one service loop iteration, both clock modes):
//   gw.submit(cmd, now_s);              // zero or more commands received since the last advance
//   auto s = gw.advance(dt, now_s);     // move the drives over [now_s, now_s + dt]
//   s.step = cmd.step; s.t_s = cmd.t_s; // the caller stamps the sample
//
// Clock convention: `now_s` is the time at the START of the interval that advance()
// executes, on the caller's clock (steady clock in real time, simulation time in
// lockstep). In lockstep the service calls
//   submit(cmd, cmd.t_s);  advance(dt, cmd.t_s);
// so the watchdog sees 0 s since the last accepted command and never trips while one
// valid command arrives per step, and the result depends only on the command
// sequence (deterministic). A rejected command still gets its state: the drives
// continue on the last accepted command.
//
// SAFE: entered when (a) the watchdog trips: at advance(now_s) the last accepted
// command (or the arming time, before any) is more than watchdog_s old; (b) an
// emergency stop is engaged; (c) the backend reports a fault (drive not answering,
// Modbus timeout or exception, drive error code, stepper soft limit reached, lost
// steps, frozen encoder); (d) a drive position jumps (below). In SAFE each gimbal setpoint ramps to zero at its drive's
// accel_max (torque mode: every gimbal torque is zero at once, so the gimbals coast;
// the gateway cannot brake them and a torque-mode bench needs its own brake), the
// stepper holds its microstep, the wheels hold their speed, and the state carries
// safe = true, the cause's fault bit and safe_reason.
// SAFE is left only when every cause is gone (commands accepted again, e-stop
// released, backend readouts clean) and then, per gateway.resume: holdoff: valid
// commands have been accepted for resume_holdoff_s without a watchdog gap (0 = at
// once); rearm: an emergency-stop release arrives after the cause is gone. Until then
// the state has kFaultAwaitRearm. The active command takes over at once on leaving.
//
// Position jump: every measured gimbal angle and stepper position is compared with the
// drive's previous measured one. A change beyond position_jump plus the drive's rate_max
// times the time between them (only this cycle's dt when readouts were missed in
// between: the drive should have stood still while unseen) plus one encoder count means
// the drive restarted, or moved while the bus was lost: SAFE with kFaultPositionJump, the
// reason naming the drive, the jump and the tolerance ("position jump: gimbal drive 1
// moved -8.59 deg, tolerance 2 deg + 0.6 deg motion; needs re-arm"), and, whatever gateway.resume says,
// SAFE is left only after an EmergencyStop release that comes after the jump (on top of
// the resume rule). A drive never measured yet is not compared.
#pragma once

#include "hil/core/types.hpp"
#include "hil/gateway/drive_backend.hpp"
#include "hil/gateway/params.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hil::gateway {

class Gateway {
 public:
  /// The gateway over `backend` (make_gateway in backends.hpp builds the one p.backend
  /// names). Throws std::invalid_argument on a null backend or bad shared params, naming
  /// the numbers and the key, e.g. "expected microsteps >= 1, got 0
  /// (gateway.stepper.microsteps)".
  Gateway(const GatewayParams& p, std::unique_ptr<DriveBackend> backend);

  /// Validates `c` before anything reaches a drive, in this order: Header.source not
  /// in allowed_sources (when configured) -> kUnexpectedSource; non-finite value
  /// (any field, incl. t_s) -> kNotFinite; gimbal_rate_cmd size != N, wheel_speed_cmd
  /// size not 0 or N, or gimbal_torque_cmd size != N (torque mode) or not 0 or N (rate
  /// mode) -> kWrongSize; |gimbal rate| > its drive's rate_max (rate mode) or |gimbal
  /// torque| > its drive's torque_max (torque mode), |stepper rate| > stepper.rate_max
  /// or (commanded wheels) |wheel speed| > wheels.speed_max -> kOverLimit (policy
  /// reject) or clamped per drive and accepted (policy clamp; kFaultGimbalRateLimit,
  /// torque mode kFaultGimbalTorqueLimit, in the next state, counted in clamped());
  /// c.step <= last accepted step -> kStale (the first command may have step 0).
  /// Torque mode executes gimbal_torque_cmd; its gimbal rates are for monitoring and
  /// have no limit. Rate mode never executes gimbal_torque_cmd.
  /// Accepted: becomes the active command, feeds the watchdog; returns true.
  /// Rejected: counted by reason, kFaultCommandRejected in the next state, the active
  /// command is unchanged; returns false and sets *why. Never throws.
  bool submit(const ActuatorCommandData& c, double now_s, RejectReason* why = nullptr);

  /// Counts a command the service refused before submit(): its writer is not the run's
  /// controller, or its step is out of sequence in lockstep. Nothing reaches a drive;
  /// kFaultCommandRejected in the next state, as for any rejection. Never throws.
  void refuse(RejectReason r);

  /// Emergency stop: engaged -> SAFE at once (kFaultEstop, `reason`); released -> the
  /// e-stop cause is gone, and it is the re-arm of resume: rearm. Never throws.
  void emergency_stop(bool engaged, const std::string& reason, double now_s);

  /// Moves the drives over dt with the active command (ramp to zero in SAFE or before
  /// the first accepted command), after evaluating the watchdog and the resume rule at
  /// now_s (see top). Returns gimbal angles at the end of the interval, mean achieved
  /// rates, stepper angle/rate/microsteps, wheel speeds, fault bits, safe flag and
  /// reason, counters; step and t_s are left 0 for the caller to stamp. Torque mode:
  /// also the applied gimbal torques (size N), and gimbal angles and rates only if the
  /// backend measures them (sim: empty). dt <= 0 or non-finite: the drives do not
  /// move. Never throws.
  ActuatorStateData advance(double dt, double now_s);

  /// The run is over: the drives are left standing at once (DriveBackend::park). Never throws.
  void park() { backend_->park(); }

  /// The state returned by the last advance() (initial position before any).
  const ActuatorStateData& last() const { return last_; }
  /// The last accepted command (after clamping); gimbal_rate_cmd (and in torque mode
  /// gimbal_torque_cmd) is all zero, size N, before any command was accepted.
  const ActuatorCommandData& active_command() const { return active_; }
  /// True once a command has been accepted.
  bool has_command() const { return has_command_; }
  /// True while in SAFE.
  bool safe() const { return safe_; }
  /// Why SAFE ("" when not).
  const std::string& safe_reason() const { return safe_reason_; }
  /// Accepted commands that had to be clamped (policy clamp).
  std::uint64_t clamped() const { return clamped_; }
  const GatewayParams& params() const { return p_; }
  const DriveBackend& backend() const { return *backend_; }

 private:
  bool torque_mode() const { return p_.gimbal_mode == GimbalMode::kTorque; }
  void arm(double now_s);
  void enter_safe(std::uint32_t cause, const std::string& reason);
  void check_readout(const DriveReadout& r, const Eigen::VectorXd& gimbal_sp, double dt, double now_s);
  std::string check_jumps(const DriveReadout& r, double dt, double now_s);

  // The position-jump check's memory of one axis.
  struct Seen {
    bool known = false;       // measured at least once
    bool last_fresh = false;  // measured in the previous readout too
    double value = 0.0;       // last measured position, rad
    double t = 0.0;           // caller's clock at that readout
  };

  GatewayParams p_;
  std::vector<GimbalDriveParams> drives_;
  std::unique_ptr<DriveBackend> backend_;
  ActuatorCommandData active_;
  ActuatorStateData last_;
  bool has_command_ = false;
  bool armed_ = false;
  bool safe_ = false;
  std::uint32_t causes_ = 0;     // FaultBits that put the gateway in SAFE (latched)
  std::string safe_reason_;
  bool estop_ = false;           // engaged now
  bool rearm_ = false;           // a release arrived since SAFE was entered
  bool backend_clean_ = true;    // the last readout had no fault
  double clean_since_s_ = 0.0;   // when the backend readouts became clean again
  double released_s_ = 0.0;      // when the last emergency stop was released
  double last_reset_s_ = 0.0;    // last fault reset asked of the backend
  double heard_since_s_ = 0.0;   // first accepted command without a watchdog gap since
  double last_accept_s_ = 0.0;   // caller's clock; arming time before any command
  bool in_gap_ = true;           // no accepted command within watchdog_s
  Eigen::VectorXd setpoint_;     // gimbal setpoints last written, per CMG
  Eigen::VectorXd unseen_;       // commanded motion not seen by the encoder, per CMG, rad
  Eigen::VectorXd last_angle_;   // measured angles of the previous readout
  std::vector<Seen> seen_;       // position-jump check per gimbal drive, then the stepper
  std::vector<double> quantum_;  // one encoder count per gimbal drive, then one microstep, rad
  bool jump_latched_ = false;    // a position jump holds SAFE until an EmergencyStop release
  bool rejected_since_advance_ = false;
  bool clamped_since_advance_ = false;
  std::uint64_t clamped_ = 0;
  std::uint64_t accepted_ = 0;
  std::uint64_t rejected_[static_cast<int>(RejectReason::kCount)] = {};
};

}  // namespace hil::gateway
