// A decoded sample as named columns: the values, their kinds and the units the names
// carry. No DDS: the recording, `hil export` and the bus tools share it (the decoding of
// the IDL types into these columns is hil/fields/fields.hpp).
//
// Column names are the IDL member names flattened (docs/recording.md#columns): a 3-vector
// gets _x, _y, _z (`omega_B_rad_s_x`), a quaternion _0.._3 (`q_BN_0`), a bounded sequence
// a count and one column per entry (`gimbal_angle_rad_count`, `gimbal_angle_rad_1` ..
// `gimbal_angle_rad_16`, null beyond the count), a nested struct its prefix
// (`period_p50_s`); the sample header's members keep their own names (`step`,
// `sim_time_s`, `source_time_ns`, `source`). The unit is the name's suffix.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

namespace hil::fields {

enum class Kind : std::uint8_t {
  kReal,  ///< double
  kInt,   ///< signed integer (long long)
  kUInt,  ///< unsigned integer (unsigned long, unsigned long long)
  kBool,  ///< boolean
  kText,  ///< bounded string
};

/// One column's value in one sample: null for a sequence entry beyond the sample's count.
using Value = std::variant<std::monostate, double, std::int64_t, std::uint64_t, bool, std::string>;

struct Column {
  std::string name;  ///< e.g. "omega_B_rad_s_x"
  Kind kind;
  bool operator==(const Column& o) const { return name == o.name && kind == o.kind; }
};

/// The SQL type a column is declared with in a recording ("REAL", "INTEGER", "UNSIGNED
/// BIGINT", "BOOLEAN", "TEXT"): the declared type is how a reader without the IDL (hil
/// export without DDS) knows the kind.
const char* sql_type(Kind k);
/// The kind of a declared SQL type; nullopt for a type no recording declares.
std::optional<Kind> kind_of_sql_type(const std::string& decl);

/// The unit a name carries, from its suffix: "omega_B_rad_s" and "omega_B_rad_s_x" ->
/// "rad/s", "h_cluster_B_Nms" -> "N m s", "source_time_ns" -> "ns"; "" for a name
/// without one (quaternions, counts, flags, manipulability).
std::string unit_of(const std::string& name);

/// For reading: reals with 6 significant digits, true/false, integers, text as it is;
/// "" for null.
std::string text(const Value& v);
/// For files: reals with 17 significant digits (exact round trip), booleans 0/1, text
/// quoted when it holds a comma, quote or newline (RFC 4180); "" for null.
std::string csv_cell(const Value& v);

}  // namespace hil::fields
