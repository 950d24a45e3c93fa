// CiA 402 objects <-> Modbus holding-register words. Plain math, no I/O: the modbus
// backend and hil-drive-sim pack and unpack with the same functions.
#pragma once

#include "hil/gateway/params.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hil::gateway {

/// CiA 402 controlword commands (device control state machine, velocity mode).
namespace cia402 {
constexpr std::uint16_t kShutdown = 0x0006;         ///< -> ready to switch on
constexpr std::uint16_t kSwitchOn = 0x0007;         ///< -> switched on
constexpr std::uint16_t kEnableOperation = 0x000F;  ///< -> operation enabled
constexpr std::uint16_t kQuickStop = 0x0002;        ///< -> quick stop active
constexpr std::uint16_t kFaultReset = 0x0080;       ///< rising edge clears a fault
constexpr std::uint16_t kHalt = 0x0100;             ///< bit 8: halt (decelerate, hold)

/// Statusword bits.
constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
constexpr std::uint16_t kSwitchedOn = 1u << 1;
constexpr std::uint16_t kOperationEnabled = 1u << 2;
constexpr std::uint16_t kFault = 1u << 3;
constexpr std::uint16_t kVoltageEnabled = 1u << 4;
constexpr std::uint16_t kQuickStopBit = 1u << 5;  ///< 1 = quick stop NOT active
constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
constexpr std::uint16_t kTargetReached = 1u << 10;
constexpr std::uint16_t kInternalLimit = 1u << 11;  ///< a software position limit is active

constexpr std::uint16_t kModeProfileVelocity = 3;  ///< 0x6060 value

/// True when the statusword says "operation enabled" (mask 0x6F == 0x27).
inline bool operation_enabled(std::uint16_t sw) { return (sw & 0x6F) == 0x27; }
inline bool fault(std::uint16_t sw) { return (sw & kFault) != 0; }
}  // namespace cia402

/// Words of one value in the layout's word order. nullopt (with *why) when the value
/// does not fit the object (e.g. 40000 into a signed 16-bit register).
std::optional<std::vector<std::uint16_t>> encode(const RegisterObject& o, WordOrder order, std::int64_t value,
                                                 std::string* why = nullptr);
/// The value held by `words` (exactly o.words of them) in the given word order.
std::int64_t decode(const RegisterObject& o, WordOrder order, const std::uint16_t* words);

/// The objects of a layout with names, for validation, logs and the emulator.
struct NamedObject {
  const char* name;
  const RegisterObject* object;
};
std::vector<NamedObject> objects(const RegisterLayout& l);

/// Every problem of a layout (overlapping objects, bad word counts, addresses out of
/// 0..65535), as "OBJECT: what" strings. Empty when good.
std::vector<std::string> check_layout(const RegisterLayout& l);

}  // namespace hil::gateway
