// The master's side of one CiA 402 drive, in profile velocity mode or (a torque-driven
// gimbal) cyclic synchronous torque, over any object-dictionary transport
// (transport.hpp): the enable sequence (shutdown -> switch on -> enable operation, each
// step checked on the statusword), fault detection and fault reset, quick stop, "not
// operation enabled" detection, modes of operation, the drive-side communication watchdog
// (0x100C, reaction 0x6007), software position limits (0x607D), the motor rated torque
// check (0x6076), unit scaling through the gateway's DriveMap / StepperMap, and the
// unwrapping of the 32-bit position counters. No I/O of its own and no clock: the
// transport does the I/O, the caller decides when. Field-bus backends (Modbus today,
// CANopen or EtherCAT later) use this class and only map objects and move bytes.
#pragma once

#include "hil/cia402/objects.hpp"
#include "hil/cia402/transport.hpp"
#include "hil/gateway/drive_map.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace hil::cia402 {

/// A 32-bit position counter as a continuous int64: the difference to the previous raw
/// value is taken modulo 2^32, so a counter that passes INT32_MAX (or UINT32_MAX) keeps
/// counting. The first value is taken as it is.
class PositionUnwrap {
 public:
  std::int64_t operator()(std::int64_t raw);
  bool started() const { return started_; }
  std::int64_t value() const { return value_; }

 private:
  bool started_ = false;
  std::int64_t raw_ = 0, value_ = 0;
};

/// Outcome of a drive operation: what kind of fault, and the message with the drive named.
struct Status {
  enum class Kind {
    kOk,
    kBus,      ///< the transport failed (timeout, exception, lost connection)
    kDrive,    ///< the drive reports a fault or left operation enabled
    kRefused,  ///< a value does not fit its object: nothing was written
  };
  Kind kind = Kind::kOk;
  std::string what;  ///< "gimbal drive 2 (unit 2): drive fault, error code 0x7500, statusword 0x0218"
  explicit operator bool() const { return kind == Kind::kOk; }
};

/// What one Drive::cycle() did: the setpoint's write and the feedback's read.
struct CycleStatus {
  Status command;   ///< the setpoint: kRefused when it was not written
  Status feedback;  ///< as update(): kBus when nothing was read (the last values stay)
};

/// What the master configures in the drive at enable.
struct DriveConfig {
  std::string name;  ///< "gimbal drive 2 (unit 2)": every message starts with it
  int node = 1;      ///< node / unit id on the bus
  /// kProfileVelocity or kCyclicSyncTorque (a gimbal drive with a rated torque in its map).
  Mode mode = Mode::kProfileVelocity;
  bool read_demand = false;  ///< also read the position demand value (a stepper's pulses sent)
  /// Software position limits (register units, min <= max), written at enable; none = untouched.
  std::optional<std::pair<std::int64_t, std::int64_t>> position_limits;
  /// Drive-side communication watchdog, ms (0 = off), written at enable; none = untouched.
  std::optional<std::int64_t> comm_timeout_ms;
  /// Its reaction (0x6007), written with it.
  AbortConnection abort_connection = AbortConnection::kFault;
};

class Drive {
 public:
  /// A gimbal or wheel drive: rates and angles through `map`.
  Drive(DriveConfig c, const gateway::DriveMap& map);
  /// The cluster stepper: a pulse-rate target, positions in microsteps, through `map`.
  Drive(DriveConfig c, const gateway::StepperMap& map);

  /// Reads the state and brings the drive to operation enabled: a drive in fault is reset
  /// only when `reset_fault` (else its fault is reported and nothing is written); in torque
  /// mode the drive's rated torque (0x6076, when the bus has it) must be the map's, else
  /// kDrive and nothing is written; then target velocity 0 (torque mode: target torque 0,
  /// it is enabled applying nothing), the mode of operation, the position limits and the
  /// watchdog; then shutdown, switch on, enable operation, each once the statusword shows
  /// the state before it, polling a state in transition a bounded number of times. Ok
  /// when operation enabled.
  Status enable(Transport& t, bool reset_fault);
  /// Target velocity in SI (rad/s at the CMG or cluster), scaled to the drive's register.
  /// A value the object cannot hold is refused (kRefused) and not written.
  Status set_velocity(Transport& t, double rate);
  /// Target velocity as a register value (0 is always a valid stop).
  Status set_velocity_register(Transport& t, std::int64_t reg);
  /// Torque mode: target torque in N m at the CMG, scaled to per mille of the rated
  /// torque. A value the object cannot hold is refused (kRefused) and not written.
  Status set_torque(Transport& t, double cmg_torque);
  /// One cycle of an enabled drive: the setpoint (torque mode: a torque in N m at the
  /// CMG, as set_torque; else a rate in rad/s, as set_velocity), then the feedback as
  /// update() reads it, in one Transport::exchange, which a bus may do in one request.
  /// A setpoint that does not fit is not written and the feedback is read alone.
  CycleStatus cycle(Transport& t, double setpoint);
  /// Quick stop (operation enabled -> quick stop active).
  Status quick_stop(Transport& t);
  /// Target velocity 0 (torque mode: target torque 0), then shutdown (best effort, e.g.
  /// when the master leaves).
  void stop(Transport& t);
  /// Reads statusword, error code, actual position and velocity (and demand position;
  /// torque mode: actual torque).
  /// A fault or error code is kDrive, and so is a drive the master enabled that is no
  /// longer operation enabled; either way the drive counts as not enabled afterwards. The
  /// positions are taken whenever the read succeeded. `initial`: the first read after
  /// start-up, nothing is expected of the state.
  Status update(Transport& t, bool initial = false);
  /// The connection was lost: enable again before the next use (counters keep unwrapping).
  void lost() { enabled_ = false; }

  const DriveConfig& config() const { return c_; }
  const std::string& name() const { return c_.name; }
  /// True while the master believes the drive is operation enabled.
  bool enabled() const { return enabled_; }
  // Feedback of the last successful update().
  std::uint16_t statusword() const { return statusword_; }
  State state() const { return state_of(statusword_); }
  std::uint16_t error_code() const { return error_; }
  /// A software position limit is active (statusword bit 11).
  bool limit_active() const { return (statusword_ & sw::kInternalLimit) != 0; }
  bool has_position() const { return pos_.started(); }
  /// Unwrapped actual position, register units (counts, or microsteps in drive direction).
  std::int64_t position_register() const { return pos_.value(); }
  /// Actual velocity register value.
  std::int64_t velocity_register() const { return vel_; }
  /// Gimbal/wheel: the CMG angle of the position, rad (DriveMap).
  double angle() const;
  /// Gimbal/wheel: the CMG rate of the actual velocity, rad/s (DriveMap).
  double velocity() const;
  /// Torque mode: the CMG torque of the actual torque (0x6077), N m (0 until read).
  double torque() const;
  /// Stepper: position and position demand in microsteps, cluster direction (StepperMap).
  std::int64_t microsteps() const;
  bool has_demand() const { return demand_.started(); }
  std::int64_t demand_microsteps() const;

 private:
  Status fail(Status::Kind k, const std::string& what) const { return {k, c_.name + ": " + what}; }
  Status from(const Result& r) const;
  Status write(Transport& t, const Object& o, std::int64_t v);
  Status read_state(Transport& t);
  /// The objects update() reads, statusword first; kRefused when the bus lacks one it needs.
  Status feedback_objects(const Transport& t, std::vector<Object>& objs) const;
  /// Takes what was read of `objs` (update()'s checks included).
  Status take_feedback(const std::vector<Object>& objs, const std::vector<std::int64_t>& v, bool initial);
  /// The register values of a rate (rad/s) and a torque (N m at the CMG).
  std::int64_t velocity_register(double rate) const;
  std::int64_t torque_register(double cmg_torque) const;
  Status fault_status() const;

  DriveConfig c_;
  std::optional<gateway::DriveMap> map_;
  std::optional<gateway::StepperMap> stepper_;
  bool enabled_ = false;
  std::uint16_t statusword_ = 0;
  std::uint16_t error_ = 0;
  PositionUnwrap pos_, demand_;
  std::int64_t vel_ = 0;
  std::int64_t torque_ = 0;  // actual torque register
};

}  // namespace hil::cia402
