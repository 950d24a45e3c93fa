// The decoder of the topic types: hand-built samples with a distinct value in every member
// land each value in its named column; sequences of 0..16 entries; the serialized bytes
// round-trip; and the members the decoder walks are exactly those of idl/hil.idl, so a
// field added to the IDL and not to the decoder fails here.
#include "hil/fields/fields.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace {

using hil::fields::Field;
using hil::fields::Kind;
using hil::fields::Schema;
using hil::fields::Value;

// ---- idl/hil.idl, parsed just enough: every struct and its members (name, type).

std::string normalized(std::string t) {
  t = std::regex_replace(t, std::regex("\\s+"), " ");
  t = std::regex_replace(t, std::regex(" ?([<>,\\[\\]]) ?"), "$1");
  while (!t.empty() && t.front() == ' ') t.erase(t.begin());
  while (!t.empty() && t.back() == ' ') t.pop_back();
  return t;
}

std::vector<std::pair<std::string, std::vector<hil::fields::Member>>> parse_idl(const std::string& file) {
  std::ifstream f(file);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = std::regex_replace(ss.str(), std::regex("//[^\n]*"), "");
  std::vector<std::pair<std::string, std::vector<hil::fields::Member>>> out;
  const std::regex st("struct\\s+(\\w+)\\s*\\{([^}]*)\\}");
  for (std::sregex_iterator it(text.begin(), text.end(), st), end; it != end; ++it) {
    std::vector<hil::fields::Member> members;
    std::stringstream body((*it)[2].str());
    std::string decl;
    while (std::getline(body, decl, ';')) {
      decl = std::regex_replace(decl, std::regex("\\s+"), " ");
      if (normalized(decl).empty()) continue;
      std::smatch m;
      // "TYPE NAME" or "TYPE NAME[N]": the dimensions belong to the type ("double[3]").
      if (!std::regex_match(decl, m, std::regex(" ?(.*[^ ]) (\\w+) ?((\\[ ?\\d+ ?\\] ?)*) ?"))) {
        ADD_FAILURE() << "cannot read the member '" << decl << "'";
        continue;
      }
      members.push_back({m[2].str(), normalized(m[1].str() + m[3].str())});
    }
    out.push_back({(*it)[1].str(), members});
  }
  return out;
}

TEST(Fields, TheDecoderWalksEveryMemberOfEveryStructInTheIdl) {
  const auto idl = parse_idl(std::string(HIL_SOURCE_DIR) + "/idl/hil.idl");
  ASSERT_GE(idl.size(), 10u) << "idl/hil.idl not parsed";
  const auto walked = hil::fields::idl_structs();
  std::map<std::string, std::vector<hil::fields::Member>> by_name(walked.begin(), walked.end());
  for (const auto& [name, members] : idl) {
    const auto it = by_name.find(name);
    ASSERT_NE(it, by_name.end()) << "struct " << name << " of idl/hil.idl is not decoded (services/fields/src/fields.cpp)";
    std::string want, got;
    for (const auto& m : members) want += m.type + " " + m.name + "; ";
    for (const auto& m : it->second) got += m.type + " " + m.name + "; ";
    EXPECT_EQ(got, want) << "struct " << name << ": the decoder's members differ from idl/hil.idl";
  }
  EXPECT_EQ(walked.size(), idl.size()) << "the decoder walks a struct idl/hil.idl does not have";
}

// ---- every column of a hand-built sample

/// Distinct values: the n-th number set is 100 + n (+ 0.25 for reals).
struct Numbers {
  int n = 0;
  double real() { return 100.0 + ++n + 0.25; }
  std::uint64_t uint() { return 100u + static_cast<std::uint64_t>(++n); }
  std::vector<double> seq(std::size_t size) {
    std::vector<double> v;
    for (std::size_t i = 0; i < size; ++i) v.push_back(real());
    return v;
  }
  template <std::size_t N>
  std::array<double, N> arr() {
    std::array<double, N> a{};
    for (auto& x : a) x = real();
    return a;
  }
};

/// The expected value of every column by name, built beside the sample.
using Expected = std::map<std::string, Value>;

void header(hil::SampleHeader& h, Numbers& n, Expected& e, const std::string& source) {
  h.step(n.uint());
  h.sim_time_s(n.real());
  h.source_time_ns(1700000000123456789LL);
  h.source(source);
  e["step"] = h.step();
  e["sim_time_s"] = h.sim_time_s();
  e["source_time_ns"] = std::int64_t{1700000000123456789LL};
  e["source"] = source;
}

void arr(Expected& e, const std::string& name, const double* a, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    e[name + "_" + (n == 3 ? std::string(1, static_cast<char>('x' + i)) : std::to_string(i))] = a[i];
}

void seq(Expected& e, const std::string& name, const std::vector<double>& s) {
  e[name + "_count"] = static_cast<std::uint64_t>(s.size());
  for (std::size_t i = 1; i <= 16; ++i)
    e[name + "_" + std::to_string(i)] = i <= s.size() ? Value(s[i - 1]) : Value(std::monostate{});
}

void rejects(hil::RejectCounts& r, Numbers& n, Expected& e) {
  r.not_finite(n.uint());
  r.wrong_size(n.uint());
  r.over_limit(n.uint());
  r.stale(n.uint());
  r.unexpected_source(n.uint());
  r.out_of_sequence(n.uint());
  e["rejected_not_finite"] = r.not_finite();
  e["rejected_wrong_size"] = r.wrong_size();
  e["rejected_over_limit"] = r.over_limit();
  e["rejected_stale"] = r.stale();
  e["rejected_unexpected_source"] = r.unexpected_source();
  e["rejected_out_of_sequence"] = r.out_of_sequence();
}

void timing(hil::Timing& t, Numbers& n, Expected& e, const std::string& p) {
  t.p50_s(n.real());
  t.p99_s(n.real());
  t.max_s(n.real());
  t.count(n.uint());
  e[p + "_p50_s"] = t.p50_s();
  e[p + "_p99_s"] = t.p99_s();
  e[p + "_max_s"] = t.max_s();
  e[p + "_count"] = t.count();
}

template <class T>
void expect_columns(const T& sample, const Expected& e) {
  const Schema& s = hil::fields::schema_of<T>();
  const auto v = hil::fields::values(sample);
  ASSERT_EQ(v.size(), s.columns.size());
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.columns.size(); ++i) {
    const auto& c = s.columns[i];
    EXPECT_TRUE(names.insert(c.name).second) << s.type << ": column " << c.name << " twice";
    const auto it = e.find(c.name);
    if (it == e.end()) {
      ADD_FAILURE() << s.type << ": column " << c.name << " has no expected value";
      continue;
    }
    EXPECT_EQ(v[i], it->second) << s.type << "." << c.name << " = " << hil::fields::text(v[i]) << ", expected "
                                << hil::fields::text(it->second);
    if (!std::holds_alternative<std::monostate>(v[i])) {
      const Kind k = std::holds_alternative<double>(v[i])          ? Kind::kReal
                     : std::holds_alternative<std::int64_t>(v[i])  ? Kind::kInt
                     : std::holds_alternative<std::uint64_t>(v[i]) ? Kind::kUInt
                     : std::holds_alternative<bool>(v[i])          ? Kind::kBool
                                                                   : Kind::kText;
      EXPECT_EQ(k, c.kind) << s.type << "." << c.name << ": the value's kind differs from its column's";
    }
  }
  for (const auto& [name, value] : e) EXPECT_TRUE(names.count(name)) << s.type << ": no column " << name;
  // The recorder adds its own columns beside these.
  for (const char* own : {"seq", "receive_time_ns", "writer", "sample"}) EXPECT_FALSE(names.count(own)) << own;
}

TEST(Fields, EveryPlantStateMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::PlantState m;
  header(m.header(), n, e, "plant");
  m.q_BN(n.arr<4>());
  m.omega_B_rad_s(n.arr<3>());
  m.h_cluster_B_Nms(n.arr<3>());
  m.gimbal_angle_rad(n.seq(4));
  m.gimbal_rate_rad_s(n.seq(4));
  m.stepper_angle_rad(n.real());
  m.stepper_rate_rad_s(n.real());
  m.wheel_speed_rad_s(n.seq(4));
  m.final_sample(true);
  m.measured(false);
  m.q_BN_meas(n.arr<4>());
  m.omega_B_meas_rad_s(n.arr<3>());
  arr(e, "q_BN", m.q_BN().data(), 4);
  arr(e, "omega_B_rad_s", m.omega_B_rad_s().data(), 3);
  arr(e, "h_cluster_B_Nms", m.h_cluster_B_Nms().data(), 3);
  seq(e, "gimbal_angle_rad", m.gimbal_angle_rad());
  seq(e, "gimbal_rate_rad_s", m.gimbal_rate_rad_s());
  e["stepper_angle_rad"] = m.stepper_angle_rad();
  e["stepper_rate_rad_s"] = m.stepper_rate_rad_s();
  seq(e, "wheel_speed_rad_s", m.wheel_speed_rad_s());
  e["final_sample"] = true;
  e["measured"] = false;
  arr(e, "q_BN_meas", m.q_BN_meas().data(), 4);
  arr(e, "omega_B_meas_rad_s", m.omega_B_meas_rad_s().data(), 3);
  expect_columns(m, e);
  // The example names of the issue.
  const Schema& s = hil::fields::schema_of<hil::PlantState>();
  EXPECT_GE(s.column("omega_B_rad_s_x"), 0);
  EXPECT_GE(s.column("gimbal_angle_rad_1"), 0);
  EXPECT_GE(s.column("gimbal_angle_rad_16"), 0);
  EXPECT_LT(s.column("gimbal_angle_rad_17"), 0);
}

TEST(Fields, EveryActuatorCommandMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::ActuatorCommand m;
  header(m.header(), n, e, "controller");
  m.gimbal_rate_cmd_rad_s(n.seq(4));
  m.stepper_rate_cmd_rad_s(n.real());
  m.wheel_speed_cmd_rad_s(n.seq(0));
  m.gimbal_torque_cmd_Nm(n.seq(16));
  seq(e, "gimbal_rate_cmd_rad_s", m.gimbal_rate_cmd_rad_s());
  e["stepper_rate_cmd_rad_s"] = m.stepper_rate_cmd_rad_s();
  seq(e, "wheel_speed_cmd_rad_s", m.wheel_speed_cmd_rad_s());
  seq(e, "gimbal_torque_cmd_Nm", m.gimbal_torque_cmd_Nm());
  expect_columns(m, e);
}

TEST(Fields, EveryActuatorStateMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::ActuatorState m;
  header(m.header(), n, e, "gateway");
  m.gimbal_angle_rad(n.seq(3));
  m.gimbal_rate_rad_s(n.seq(3));
  m.stepper_angle_rad(n.real());
  m.stepper_rate_rad_s(n.real());
  m.stepper_microsteps(-4242);
  m.wheel_speed_rad_s(n.seq(3));
  m.fault_bits(0x21);
  m.safe(true);
  m.commands_accepted(n.uint());
  rejects(m.rejected(), n, e);
  m.safe_reason("e-stop: cable, loose (operator-1)");
  m.gimbal_torque_Nm(n.seq(1));
  seq(e, "gimbal_angle_rad", m.gimbal_angle_rad());
  seq(e, "gimbal_rate_rad_s", m.gimbal_rate_rad_s());
  e["stepper_angle_rad"] = m.stepper_angle_rad();
  e["stepper_rate_rad_s"] = m.stepper_rate_rad_s();
  e["stepper_microsteps"] = std::int64_t{-4242};
  seq(e, "wheel_speed_rad_s", m.wheel_speed_rad_s());
  e["fault_bits"] = std::uint64_t{0x21};
  e["safe"] = true;
  e["commands_accepted"] = m.commands_accepted();
  e["safe_reason"] = std::string("e-stop: cable, loose (operator-1)");
  seq(e, "gimbal_torque_Nm", m.gimbal_torque_Nm());
  expect_columns(m, e);
}

TEST(Fields, EveryControllerStatusMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::ControllerStatus m;
  header(m.header(), n, e, "controller");
  m.torque_cmd_B_Nm(n.arr<3>());
  m.attitude_error_B(n.arr<3>());
  m.manipulability_R(n.real());
  m.manipulability_A(n.real());
  m.sigma_min(n.real());
  m.torque_request_B_Nm(n.arr<3>());
  m.torque_produced_B_Nm(n.arr<3>());
  m.singular_direction_B(n.arr<3>());
  m.damping(n.real());
  m.command_error_Nm(n.real());
  m.has_reference(true);
  m.reference_error_Nm(n.real());
  m.gimbal_accel_cmd_rad_s2(n.seq(4));
  m.gimbal_torque_cmd_Nm(n.seq(4));
  m.gimbal_rate_saturated(true);
  m.stepper_rate_saturated(false);
  m.stepper_angle_limited(true);
  m.damped_inverse(false);
  m.invalid_state(true);
  arr(e, "torque_cmd_B_Nm", m.torque_cmd_B_Nm().data(), 3);
  arr(e, "attitude_error_B", m.attitude_error_B().data(), 3);
  e["manipulability_R"] = m.manipulability_R();
  e["manipulability_A"] = m.manipulability_A();
  e["sigma_min"] = m.sigma_min();
  arr(e, "torque_request_B_Nm", m.torque_request_B_Nm().data(), 3);
  arr(e, "torque_produced_B_Nm", m.torque_produced_B_Nm().data(), 3);
  arr(e, "singular_direction_B", m.singular_direction_B().data(), 3);
  e["damping"] = m.damping();
  e["command_error_Nm"] = m.command_error_Nm();
  e["has_reference"] = true;
  e["reference_error_Nm"] = m.reference_error_Nm();
  seq(e, "gimbal_accel_cmd_rad_s2", m.gimbal_accel_cmd_rad_s2());
  seq(e, "gimbal_torque_cmd_Nm", m.gimbal_torque_cmd_Nm());
  e["gimbal_rate_saturated"] = true;
  e["stepper_rate_saturated"] = false;
  e["stepper_angle_limited"] = true;
  e["damped_inverse"] = false;
  e["invalid_state"] = true;
  expect_columns(m, e);
}

TEST(Fields, EveryOperatorSampleMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::AttitudeTarget t;
  header(t.header(), n, e, "operator-7");
  t.t_from_s(n.real());
  t.q_des(n.arr<4>());
  e["t_from_s"] = t.t_from_s();
  arr(e, "q_des", t.q_des().data(), 4);
  expect_columns(t, e);

  Expected f;
  hil::EmergencyStop s;
  header(s.header(), n, f, "operator-7");
  s.engaged(true);
  s.reason("cable \"A\" loose");
  f["engaged"] = true;
  f["reason"] = std::string("cable \"A\" loose");
  expect_columns(s, f);
}

TEST(Fields, EverySimClockMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::SimClock c;
  header(c.header(), n, e, "plant");
  c.time_scale(n.real());
  e["time_scale"] = c.time_scale();
  expect_columns(c, e);
}

TEST(Fields, EveryHeartbeatMemberLandsInItsColumn) {
  Numbers n;
  Expected e;
  hil::Heartbeat m;
  header(m.header(), n, e, "gateway");
  m.role("gateway");
  m.pid(4711);
  m.state(2);
  m.endpoints_matched(true);
  m.last_step(n.uint());
  m.fault_bits(0x200);
  m.message("SAFE: watchdog");
  m.host("lab2");
  m.loop_rate_hz(n.real());
  timing(m.period(), n, e, "period");
  m.overruns(n.uint());
  m.missed_deadlines(n.uint());
  timing(m.latency(), n, e, "latency");
  m.set_aside(n.uint());
  m.refused(n.uint());
  m.safe(true);
  m.safe_reason("watchdog: no valid command for 0.1 s");
  m.commands_accepted(n.uint());
  rejects(m.rejected(), n, e);
  m.scheduling("memory locked, SCHED_FIFO 50, 11 other threads SCHED_FIFO 49");
  e["role"] = std::string("gateway");
  e["pid"] = std::uint64_t{4711};
  e["state"] = std::uint64_t{2};
  e["endpoints_matched"] = true;
  e["last_step"] = m.last_step();
  e["fault_bits"] = std::uint64_t{0x200};
  e["message"] = std::string("SAFE: watchdog");
  e["host"] = std::string("lab2");
  e["loop_rate_hz"] = m.loop_rate_hz();
  e["overruns"] = m.overruns();
  e["missed_deadlines"] = m.missed_deadlines();
  e["set_aside"] = m.set_aside();
  e["refused"] = m.refused();
  e["safe"] = true;
  e["safe_reason"] = std::string("watchdog: no valid command for 0.1 s");
  e["commands_accepted"] = m.commands_accepted();
  e["scheduling"] = std::string("memory locked, SCHED_FIFO 50, 11 other threads SCHED_FIFO 49");
  expect_columns(m, e);
}

TEST(Fields, SequencesOfZeroToSixteenEntries) {
  const Schema& s = hil::fields::schema_of<hil::PlantState>();
  const Field* f = s.field("gimbal_angle_rad");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->shape, Field::Shape::kSequence);
  EXPECT_EQ(f->width, 17u);
  for (std::size_t n = 0; n <= 16; ++n) {
    hil::PlantState m;
    std::vector<double> g;
    for (std::size_t i = 0; i < n; ++i) g.push_back(0.5 * static_cast<double>(i) - 1.0);
    m.gimbal_angle_rad(g);
    const auto v = hil::fields::values(m);
    EXPECT_EQ(v[f->first], Value(static_cast<std::uint64_t>(n)));
    for (std::size_t i = 0; i < 16; ++i) {
      const Value want = i < n ? Value(g[i]) : Value(std::monostate{});
      EXPECT_EQ(v[f->first + 1 + i], want) << "n " << n << ", entry " << i + 1;
    }
    EXPECT_EQ(hil::fields::sequence_count(*f, v), n);
    std::string text = "[";
    for (std::size_t i = 0; i < n; ++i) text += (i ? ", " : "") + hil::fields::text(g[i]);
    EXPECT_EQ(hil::fields::field_text(*f, v), text + "]");
    // The bytes carry the same n entries back.
    const auto bytes = hil::fields::serialize(m);
    hil::PlantState back;
    ASSERT_TRUE(hil::fields::deserialize(bytes.data(), bytes.size(), back));
    EXPECT_EQ(back.gimbal_angle_rad(), g);
  }
}

TEST(Fields, ASequenceBeyondItsBoundIsCountedNotStored) {
  hil::ActuatorCommand m;
  m.gimbal_rate_cmd_rad_s(std::vector<double>(18, 0.5));
  const auto v = hil::fields::values(m);
  const Schema& s = hil::fields::schema_of<hil::ActuatorCommand>();
  const Field* f = s.field("gimbal_rate_cmd_rad_s");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(v[f->first], Value(std::uint64_t{18}));
  EXPECT_EQ(v.size(), s.columns.size());
  EXPECT_NE(hil::fields::field_text(*f, v).find("2 more beyond the bound"), std::string::npos);
}

TEST(Fields, FieldsAreFoundByPathColumnOrOneOfTheirColumns) {
  const Schema& hb = hil::fields::schema_of<hil::Heartbeat>();
  ASSERT_NE(hb.field("period.p50_s"), nullptr);
  EXPECT_EQ(hb.field("period.p50_s"), hb.field("period_p50_s"));
  EXPECT_EQ(hb.field("header.step"), hb.field("step"));
  const Schema& ps = hil::fields::schema_of<hil::PlantState>();
  ASSERT_NE(ps.field("omega_B_rad_s_y"), nullptr);
  EXPECT_EQ(ps.field("omega_B_rad_s_y")->path, "omega_B_rad_s");
  EXPECT_EQ(ps.field("gimbal_angle_rad_count")->path, "gimbal_angle_rad");
  EXPECT_EQ(ps.field("omega"), nullptr);
  EXPECT_EQ(ps.column("nope"), -1);
}

TEST(Fields, SamplesRoundTripThroughTheirBytesByTypeName) {
  hil::ActuatorState m;
  m.header().step(412);
  m.header().source("gateway");
  m.gimbal_angle_rad({0.1, 0.2, 0.3, 0.4});
  m.safe(true);
  m.safe_reason("e-stop");
  const auto bytes = hil::fields::serialize(m);
  ASSERT_GE(bytes.size(), 8u);
  // XCDR1, little-endian: the encapsulation header of every sample on the wire.
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);
  std::string why;
  const auto back = hil::fields::deserialize("hil::ActuatorState", bytes.data(), bytes.size(), &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(hil::fields::schema_of(*back).type, "hil::ActuatorState");
  EXPECT_EQ(hil::fields::values(*back), hil::fields::values(m));
  EXPECT_EQ(hil::fields::serialize(*back), bytes);

  // Cut short: refused with a reason, never a crash.
  EXPECT_FALSE(hil::fields::deserialize("hil::ActuatorState", bytes.data(), bytes.size() / 2, &why));
  EXPECT_NE(why, "");
  EXPECT_FALSE(hil::fields::deserialize("hil::ActuatorState", bytes.data(), 2, &why));
  EXPECT_NE(why.find("2 bytes"), std::string::npos) << why;
  EXPECT_FALSE(hil::fields::deserialize("hil::Nope", bytes.data(), bytes.size(), &why));
  EXPECT_NE(why.find("not a testbed type"), std::string::npos) << why;
}

TEST(Fields, EveryTypeHasASchemaByName) {
  ASSERT_EQ(hil::fields::type_names().size(), 8u);
  for (const auto& t : hil::fields::type_names()) {
    const Schema* s = hil::fields::schema(t);
    ASSERT_NE(s, nullptr) << t;
    EXPECT_EQ(s->type, t);
    EXPECT_EQ(s->columns[0].name, "step") << t << ": the header comes first";
  }
  EXPECT_EQ(hil::fields::schema("hil::Nope"), nullptr);
}

TEST(Columns, UnitsComeFromTheNames) {
  using hil::fields::unit_of;
  EXPECT_EQ(unit_of("omega_B_rad_s_x"), "rad/s");
  EXPECT_EQ(unit_of("omega_B_rad_s"), "rad/s");
  EXPECT_EQ(unit_of("gimbal_angle_rad_12"), "rad");
  EXPECT_EQ(unit_of("gimbal_accel_cmd_rad_s2_3"), "rad/s^2");
  EXPECT_EQ(unit_of("h_cluster_B_Nms_z"), "N m s");
  EXPECT_EQ(unit_of("torque_cmd_B_Nm_y"), "N m");
  EXPECT_EQ(unit_of("source_time_ns"), "ns");
  EXPECT_EQ(unit_of("sim_time_s"), "s");
  EXPECT_EQ(unit_of("period_p99_s"), "s");
  EXPECT_EQ(unit_of("loop_rate_hz"), "Hz");
  EXPECT_EQ(unit_of("q_BN_0"), "");
  EXPECT_EQ(unit_of("gimbal_angle_rad_count"), "rad") << "the count column belongs to its field";
  EXPECT_EQ(unit_of("overruns"), "");
  EXPECT_EQ(unit_of("final_sample"), "");
}

TEST(Columns, CsvCellsRoundTripAndQuote) {
  using hil::fields::csv_cell;
  EXPECT_EQ(std::stod(csv_cell(0.1)), 0.1);
  EXPECT_EQ(csv_cell(true), "1");
  EXPECT_EQ(csv_cell(std::monostate{}), "");
  EXPECT_EQ(csv_cell(std::string("a,b")), "\"a,b\"");
  EXPECT_EQ(csv_cell(std::string("say \"hi\"")), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_cell(std::int64_t{-3}), "-3");
  EXPECT_EQ(hil::fields::kind_of_sql_type(hil::fields::sql_type(Kind::kUInt)), Kind::kUInt);
  EXPECT_FALSE(hil::fields::kind_of_sql_type("BLOB"));
}

}  // namespace
