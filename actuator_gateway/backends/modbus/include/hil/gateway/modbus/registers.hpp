// CiA 402 objects as Modbus holding registers: where a drive keeps each object (the
// layout, yaml gateway.modbus.layout) and how a value is packed into 16-bit words. Plain
// math, no I/O: the Modbus transport and hil-drive-sim pack and unpack with the same
// functions.
#pragma once

#include "hil/cia402/objects.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hil::gateway::modbus {

/// One CiA 402 object as Modbus holding registers.
struct RegisterObject {
  int address = -1;    ///< first holding register; -1 = the drive has no such object
  int words = 1;       ///< 1 (16 bit) or 2 (32 bit)
  bool is_signed = true;
};

/// Word order of 32-bit objects.
enum class WordOrder { kHighFirst, kLowFirst };

/// The CiA 402 objects of a velocity- or torque-mode drive as a register layout (yaml:
/// gateway.modbus.layout). Defaults: the object index is the register address (a common
/// CiA 402 over Modbus mapping). Vendors differ most for the communication watchdog,
/// which CiA 402 leaves to the bus (see cia402::obj::kCommTimeout): check its address,
/// width and unit (ms here) in the drive's manual.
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
  RegisterObject abort_connection{0x6007, 1, true};  ///< 0x6007 INT16: reaction to a silent master
  RegisterObject comm_timeout{0x100C, 1, false};     ///< communication watchdog, ms (0x100C, see above)
  RegisterObject target_torque{0x6071, 1, true};     ///< 0x6071 INT16, per mille of rated torque (torque mode)
  RegisterObject actual_torque{0x6077, 1, true};     ///< 0x6077 INT16, per mille of rated torque (torque mode)
  /// 0x6076 UINT32, mN m (checked at enable, torque mode): one register by default, as the
  /// index-as-address mapping leaves no room before 0x6077 (up to 65.535 N m).
  RegisterObject rated_torque{0x6076, 1, false};
  WordOrder word_order = WordOrder::kHighFirst;
};

/// Smallest and largest value `o` holds (INT16 [-32768, 32767], UINT32 [0, 4294967295], ...).
std::int64_t min_value(const RegisterObject& o);
std::int64_t max_value(const RegisterObject& o);

/// Words of one value in the layout's word order. nullopt (with *why, "value 40000 does
/// not fit INT16 [-32768, 32767]") when the value does not fit the register.
std::optional<std::vector<std::uint16_t>> encode(const RegisterObject& o, WordOrder order, std::int64_t value,
                                                 std::string* why = nullptr);
/// The value held by `words` (exactly o.words of them) in the given word order.
std::int64_t decode(const RegisterObject& o, WordOrder order, const std::uint16_t* words);

/// A CiA 402 object and where a layout keeps it.
struct NamedObject {
  cia402::Object object;
  const RegisterObject* reg;
  const char* name() const { return object.name; }
};
/// Every object of a layout, in cia402::objects() order.
std::vector<NamedObject> objects(const RegisterLayout& l);
/// Where `l` keeps `o` (address -1 when the drive has no such object).
const RegisterObject& find(const RegisterLayout& l, const cia402::Object& o);
/// The same, to change (`o` one of cia402::objects()).
RegisterObject& find(RegisterLayout& l, const cia402::Object& o);

/// Every problem of a layout (overlapping objects, bad word counts, addresses out of
/// 0..65535, a required object missing), as "OBJECT: what" strings. Empty when good.
std::vector<std::string> check_layout(const RegisterLayout& l);

}  // namespace hil::gateway::modbus
