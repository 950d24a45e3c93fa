#include "hil/gateway/registers.hpp"

#include <algorithm>

namespace hil::gateway {

std::optional<std::vector<std::uint16_t>> encode(const RegisterObject& o, WordOrder order, std::int64_t value,
                                                 std::string* why) {
  const int bits = 16 * o.words;
  const std::int64_t lo = o.is_signed ? -(std::int64_t{1} << (bits - 1)) : 0;
  const std::int64_t hi = o.is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1;
  if ((o.words != 1 && o.words != 2) || value < lo || value > hi) {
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

std::vector<NamedObject> objects(const RegisterLayout& l) {
  return {{"controlword", &l.controlword},         {"statusword", &l.statusword},
          {"error_code", &l.error_code},           {"mode", &l.mode},
          {"target_velocity", &l.target_velocity}, {"actual_position", &l.actual_position},
          {"actual_velocity", &l.actual_velocity}, {"demand_position", &l.demand_position},
          {"limit_min", &l.limit_min},             {"limit_max", &l.limit_max}};
}

std::vector<std::string> check_layout(const RegisterLayout& l) {
  std::vector<std::string> out;
  const auto all = objects(l);
  for (const auto& a : all) {
    const RegisterObject& o = *a.object;
    if (o.address < 0) continue;
    if (o.words != 1 && o.words != 2)
      out.push_back(std::string(a.name) + ": expected words 1 or 2, got " + std::to_string(o.words));
    if (o.address + o.words - 1 > 0xFFFF)
      out.push_back(std::string(a.name) + ": expected an address in [0, 65535], got " + std::to_string(o.address));
  }
  // Every velocity-mode drive needs these; the rest are optional (-1).
  for (const auto& a : {all[0], all[1], all[4], all[5]})
    if (a.object->address < 0) out.push_back(std::string(a.name) + ": expected an address, got none");
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j) {
      const RegisterObject &a = *all[i].object, &b = *all[j].object;
      if (a.address < 0 || b.address < 0) continue;
      if (a.address < b.address + b.words && b.address < a.address + a.words)
        out.push_back(std::string(all[i].name) + ": overlaps " + all[j].name + " at " + std::to_string(a.address));
    }
  return out;
}

}  // namespace hil::gateway
