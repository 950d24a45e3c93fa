#include "hil/fields/columns.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hil::fields {

const char* sql_type(Kind k) {
  switch (k) {
    case Kind::kReal: return "REAL";
    case Kind::kInt: return "INTEGER";
    case Kind::kUInt: return "UNSIGNED BIGINT";
    case Kind::kBool: return "BOOLEAN";
    case Kind::kText: return "TEXT";
  }
  return "?";
}

std::optional<Kind> kind_of_sql_type(const std::string& decl) {
  for (Kind k : {Kind::kReal, Kind::kInt, Kind::kUInt, Kind::kBool, Kind::kText})
    if (decl == sql_type(k)) return k;
  return std::nullopt;
}

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The name without an element suffix (_x, _y, _z, _0.._16, _count).
std::string base_of(const std::string& name) {
  const auto cut = name.rfind('_');
  if (cut == std::string::npos) return name;
  const std::string tail = name.substr(cut + 1);
  bool digits = !tail.empty();
  for (char c : tail) digits = digits && c >= '0' && c <= '9';
  if (tail == "x" || tail == "y" || tail == "z" || tail == "count" || digits) return name.substr(0, cut);
  return name;
}

}  // namespace

std::string unit_of(const std::string& name) {
  // Longest suffix first: _rad_s2 before _rad_s before _s.
  static const std::pair<const char*, const char*> kUnits[] = {
      {"_rad_s2", "rad/s^2"}, {"_rad_s", "rad/s"}, {"_rad", "rad"}, {"_Nms", "N m s"},
      {"_Nm", "N m"},         {"_ns", "ns"},       {"_hz", "Hz"},   {"_s", "s"},
  };
  for (const std::string& n : {name, base_of(name)})
    for (const auto& [suffix, unit] : kUnits)
      if (ends_with(n, suffix)) return unit;
  return "";
}

std::string text(const Value& v) {
  struct {
    std::string operator()(std::monostate) const { return ""; }
    std::string operator()(double x) const {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", x);
      return b;
    }
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(std::uint64_t x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& s) const { return s; }
  } f;
  return std::visit(f, v);
}

std::string csv_cell(const Value& v) {
  struct {
    std::string operator()(std::monostate) const { return ""; }
    std::string operator()(double x) const {
      if (std::isnan(x)) return "nan";
      if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
      // The shortest text that reads back as the same double (0.05, not 0.050000000000000003).
      char b[32];
      for (int prec = 15; prec <= 17; ++prec) {
        std::snprintf(b, sizeof b, "%.*g", prec, x);
        if (std::strtod(b, nullptr) == x) break;
      }
      return b;
    }
    std::string operator()(std::int64_t x) const { return std::to_string(x); }
    std::string operator()(std::uint64_t x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "1" : "0"; }
    std::string operator()(const std::string& s) const {
      if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
      std::string q = "\"";
      for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
      return q + "\"";
    }
  } f;
  return std::visit(f, v);
}

}  // namespace hil::fields
