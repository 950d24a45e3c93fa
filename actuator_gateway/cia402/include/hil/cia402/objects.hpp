// CiA 402 (IEC 61800-7-201) definitions a drive in profile velocity or cyclic
// synchronous torque mode needs: its objects by index and subindex, the controlword
// commands, the statusword states, the modes of operation, the abort-connection options
// and error codes. Plain data, no I/O: the
// gateway's drive layer (drive.hpp), its transports (Modbus today; CANopen or EtherCAT
// CoE would map the same objects) and hil-drive-sim all use these definitions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hil::cia402 {

/// CiA 301 data types of the objects used here.
enum class Type { kInt8, kInt16, kUint16, kInt32, kUint32 };
/// "INT8", "INT16", "UINT16", "INT32", "UINT32".
const char* to_string(Type t);
/// Smallest and largest value of `t`.
std::int64_t min_of(Type t);
std::int64_t max_of(Type t);
/// True when `v` is a value of `t` (70000 is no UINT16).
bool fits(Type t, std::int64_t v);

/// One object of a drive's object dictionary.
struct Object {
  std::uint16_t index;
  std::uint8_t sub;
  Type type;
  /// Its name in this project: the key of a transport's map (gateway.modbus.layout.NAME)
  /// and of hil-drive-sim's write log.
  const char* name;
  bool writable;  ///< by the master (rw); false: read-only
};
inline bool operator==(const Object& a, const Object& b) { return a.index == b.index && a.sub == b.sub; }
inline bool operator!=(const Object& a, const Object& b) { return !(a == b); }
/// "0x607D sub 1", "0x6040".
std::string to_string(const Object& o);

/// The objects used by the gateway, as CiA 402 defines them (CiA 301 for 0x100C and 0x603F).
namespace obj {
inline constexpr Object kControlword{0x6040, 0, Type::kUint16, "controlword", true};
inline constexpr Object kStatusword{0x6041, 0, Type::kUint16, "statusword", false};
inline constexpr Object kErrorCode{0x603F, 0, Type::kUint16, "error_code", false};  ///< 0 = no error
inline constexpr Object kModesOfOperation{0x6060, 0, Type::kInt8, "mode", true};
inline constexpr Object kTargetVelocity{0x60FF, 0, Type::kInt32, "target_velocity", true};
inline constexpr Object kPositionActual{0x6064, 0, Type::kInt32, "actual_position", false};
inline constexpr Object kVelocityActual{0x606C, 0, Type::kInt32, "actual_velocity", false};
inline constexpr Object kPositionDemand{0x6062, 0, Type::kInt32, "demand_position", false};
/// Cyclic synchronous torque: the torque to apply, per mille of the motor rated torque (0x6076).
inline constexpr Object kTargetTorque{0x6071, 0, Type::kInt16, "target_torque", true};
/// The torque the drive applies, per mille of the motor rated torque.
inline constexpr Object kTorqueActual{0x6077, 0, Type::kInt16, "actual_torque", false};
/// Motor rated torque, mN m: the unit of the two above. Read (never written) by the master,
/// which refuses a drive whose rated torque is not the one its configuration scales by.
inline constexpr Object kMotorRatedTorque{0x6076, 0, Type::kUint32, "rated_torque", false};
inline constexpr Object kSoftwareLimitMin{0x607D, 1, Type::kInt32, "limit_min", true};
inline constexpr Object kSoftwareLimitMax{0x607D, 2, Type::kInt32, "limit_max", true};
/// What the drive does when the master falls silent (see AbortConnection).
inline constexpr Object kAbortConnection{0x6007, 0, Type::kInt16, "abort_connection", true};
/// How long the master may stay silent, ms (0 = no watchdog). CiA 402 defines the reaction
/// (0x6007) but leaves the time to the communication profile: CANopen has guard time
/// 0x100C (times the life time factor 0x100D) or the heartbeat consumer time 0x1016;
/// Modbus drives keep a vendor parameter. 0x100C is the nearest standard object, so it is
/// the index used here, with a life time factor of 1: the watchdog trips after this many
/// ms without a valid write.
inline constexpr Object kCommTimeout{0x100C, 0, Type::kUint16, "comm_timeout", true};
}  // namespace obj

/// Every object above, in a fixed order (transport maps, the emulator's registers).
const std::vector<Object>& objects();

/// Controlword commands of the device-control state machine (bits 0-3 and 7).
namespace cw {
constexpr std::uint16_t kDisableVoltage = 0x0000;   ///< -> switch on disabled
constexpr std::uint16_t kShutdown = 0x0006;         ///< -> ready to switch on
constexpr std::uint16_t kSwitchOn = 0x0007;         ///< -> switched on (also: disable operation)
constexpr std::uint16_t kEnableOperation = 0x000F;  ///< -> operation enabled
constexpr std::uint16_t kQuickStop = 0x0002;        ///< operation enabled -> quick stop active
constexpr std::uint16_t kFaultReset = 0x0080;       ///< rising edge of bit 7: fault -> switch on disabled
constexpr std::uint16_t kHalt = 0x0100;             ///< bit 8: halt (decelerate, hold)
}  // namespace cw

/// Statusword bits.
namespace sw {
constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
constexpr std::uint16_t kSwitchedOn = 1u << 1;
constexpr std::uint16_t kOperationEnabled = 1u << 2;
constexpr std::uint16_t kFault = 1u << 3;
constexpr std::uint16_t kVoltageEnabled = 1u << 4;
constexpr std::uint16_t kQuickStop = 1u << 5;  ///< 1 = quick stop NOT active
constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
constexpr std::uint16_t kTargetReached = 1u << 10;
constexpr std::uint16_t kInternalLimit = 1u << 11;  ///< a software position limit is active
}  // namespace sw

/// States of the device-control state machine.
enum class State {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};
/// The state a statusword shows (bits 0-3, 5, 6).
State state_of(std::uint16_t statusword);
/// The state bits of `s` (bits 0-3, 5, 6; voltage enabled and the rest are the drive's).
std::uint16_t state_bits(State s);
/// "operation enabled", "fault", ...
const char* to_string(State s);
/// True when the statusword says "operation enabled" (mask 0x6F == 0x27).
inline bool operation_enabled(std::uint16_t statusword) { return (statusword & 0x6F) == 0x27; }
/// True in fault and fault reaction active.
inline bool fault(std::uint16_t statusword) { return (statusword & sw::kFault) != 0; }

/// Modes of operation (0x6060).
enum class Mode : std::int8_t {
  kProfilePosition = 1,
  kVelocity = 2,
  kProfileVelocity = 3,
  kProfileTorque = 4,
  kHoming = 6,
  kCyclicSyncPosition = 8,
  kCyclicSyncVelocity = 9,
  kCyclicSyncTorque = 10,
};

/// Abort connection option codes (0x6007): the drive's reaction to a silent master.
enum class AbortConnection : std::int16_t {
  kNoAction = 0,
  kFault = 1,           ///< fault signal: quick stop, then fault (error code kErrorHeartbeat)
  kDisableVoltage = 2,  ///< disable voltage: switch on disabled
  kQuickStop = 3,       ///< quick stop: stay in quick stop active
};

/// Error codes (0x603F, CiA 301 emergency codes) used here.
constexpr std::uint16_t kErrorCommunication = 0x7500;  ///< communication error
constexpr std::uint16_t kErrorHeartbeat = 0x8130;      ///< life guard or heartbeat error: the master fell silent

/// "0x1234".
std::string hex(std::uint32_t v);

}  // namespace hil::cia402
