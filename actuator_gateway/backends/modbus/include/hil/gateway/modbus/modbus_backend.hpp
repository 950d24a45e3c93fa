// The `modbus` drive backend: CiA 402 drives (cia402::Drive) over
// Modbus TCP / RTU (ModbusTransport), whose register layout, unit ids and scaling come
// from the YAML (gateway.modbus, gateway.gimbal*, gateway.stepper, gateway.wheels), so a
// vendor's drive is a configuration.
//
// The stepper and the wheels run in profile velocity mode; the gimbal drives too, or, with
// gateway.gimbal.mode torque, in cyclic synchronous torque (target torque 0x6071 and
// actual torque 0x6077 in per mille of the rated torque 0x6076, which each drive must
// report as configured before it is enabled).
//
// One cycle: enable every drive that is not (fault reset only when the gateway asked for
// it); then, for each drive, its target velocity (torque-mode gimbals: target torque) and
// the read of its statusword, error code, actual position and velocity (the stepper's
// demand position, a torque-mode gimbal's actual torque): one Drive::cycle, a single
// function-23 request with gateway.modbus.read_write_multiple. In lockstep every target
// first, then the cycle registers of hil-drive-sim ([dt_us, cycle], each UINT32), which
// step the emulated drives by dt before they answer anything else, then every read.
// Requests are sequential on one connection, so the emulator sees the same order in
// every run: the lockstep result depends only on the command sequence.
// At enable each drive gets its drive-side communication watchdog (drive_watchdog_s in
// layout.comm_timeout, reaction abort_connection in 0x6007), so the drives stop on their
// own when the gateway dies or the bus breaks.
// Drives on Modbus TCP servers of their own (gateway.modbus.connections) are on buses of
// their own, each connected, backed off and reported apart; host:port is connected only
// when a drive is on it, or in lockstep (the cycle registers). In realtime the buses exchange
// at once, one thread each (gateway.modbus.parallel_connections), each going through its
// drives in turn; lockstep goes through them in turn; the cycle registers are on host:port.
// Every timeout, Modbus exception, drive fault or value that does not fit its register
// is a fault in the readout with the drive, unit id and register named; a broken
// connection is reopened on the next cycle. Never throws after construction.
#pragma once

#include "hil/cia402/drive.hpp"
#include "hil/gateway/drive_backend.hpp"
#include "hil/gateway/modbus/bus_threads.hpp"
#include "hil/gateway/modbus/params.hpp"
#include "hil/gateway/modbus/transport.hpp"

#include <cstdint>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace hil::gateway::modbus {

class ModbusDriveBackend final : public DriveBackend {
 public:
  /// Expects checked params (backend modbus). Connects and reads the initial positions;
  /// a bus that cannot be reached is reported in read() (error, fault), not thrown.
  /// Throws std::invalid_argument only when libmodbus refuses the settings themselves.
  explicit ModbusDriveBackend(const GatewayParams& p);
  /// Leaves the drives standing: zero velocity (torque), then shutdown (best effort).
  ~ModbusDriveBackend() override;

  void write(const DriveSetpoints& s) override;
  void cycle(double dt) override;
  const DriveReadout& read() const override { return out_; }
  void clear_faults() override { reset_faults_ = true; }
  /// Zero target and shutdown for every drive now (the destructor then leaves them be).
  void park() override;
  /// "modbus tcp 10.0.0.11:502 (units 1, 2), ... at once", the buses it connects.
  std::string describe() const override;

  /// Modbus requests sent so far, every connection (for the poll-rate figures in tests).
  std::uint64_t requests() const;

 private:
  enum class Kind { kGimbal, kStepper, kWheel };
  struct Axis {
    Kind kind;
    int index;  // drive index within its kind
    int cmg;    // CMG it moves (gimbal/wheel)
    int bus;    // index into buses_
    cia402::Drive drive;
  };
  /// A realtime cycle's exchange with one drive, taken into the readout after every bus's.
  struct Exchange {
    double setpoint = 0.0;
    bool ran = false, read_only = false;
    cia402::CycleStatus r;
  };
  /// One connection: host:port (or the serial line), or one of gateway.modbus.connections.
  struct Bus {
    explicit Bus(const ModbusParams& m) : t(m) {}
    ModbusTransport t;
    // Back-off after a failure of this bus (ModbusParams::retry_interval_s): no I/O
    // before retry_at, the failure's reason repeated meanwhile.
    std::chrono::steady_clock::time_point retry_at{};
    std::string fault;
    bool failed = false;  // it failed in this cycle
  };

  /// Connects bus `b` unless connected or backing off; false (its fault reported) when down.
  bool connect(std::size_t b);
  ModbusTransport& bus(const Axis& a) { return buses_[static_cast<std::size_t>(a.bus)]->t; }
  bool usable(const Axis& a) const { return buses_[static_cast<std::size_t>(a.bus)]->t.connected(); }
  /// A failure of bus `b` itself: a fault of the readout, and the bus backs off.
  void bus_failed(std::size_t b, const std::string& why);
  void report(const Axis& a, const cia402::Status& s);
  void read_axis(Axis& a, double dt, bool initial);
  /// What a drive's update (or cycle) read: into the output, its fault reported.
  void take(Axis& a, const cia402::Status& s, double dt, bool initial);
  /// Every bus that failed (Bus::failed) leaves the bus alone for retry_interval_s.
  void back_off();
  /// back_off(); rates zero when not moving.
  void finish_cycle(bool moving);
  double setpoint(const Axis& a, bool moving) const;
  /// Realtime: every enabled drive's setpoint and feedback (one exchange each), the others read.
  void realtime_cycle(double dt, bool moving);
  bool torque_mode() const { return p_.gimbal_mode == GimbalMode::kTorque; }

  GatewayParams p_;
  ModbusParams m_;
  std::vector<GimbalDriveParams> gimbals_;
  std::vector<std::unique_ptr<Bus>> buses_;
  std::vector<Axis> axes_;
  std::vector<Exchange> exchanges_;      // one per axis, kept so a realtime cycle allocates none
  std::vector<std::size_t> active_;      // the buses connected: those with a drive (lockstep: and bus 0)
  std::unique_ptr<BusThreads> threads_;  // realtime, parallel_connections, more than one active bus
  bool reset_faults_ = false;
  bool parked_ = false;
  std::uint32_t cycle_ = 0;
  DriveSetpoints sp_;
  DriveReadout out_;
};

/// The factory of the registry entry (params checked by it): a ModbusDriveBackend.
std::unique_ptr<DriveBackend> make(const GatewayParams& p);

}  // namespace hil::gateway::modbus
