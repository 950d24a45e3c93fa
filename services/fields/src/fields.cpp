#include "hil/fields/fields.hpp"

#include "hilPubSubTypes.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <exception>
#include <type_traits>
#include <utility>

namespace hil::fields {

namespace {

using eprosima::fastrtps::fixed_string;

// ---- the members of each type, once. A visitor V gets every member in IDL order:
//   v.scalar(name, idl_type, value)          a number, flag or bounded string
//   v.array(name, value)                     double[N]
//   v.sequence(name, value, bound)           sequence<double, bound>
//   v.nested(name, idl_type, prefix, walk)   a struct member; `prefix`: its columns are
//                                            prefixed with its name (the header's are not)

template <class V>
void walk(V& v, const hil::SampleHeader& h) {
  v.scalar("step", "unsigned long long", h.step());
  v.scalar("sim_time_s", "double", h.sim_time_s());
  v.scalar("source_time_ns", "long long", h.source_time_ns());
  v.scalar("source", "string<32>", h.source());
}

template <class V>
void walk(V& v, const hil::RejectCounts& r) {
  v.scalar("not_finite", "unsigned long long", r.not_finite());
  v.scalar("wrong_size", "unsigned long long", r.wrong_size());
  v.scalar("over_limit", "unsigned long long", r.over_limit());
  v.scalar("stale", "unsigned long long", r.stale());
  v.scalar("unexpected_source", "unsigned long long", r.unexpected_source());
  v.scalar("out_of_sequence", "unsigned long long", r.out_of_sequence());
}

template <class V>
void walk(V& v, const hil::Timing& t) {
  v.scalar("p50_s", "double", t.p50_s());
  v.scalar("p99_s", "double", t.p99_s());
  v.scalar("max_s", "double", t.max_s());
  v.scalar("count", "unsigned long long", t.count());
}

template <class V>
void header(V& v, const hil::SampleHeader& h) {
  v.nested("header", "SampleHeader", false, [&](V& w) { walk(w, h); });
}

template <class V>
void walk(V& v, const hil::PlantState& m) {
  header(v, m.header());
  v.array("q_BN", m.q_BN());
  v.array("omega_B_rad_s", m.omega_B_rad_s());
  v.array("h_cluster_B_Nms", m.h_cluster_B_Nms());
  v.sequence("gimbal_angle_rad", m.gimbal_angle_rad(), 16);
  v.sequence("gimbal_rate_rad_s", m.gimbal_rate_rad_s(), 16);
  v.scalar("stepper_angle_rad", "double", m.stepper_angle_rad());
  v.scalar("stepper_rate_rad_s", "double", m.stepper_rate_rad_s());
  v.sequence("wheel_speed_rad_s", m.wheel_speed_rad_s(), 16);
  v.scalar("final_sample", "boolean", m.final_sample());
  v.scalar("measured", "boolean", m.measured());
  v.array("q_BN_meas", m.q_BN_meas());
  v.array("omega_B_meas_rad_s", m.omega_B_meas_rad_s());
}

template <class V>
void walk(V& v, const hil::ActuatorCommand& m) {
  header(v, m.header());
  v.sequence("gimbal_rate_cmd_rad_s", m.gimbal_rate_cmd_rad_s(), 16);
  v.scalar("stepper_rate_cmd_rad_s", "double", m.stepper_rate_cmd_rad_s());
  v.sequence("wheel_speed_cmd_rad_s", m.wheel_speed_cmd_rad_s(), 16);
  v.sequence("gimbal_torque_cmd_Nm", m.gimbal_torque_cmd_Nm(), 16);
}

template <class V>
void walk(V& v, const hil::ActuatorState& m) {
  header(v, m.header());
  v.sequence("gimbal_angle_rad", m.gimbal_angle_rad(), 16);
  v.sequence("gimbal_rate_rad_s", m.gimbal_rate_rad_s(), 16);
  v.scalar("stepper_angle_rad", "double", m.stepper_angle_rad());
  v.scalar("stepper_rate_rad_s", "double", m.stepper_rate_rad_s());
  v.scalar("stepper_microsteps", "long long", m.stepper_microsteps());
  v.sequence("wheel_speed_rad_s", m.wheel_speed_rad_s(), 16);
  v.scalar("fault_bits", "unsigned long", m.fault_bits());
  v.scalar("safe", "boolean", m.safe());
  v.scalar("commands_accepted", "unsigned long long", m.commands_accepted());
  v.nested("rejected", "RejectCounts", true, [&](V& w) { walk(w, m.rejected()); });
  v.scalar("safe_reason", "string<96>", m.safe_reason());
  v.sequence("gimbal_torque_Nm", m.gimbal_torque_Nm(), 16);
}

template <class V>
void walk(V& v, const hil::ControllerStatus& m) {
  header(v, m.header());
  v.array("torque_cmd_B_Nm", m.torque_cmd_B_Nm());
  v.array("attitude_error_B", m.attitude_error_B());
  v.scalar("manipulability_R", "double", m.manipulability_R());
  v.scalar("manipulability_A", "double", m.manipulability_A());
  v.scalar("sigma_min", "double", m.sigma_min());
  v.array("torque_request_B_Nm", m.torque_request_B_Nm());
  v.array("torque_produced_B_Nm", m.torque_produced_B_Nm());
  v.array("singular_direction_B", m.singular_direction_B());
  v.scalar("damping", "double", m.damping());
  v.scalar("command_error_Nm", "double", m.command_error_Nm());
  v.scalar("has_reference", "boolean", m.has_reference());
  v.scalar("reference_error_Nm", "double", m.reference_error_Nm());
  v.sequence("gimbal_accel_cmd_rad_s2", m.gimbal_accel_cmd_rad_s2(), 16);
  v.sequence("gimbal_torque_cmd_Nm", m.gimbal_torque_cmd_Nm(), 16);
  v.scalar("gimbal_rate_saturated", "boolean", m.gimbal_rate_saturated());
  v.scalar("stepper_rate_saturated", "boolean", m.stepper_rate_saturated());
  v.scalar("stepper_angle_limited", "boolean", m.stepper_angle_limited());
  v.scalar("damped_inverse", "boolean", m.damped_inverse());
  v.scalar("invalid_state", "boolean", m.invalid_state());
}

template <class V>
void walk(V& v, const hil::SimClock& m) {
  header(v, m.header());
  v.scalar("time_scale", "double", m.time_scale());
}

template <class V>
void walk(V& v, const hil::AttitudeTarget& m) {
  header(v, m.header());
  v.scalar("t_from_s", "double", m.t_from_s());
  v.array("q_des", m.q_des());
}

template <class V>
void walk(V& v, const hil::EmergencyStop& m) {
  header(v, m.header());
  v.scalar("engaged", "boolean", m.engaged());
  v.scalar("reason", "string<96>", m.reason());
}

template <class V>
void walk(V& v, const hil::Heartbeat& m) {
  header(v, m.header());
  v.scalar("role", "string<32>", m.role());
  v.scalar("pid", "unsigned long", m.pid());
  v.scalar("state", "unsigned long", m.state());
  v.scalar("endpoints_matched", "boolean", m.endpoints_matched());
  v.scalar("last_step", "unsigned long long", m.last_step());
  v.scalar("fault_bits", "unsigned long", m.fault_bits());
  v.scalar("message", "string<128>", m.message());
  v.scalar("host", "string<64>", m.host());
  v.scalar("loop_rate_hz", "double", m.loop_rate_hz());
  v.nested("period", "Timing", true, [&](V& w) { walk(w, m.period()); });
  v.scalar("overruns", "unsigned long long", m.overruns());
  v.scalar("missed_deadlines", "unsigned long long", m.missed_deadlines());
  v.nested("latency", "Timing", true, [&](V& w) { walk(w, m.latency()); });
  v.scalar("set_aside", "unsigned long long", m.set_aside());
  v.scalar("refused", "unsigned long long", m.refused());
  v.scalar("safe", "boolean", m.safe());
  v.scalar("safe_reason", "string<96>", m.safe_reason());
  v.scalar("commands_accepted", "unsigned long long", m.commands_accepted());
  v.nested("rejected", "RejectCounts", true, [&](V& w) { walk(w, m.rejected()); });
  v.scalar("scheduling", "string<128>", m.scheduling());
}

// ---- C++ member types -> kinds and values

template <class X>
struct KindOf;
template <>
struct KindOf<double> {
  static constexpr Kind value = Kind::kReal;
};
template <>
struct KindOf<bool> {
  static constexpr Kind value = Kind::kBool;
};
template <>
struct KindOf<std::int64_t> {
  static constexpr Kind value = Kind::kInt;
};
template <>
struct KindOf<std::uint64_t> {
  static constexpr Kind value = Kind::kUInt;
};
template <>
struct KindOf<std::uint32_t> {
  static constexpr Kind value = Kind::kUInt;
};
template <std::size_t N>
struct KindOf<fixed_string<N>> {
  static constexpr Kind value = Kind::kText;
};

inline Value value_of(double x) { return x; }
inline Value value_of(bool x) { return x; }
inline Value value_of(std::int64_t x) { return x; }
inline Value value_of(std::uint64_t x) { return x; }
inline Value value_of(std::uint32_t x) { return static_cast<std::uint64_t>(x); }
template <std::size_t N>
Value value_of(const fixed_string<N>& s) {
  return s.to_string();
}

// Element suffixes of a fixed array: a 3-vector is x, y, z (every one of ours is a
// vector in a frame); anything else (the scalar-first quaternions) is indexed from 0.
std::string array_suffix(std::size_t n, std::size_t i) {
  if (n == 3) return std::string(1, static_cast<char>('x' + i));
  return std::to_string(i);
}

// ---- visitors

/// Builds a Schema.
class SchemaBuilder {
 public:
  explicit SchemaBuilder(Schema& s) : s_(s) {}
  template <class X>
  void scalar(const char* name, const char*, const X&) {
    add_field(name, Field::Shape::kScalar, KindOf<X>::value, 1);
    s_.columns.push_back({column(name), KindOf<X>::value});
  }
  template <std::size_t N>
  void array(const char* name, const std::array<double, N>&) {
    add_field(name, Field::Shape::kArray, Kind::kReal, N);
    for (std::size_t i = 0; i < N; ++i) s_.columns.push_back({column(name) + "_" + array_suffix(N, i), Kind::kReal});
  }
  void sequence(const char* name, const std::vector<double>&, std::size_t bound) {
    add_field(name, Field::Shape::kSequence, Kind::kReal, 1 + bound);
    s_.columns.push_back({column(name) + "_count", Kind::kUInt});
    for (std::size_t i = 1; i <= bound; ++i) s_.columns.push_back({column(name) + "_" + std::to_string(i), Kind::kReal});
  }
  template <class F>
  void nested(const char* name, const char*, bool prefix, F&& f) {
    const auto saved_path = path_, saved_col = col_;
    path_ += std::string(name) + ".";
    if (prefix) col_ += std::string(name) + "_";
    f(*this);
    path_ = saved_path;
    col_ = saved_col;
  }

 private:
  std::string column(const char* name) const { return col_ + name; }
  void add_field(const char* name, Field::Shape shape, Kind kind, std::size_t width) {
    Field f;
    f.path = path_ + name;
    f.column = column(name);
    f.shape = shape;
    f.kind = kind;
    f.first = s_.columns.size();
    f.width = width;
    s_.fields.push_back(f);
  }
  Schema& s_;
  std::string path_, col_;
};

/// Appends a sample's values.
class ValueWriter {
 public:
  explicit ValueWriter(std::vector<Value>& out) : out_(out) {}
  template <class X>
  void scalar(const char*, const char*, const X& x) {
    out_.push_back(value_of(x));
  }
  template <std::size_t N>
  void array(const char*, const std::array<double, N>& a) {
    for (double x : a) out_.emplace_back(x);
  }
  void sequence(const char*, const std::vector<double>& s, std::size_t bound) {
    out_.emplace_back(static_cast<std::uint64_t>(s.size()));
    // Entries beyond the bound (a writer that ignores it) are counted, not stored.
    for (std::size_t i = 0; i < bound; ++i) {
      if (i < s.size()) out_.emplace_back(s[i]);
      else out_.emplace_back(std::monostate{});
    }
  }
  template <class F>
  void nested(const char*, const char*, bool, F&& f) {
    f(*this);
  }

 private:
  std::vector<Value>& out_;
};

/// Records the structs and their members as IDL spells them.
class IdlLister {
 public:
  using Structs = std::vector<std::pair<std::string, std::vector<Member>>>;
  IdlLister(Structs& out, const std::string& type) : out_(out) { open(type); }
  template <class X>
  void scalar(const char* name, const char* idl, const X&) {
    add(name, idl);
  }
  template <std::size_t N>
  void array(const char* name, const std::array<double, N>&) {
    add(name, "double[" + std::to_string(N) + "]");
  }
  void sequence(const char* name, const std::vector<double>&, std::size_t bound) {
    add(name, "sequence<double," + std::to_string(bound) + ">");
  }
  template <class F>
  void nested(const char* name, const char* type, bool, F&& f) {
    add(name, type);
    const std::size_t saved = at_;
    if (open(type)) f(*this);
    at_ = saved;
  }

 private:
  // Starts listing `type`; false when it was listed already.
  bool open(const std::string& type) {
    for (const auto& s : out_)
      if (s.first == type) return false;
    out_.push_back({type, {}});
    at_ = out_.size() - 1;
    return true;
  }
  void add(const std::string& name, const std::string& type) { out_[at_].second.push_back({name, type}); }
  Structs& out_;
  std::size_t at_ = 0;
};

// ---- the generated PubSubType of each type

template <class T>
struct PubSubOf;
#define HIL_FIELDS_PUBSUB(Type)      \
  template <>                        \
  struct PubSubOf<hil::Type> {       \
    using type = hil::Type##PubSubType; \
  };
HIL_FIELDS_PUBSUB(PlantState)
HIL_FIELDS_PUBSUB(ActuatorCommand)
HIL_FIELDS_PUBSUB(ActuatorState)
HIL_FIELDS_PUBSUB(ControllerStatus)
HIL_FIELDS_PUBSUB(SimClock)
HIL_FIELDS_PUBSUB(AttitudeTarget)
HIL_FIELDS_PUBSUB(EmergencyStop)
HIL_FIELDS_PUBSUB(Heartbeat)
#undef HIL_FIELDS_PUBSUB

template <class T>
typename PubSubOf<T>::type& pubsub() {
  // serialize() and deserialize() keep no state, but the type object is not shared
  // between threads to be safe.
  thread_local typename PubSubOf<T>::type t;
  return t;
}

template <class T>
Schema make_schema() {
  Schema s;
  s.type = pubsub<T>().getName();
  SchemaBuilder b(s);
  const T sample{};
  walk(b, sample);
  return s;
}

// The schemas in Sample's order.
template <std::size_t... I>
std::vector<Schema> all_schemas(std::index_sequence<I...>) {
  return {make_schema<std::variant_alternative_t<I, Sample>>()...};
}
const std::vector<Schema>& schemas() {
  static const std::vector<Schema> s = all_schemas(std::make_index_sequence<std::variant_size_v<Sample>>{});
  return s;
}

template <class T, std::size_t I = 0>
constexpr std::size_t index_of() {
  if constexpr (std::is_same_v<std::variant_alternative_t<I, Sample>, T>) return I;
  else return index_of<T, I + 1>();
}

template <std::size_t I = 0>
std::optional<Sample> deserialize_at(std::size_t index, const std::uint8_t* data, std::size_t size, std::string* why) {
  if constexpr (I < std::variant_size_v<Sample>) {
    if (index == I) {
      std::variant_alternative_t<I, Sample> s;
      if (!deserialize(data, size, s, why)) return std::nullopt;
      return Sample(std::move(s));
    }
    return deserialize_at<I + 1>(index, data, size, why);
  } else {
    return std::nullopt;
  }
}

}  // namespace

const Field* Schema::field(const std::string& name) const {
  for (const auto& f : fields)
    if (f.path == name || f.column == name) return &f;
  const int c = column(name);
  if (c < 0) return nullptr;
  for (const auto& f : fields)
    if (static_cast<std::size_t>(c) >= f.first && static_cast<std::size_t>(c) < f.first + f.width) return &f;
  return nullptr;
}

int Schema::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return static_cast<int>(i);
  return -1;
}

const std::vector<std::string>& type_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& s : schemas()) n.push_back(s.type);
    return n;
  }();
  return names;
}

const Schema* schema(const std::string& type) {
  for (const auto& s : schemas())
    if (s.type == type) return &s;
  return nullptr;
}

template <class T>
const Schema& schema_of() {
  return schemas()[index_of<T>()];
}

template <class T>
std::vector<Value> values(const T& s) {
  std::vector<Value> out;
  out.reserve(schema_of<T>().columns.size());
  ValueWriter w(out);
  walk(w, s);
  return out;
}

template <class T>
std::vector<std::uint8_t> serialize(const T& s) {
  auto& type = pubsub<T>();
  thread_local eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  if (payload.max_size < type.m_typeSize) payload.reserve(type.m_typeSize);
  payload.length = 0;
  if (!type.serialize(const_cast<T*>(&s), &payload)) return {};
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

template <class T>
bool deserialize(const std::uint8_t* data, std::size_t size, T& out, std::string* why) {
  auto& type = pubsub<T>();
  if (size < 4) {
    if (why) *why = "a serialized sample of " + std::to_string(size) + " bytes (expected at least the 4-byte encapsulation)";
    return false;
  }
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    if (type.deserialize(&payload, &out)) return true;
    if (why) *why = std::to_string(size) + " bytes end before the " + type.getName() + " they should hold";
  } catch (const std::exception& e) {
    if (why) *why = std::string("not a ") + type.getName() + ": " + e.what();
  }
  return false;
}

#define HIL_FIELDS_INSTANTIATE(Type)                                                                     \
  template const Schema& schema_of<hil::Type>();                                                         \
  template std::vector<Value> values<hil::Type>(const hil::Type&);                                      \
  template std::vector<std::uint8_t> serialize<hil::Type>(const hil::Type&);                            \
  template bool deserialize<hil::Type>(const std::uint8_t*, std::size_t, hil::Type&, std::string*);
HIL_FIELDS_INSTANTIATE(PlantState)
HIL_FIELDS_INSTANTIATE(ActuatorCommand)
HIL_FIELDS_INSTANTIATE(ActuatorState)
HIL_FIELDS_INSTANTIATE(ControllerStatus)
HIL_FIELDS_INSTANTIATE(SimClock)
HIL_FIELDS_INSTANTIATE(AttitudeTarget)
HIL_FIELDS_INSTANTIATE(EmergencyStop)
HIL_FIELDS_INSTANTIATE(Heartbeat)
#undef HIL_FIELDS_INSTANTIATE

std::optional<Sample> deserialize(const std::string& type, const std::uint8_t* data, std::size_t size, std::string* why) {
  const auto& names = type_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == type) return deserialize_at(i, data, size, why);
  if (why) *why = "'" + type + "' is not a testbed type";
  return std::nullopt;
}

std::vector<Value> values(const Sample& s) {
  return std::visit([](const auto& x) { return values(x); }, s);
}

std::vector<std::uint8_t> serialize(const Sample& s) {
  return std::visit([](const auto& x) { return serialize(x); }, s);
}

const Schema& schema_of(const Sample& s) { return schemas()[s.index()]; }

std::size_t sequence_count(const Field& f, const std::vector<Value>& row) {
  if (f.shape != Field::Shape::kSequence || f.first >= row.size()) return 0;
  const auto* n = std::get_if<std::uint64_t>(&row[f.first]);
  return n ? static_cast<std::size_t>(*n) : 0;
}

std::string field_text(const Field& f, const std::vector<Value>& row) {
  if (f.first + f.width > row.size()) return "";
  if (f.shape == Field::Shape::kScalar) return text(row[f.first]);
  std::size_t from = f.first, n = f.width;
  if (f.shape == Field::Shape::kSequence) {
    from = f.first + 1;
    n = std::min(sequence_count(f, row), f.width - 1);
  }
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + text(row[from + i]);
  if (f.shape == Field::Shape::kSequence && sequence_count(f, row) > n)
    s += ", ... " + std::to_string(sequence_count(f, row) - n) + " more beyond the bound";
  return s + "]";
}

namespace {
template <class T>
void list_idl(IdlLister::Structs& out) {
  const std::string name = pubsub<T>().getName();
  IdlLister l(out, name.substr(name.rfind(':') + 1));
  const T sample{};
  walk(l, sample);
}
template <std::size_t... I>
void list_all(IdlLister::Structs& out, std::index_sequence<I...>) {
  (list_idl<std::variant_alternative_t<I, Sample>>(out), ...);
}
}  // namespace

std::vector<std::pair<std::string, std::vector<Member>>> idl_structs() {
  IdlLister::Structs out;
  list_all(out, std::make_index_sequence<std::variant_size_v<Sample>>{});
  return out;
}

}  // namespace hil::fields
