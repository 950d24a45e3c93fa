#include "hil/gateway/modbus/registers.hpp"

#include <algorithm>
#include <stdexcept>

namespace hil::gateway::modbus {

std::int64_t min_value(const RegisterObject& o) { return o.is_signed ? -(std::int64_t{1} << (16 * o.words - 1)) : 0; }

std::int64_t max_value(const RegisterObject& o) {
  const int bits = 16 * o.words;
  return o.is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1;
}

std::optional<std::vector<std::uint16_t>> encode(const RegisterObject& o, WordOrder order, std::int64_t value,
                                                 std::string* why) {
  const int bits = 16 * o.words;
  const bool sized = o.words == 1 || o.words == 2;
  const std::int64_t lo = sized ? min_value(o) : 0, hi = sized ? max_value(o) : 0;
  if (!sized || value < lo || value > hi) {
    if (why)
      *why = "value " + std::to_string(value) + " does not fit " + (o.is_signed ? "INT" : "UINT") +
             std::to_string(bits) + " [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return std::nullopt;
  }
  const auto u = static_cast<std::uint32_t>(value);  // two's complement of the low 32 bits
  if (o.words == 1) return std::vector<std::uint16_t>{static_cast<std::uint16_t>(u & 0xFFFFu)};
  const auto high = static_cast<std::uint16_t>(u >> 16), low = static_cast<std::uint16_t>(u & 0xFFFFu);
  if (order == WordOrder::kHighFirst) return std::vector<std::uint16_t>{high, low};
  return std::vector<std::uint16_t>{low, high};
}

std::int64_t decode(const RegisterObject& o, WordOrder order, const std::uint16_t* w) {
  if (o.words == 1) return o.is_signed ? static_cast<std::int16_t>(w[0]) : w[0];
  const std::uint32_t high = order == WordOrder::kHighFirst ? w[0] : w[1];
  const std::uint32_t low = order == WordOrder::kHighFirst ? w[1] : w[0];
  const std::uint32_t u = (high << 16) | low;
  return o.is_signed ? static_cast<std::int64_t>(static_cast<std::int32_t>(u)) : static_cast<std::int64_t>(u);
}

namespace {

// The layout's field for each CiA 402 object.
const RegisterObject* field(const RegisterLayout& l, const cia402::Object& o) {
  namespace ob = cia402::obj;
  if (o == ob::kControlword) return &l.controlword;
  if (o == ob::kStatusword) return &l.statusword;
  if (o == ob::kErrorCode) return &l.error_code;
  if (o == ob::kModesOfOperation) return &l.mode;
  if (o == ob::kTargetVelocity) return &l.target_velocity;
  if (o == ob::kPositionActual) return &l.actual_position;
  if (o == ob::kVelocityActual) return &l.actual_velocity;
  if (o == ob::kPositionDemand) return &l.demand_position;
  if (o == ob::kSoftwareLimitMin) return &l.limit_min;
  if (o == ob::kSoftwareLimitMax) return &l.limit_max;
  if (o == ob::kAbortConnection) return &l.abort_connection;
  if (o == ob::kCommTimeout) return &l.comm_timeout;
  if (o == ob::kTargetTorque) return &l.target_torque;
  if (o == ob::kTorqueActual) return &l.actual_torque;
  if (o == ob::kMotorRatedTorque) return &l.rated_torque;
  return nullptr;
}

}  // namespace

std::vector<NamedObject> objects(const RegisterLayout& l) {
  std::vector<NamedObject> out;
  for (const auto& o : cia402::objects()) out.push_back({o, field(l, o)});
  return out;
}

const RegisterObject& find(const RegisterLayout& l, const cia402::Object& o) {
  static const RegisterObject none{};
  const RegisterObject* r = field(l, o);
  return r ? *r : none;
}

RegisterObject& find(RegisterLayout& l, const cia402::Object& o) {
  const RegisterObject* r = field(l, o);
  if (!r) throw std::logic_error(std::string("hil::gateway::modbus: no layout field for ") + o.name);
  return *const_cast<RegisterObject*>(r);  // a field of `l`, which is not const here
}

std::vector<std::string> check_layout(const RegisterLayout& l) {
  std::vector<std::string> out;
  const auto all = objects(l);
  for (const auto& a : all) {
    const RegisterObject& o = *a.reg;
    if (o.address < 0) continue;
    if (o.words != 1 && o.words != 2)
      out.push_back(std::string(a.name()) + ": expected words 1 or 2, got " + std::to_string(o.words));
    if (o.address + o.words - 1 > 0xFFFF)
      out.push_back(std::string(a.name()) + ": expected an address in [0, 65535], got " + std::to_string(o.address));
  }
  // Every drive needs these (the stepper runs in velocity mode); the rest are optional
  // (-1), torque mode's objects are required by its check (params.cpp).
  namespace ob = cia402::obj;
  for (const auto& o : {ob::kControlword, ob::kStatusword, ob::kTargetVelocity, ob::kPositionActual})
    if (find(l, o).address < 0) out.push_back(std::string(o.name) + ": expected an address, got none");
  if ((l.limit_min.address < 0) != (l.limit_max.address < 0))
    out.push_back("limit_min: expected limit_min and limit_max both or neither, got only " +
                  std::string(l.limit_min.address < 0 ? "limit_max" : "limit_min"));
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j) {
      const RegisterObject &a = *all[i].reg, &b = *all[j].reg;
      if (a.address < 0 || b.address < 0) continue;
      if (a.address < b.address + b.words && b.address < a.address + a.words)
        out.push_back(std::string(all[i].name()) + ": overlaps " + all[j].name() + " at " + std::to_string(a.address));
    }
  return out;
}

}  // namespace hil::gateway::modbus
