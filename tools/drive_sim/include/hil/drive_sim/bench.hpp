// hil-drive-sim's bench: the register banks of a bench's CiA 402 drives (the layout,
// unit ids and scaling of the gateway's YAML) and their dynamics, the same models as
// the gateway's sim backend (RateServo, StepperModel, DriveMap). No I/O: the server
// (main.cpp) hands it Modbus requests as (unit, address, words) and sends its answers.
// The CiA 402 definitions (objects, device-control state machine) and the register codec
// are the gateway's own (hil/cia402, hil/gateway/modbus/registers.hpp), never copies.
//
// Lockstep: the dynamics advance only when the cycle registers of the sync unit are
// written ([dt_us hi, lo, cycle hi, lo]); so the gateway's requests, not a clock,
// decide what the drives do, and a lockstep run is reproducible. Realtime: the
// server calls step(dt) on its own period.
//
// Torque mode (gateway.gimbal.mode torque): the gimbal drives run cyclic synchronous
// torque and are, like the sim backend's, ideal torque amplifiers: the target torque
// (per mille of the rated torque, which they report in 0x6076) is the actual torque
// while operation enabled, zero otherwise. They do not move the gimbal: its motion
// depends on the gimbal inertia and the body rates, which only the plant knows, so the
// position stays where it started and the velocity reads 0.
//
// Communication watchdog, as real drives offer it: once the master has written
// comm_timeout (ms, 0 = off), a drive in operation enabled that receives no valid
// (accepted) write for that long, on the bench's clock, quick-stops: quick stop active
// (statusword bit 5 clear), the target becomes zero and the drive ramps down at its
// acceleration limit (the quick-stop deceleration); at standstill it takes the reaction
// of abort_connection (0x6007): 1 fault (error code 0x8130, the default), 2 disable
// voltage, 3 stay in quick stop active; 0 does nothing. In lockstep the clock is the
// cycle registers, written after each cycle's target velocities, so it only trips when
// the gateway writes no target velocities; a dead gateway stops the clock anyway.
#pragma once

#include "hil/cia402/device.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/drive_models.hpp"
#include "hil/gateway/modbus/params.hpp"
#include "hil/gateway/params.hpp"
#include "hil/gateway/sim_backend.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hil::drive_sim {

/// Modbus exception codes the bench answers with.
enum class Answer { kOk, kIllegalAddress = 2, kIllegalValue = 3, kSilent };

/// One write that reached a drive, decoded (for the log that proves what arrived).
struct WriteRecord {
  std::uint32_t cycle;   ///< cycles stepped so far
  int unit;
  std::string object;    ///< "target_velocity", "controlword", "cycle", ...
  std::int64_t value;    ///< decoded register value
  bool accepted;         ///< false: refused with an exception, the drive did not take it
};

/// Something a drive did on its own (the watchdog), for the emulator's log.
struct Event {
  double t_s;        ///< bench time
  int unit;
  std::string what;  ///< "no valid write for 0.100 s: quick stop", "stopped: fault, error code 0x8130"
};

class Bench {
 public:
  /// Builds one drive per gimbal (units from the mapping), the stepper and, when
  /// commanded, the wheels, at the YAML's initial positions. Expects checked params.
  explicit Bench(const gateway::GatewayParams& p);

  /// A write of `words` at `address` of `unit` (FC6/FC16). Writes must cover whole
  /// objects of the layout; read-only objects and unknown addresses are illegal
  /// addresses; a target velocity beyond the drive's rate limit, a target torque beyond
  /// its torque limit (or to a drive not in torque mode) and a mode of operation other
  /// than the drive's are illegal values.
  Answer write(int unit, int address, const std::vector<std::uint16_t>& words);
  /// A read of `count` registers (FC3) into `out`.
  Answer read(int unit, int address, int count, std::vector<std::uint16_t>& out);
  /// Advance every drive by dt (lockstep: from a cycle write; realtime: the clock),
  /// watchdogs first.
  void step(double dt);

  /// Writes since the last call, oldest first.
  std::vector<WriteRecord> take_log();
  /// Watchdog events since the last call, oldest first.
  std::vector<Event> take_events();
  std::uint32_t cycles() const { return cycle_; }
  double time_s() const { return t_; }
  /// The device-control state of `unit` (nullptr: no drive there).
  const cia402::DeviceControl* control(int unit) const;

 private:
  enum class Kind { kGimbal, kStepper, kWheel };
  struct Drive {
    Drive() = default;
    Drive(Kind k, int i) : kind(k), index(i) {}
    Kind kind = Kind::kGimbal;
    int index = 0;
    std::map<int, std::uint16_t> regs;  // the layout's registers only
    cia402::DeviceControl control;
    std::int64_t target = 0;             // target velocity register
    std::int64_t torque_target = 0;      // torque-mode gimbal: target torque register
    std::int64_t torque = 0;             // torque-mode gimbal: applied (actual) torque register
    double angle = 0.0;                  // gimbal: true CMG angle, rad
    double rate = 0.0;                   // gimbal: mean rate over the last step, rad/s
    bool frozen = false;
    std::int64_t frozen_counts = 0;
    std::int64_t comm_timeout_ms = 0;    // watchdog, 0 = off
    std::int64_t abort_connection = static_cast<std::int64_t>(cia402::AbortConnection::kFault);
    double last_write_s = 0.0;           // bench time of the last accepted write
    bool stopping = false;               // quick-stopped by the watchdog, reaction at standstill
  };

  void put(Drive& d, const gateway::modbus::RegisterObject& o, std::int64_t value);
  void refresh(Drive& d);
  void watchdog(int unit, Drive& d);
  bool standstill(const Drive& d) const;
  Drive* drive(int unit);
  bool torque_drive(const Drive& d) const {
    return d.kind == Kind::kGimbal && p_.gimbal_mode == gateway::GimbalMode::kTorque;
  }
  bool limit_hit_ = false;
  bool error_done_ = false;

  gateway::GatewayParams p_;
  gateway::modbus::ModbusParams m_;
  gateway::SimFaults faults_;
  std::vector<gateway::GimbalDriveParams> gimbals_;
  std::vector<gateway::DriveMap> maps_;
  std::vector<gateway::RateServo> servos_;
  std::vector<gateway::RateServo> wheels_;
  gateway::DriveMap wheel_map_;
  gateway::StepperModel stepper_;
  gateway::StepperMap stepper_map_;
  std::map<int, Drive> drives_;  // by unit id
  std::uint32_t cycle_ = 0;
  double t_ = 0.0;
  std::vector<WriteRecord> log_;
  std::vector<Event> events_;
};

}  // namespace hil::drive_sim
