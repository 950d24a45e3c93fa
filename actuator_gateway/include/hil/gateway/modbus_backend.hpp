// Modbus TCP / RTU backend (libmodbus): CiA 402 velocity-mode drives whose register
// layout, unit ids and scaling come from the YAML (gateway.modbus, gateway.gimbal*,
// gateway.stepper, gateway.wheels), so a vendor's drive is a configuration.
//
// One cycle: write every drive's target velocity; in lockstep write the cycle
// registers of hil-drive-sim ([dt_us, cycle], each UINT32), which steps the emulated
// drives by dt before it answers anything else; then read every drive's statusword,
// error code, actual position and velocity (and the stepper's demand position).
// Requests are sequential on one connection, so the emulator sees the same order in
// every run: the lockstep result depends only on the command sequence.
// Every timeout, Modbus exception, drive fault or value that does not fit its register
// is a fault in the readout with the drive, unit id and register named; a broken
// connection is reopened on the next cycle. Never throws after construction.
#pragma once

#include "hil/gateway/drive_backend.hpp"

#include <cstdint>
#include <string>
#include <vector>

typedef struct _modbus modbus_t;

namespace hil::gateway {

class ModbusDriveBackend final : public DriveBackend {
 public:
  /// Expects checked params (backend modbus). Connects and reads the initial positions;
  /// a bus that cannot be reached is reported in read() (error, fault), not thrown.
  /// Throws std::invalid_argument only when libmodbus refuses the settings themselves.
  explicit ModbusDriveBackend(const GatewayParams& p);
  ~ModbusDriveBackend() override;
  ModbusDriveBackend(const ModbusDriveBackend&) = delete;
  ModbusDriveBackend& operator=(const ModbusDriveBackend&) = delete;

  void write(const DriveSetpoints& s) override;
  void cycle(double dt) override;
  const DriveReadout& read() const override { return out_; }
  void clear_faults() override;

  /// Modbus requests sent so far (for the poll-rate figures in tests).
  std::uint64_t requests() const { return requests_; }

 private:
  enum class Kind { kGimbal, kStepper, kWheel };
  struct Drive {
    Kind kind;
    int index;        // drive index within its kind
    int cmg;          // CMG it moves (gimbal/wheel)
    int unit;
    std::string name;  // "gimbal drive 2 (unit 2)"
    bool enabled = false;
    bool have_pos = false;
    std::int64_t raw_pos = 0, pos = 0;  // last raw INT32 and unwrapped position
    std::int64_t raw_demand = 0, demand = 0;
    bool have_demand = false;
  };

  bool connect();
  void disconnect();
  bool fail(const Drive* d, const std::string& what);
  bool write_object(Drive& d, const char* name, const RegisterObject& o, std::int64_t value);
  bool read_feedback(Drive& d, double dt, bool first);
  bool enable(Drive& d);
  std::string where() const;

  GatewayParams p_;
  std::vector<GimbalDriveParams> gimbals_;
  std::vector<DriveMap> maps_;      // per gimbal drive
  DriveMap wheel_map_;
  StepperMap stepper_map_;
  std::vector<Drive> drives_;
  modbus_t* ctx_ = nullptr;
  bool connected_ = false;
  bool reset_faults_ = false;
  std::uint32_t cycle_ = 0;
  std::uint64_t requests_ = 0;
  DriveSetpoints sp_;
  DriveReadout out_;
};

}  // namespace hil::gateway
