// Every topic type of the topology flattened to named columns (hil/fields/columns.hpp),
// its values read from an IDL sample, and the sample's serialized CDR bytes (the
// generated PubSubType's serialize, encapsulation header included). Written once, for
// echo, record, play and export; the walk over each type's members is the only place
// that lists them, and a test checks it against idl/hil.idl member by member.
//
// Needs the generated IDL types, not a participant.
#pragma once

#include "hil/fields/columns.hpp"

#include "hil.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace hil::fields {

/// One IDL member as the tools show it: a scalar, a fixed array or a bounded sequence.
struct Field {
  enum class Shape : std::uint8_t { kScalar, kArray, kSequence };
  std::string path;     ///< IDL member path: "header.step", "omega_B_rad_s", "period.p50_s"
  std::string column;   ///< its column (scalar) or the base of its columns: "step", "period_p50_s"
  Shape shape = Shape::kScalar;
  Kind kind = Kind::kReal;
  std::size_t first = 0;  ///< index of its first column (a sequence: its count column)
  std::size_t width = 1;  ///< columns it takes: 1, N, or 1 + bound for a sequence
};

/// The columns of one type, in member order, and the members they come from.
struct Schema {
  std::string type;              ///< "hil::PlantState"
  std::vector<Column> columns;
  std::vector<Field> fields;
  /// The field a name means: its path ("period.p50_s"), its column base ("period_p50_s")
  /// or one of its columns ("omega_B_rad_s_x" gives omega_B_rad_s); nullptr when none.
  const Field* field(const std::string& name) const;
  /// The index of a column by name; -1 when there is none.
  int column(const std::string& name) const;
};

/// Every IDL type of a testbed topic, one alternative each.
using Sample = std::variant<hil::PlantState, hil::ActuatorCommand, hil::ActuatorState, hil::ControllerStatus,
                            hil::SimClock, hil::AttitudeTarget, hil::EmergencyStop, hil::Heartbeat>;

/// "hil::PlantState", ... in the order of Sample's alternatives.
const std::vector<std::string>& type_names();
/// The schema of a type by name; nullptr for a type that is not a testbed type.
const Schema* schema(const std::string& type);
template <class T>
const Schema& schema_of();

/// The values of `s`, one per column of its schema.
template <class T>
std::vector<Value> values(const T& s);
/// The sample serialized as it goes on the wire: CDR with its 4-byte encapsulation header.
template <class T>
std::vector<std::uint8_t> serialize(const T& s);
/// The inverse; false (with the reason) for bytes that are not a T.
template <class T>
bool deserialize(const std::uint8_t* data, std::size_t size, T& out, std::string* why = nullptr);

// The same, for a sample whose type is known by name only.
std::optional<Sample> deserialize(const std::string& type, const std::uint8_t* data, std::size_t size,
                                  std::string* why = nullptr);
std::vector<Value> values(const Sample& s);
std::vector<std::uint8_t> serialize(const Sample& s);
const Schema& schema_of(const Sample& s);

/// A field's values as text: "0.5", "true", "[0.1, 0.2, 0.3]" (a sequence: its entries).
std::string field_text(const Field& f, const std::vector<Value>& row);
/// The entries of a sequence field in a row (its count column says how many).
std::size_t sequence_count(const Field& f, const std::vector<Value>& row);

/// The IDL structs as the decoder walks them: for each struct (outermost first, each
/// once), its members' names and IDL types as idl/hil.idl spells them, with single spaces
/// and none beside < > , [ ] ("double[3]", "sequence<double,16>", "string<32>",
/// "unsigned long long", "SampleHeader").
struct Member {
  std::string name;
  std::string type;
};
std::vector<std::pair<std::string, std::vector<Member>>> idl_structs();

}  // namespace hil::fields
