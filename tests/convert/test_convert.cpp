// hil::convert: every IDL type round-trips core -> IDL -> core bit for bit (and
// through CDR), header fields are filled as documented, and state samples are
// refused with a reason naming the offending field.
#include "hil/convert/convert.hpp"

#include "hilPubSubTypes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace hil;
using hil::convert::from_idl;
using hil::convert::to_idl;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Bitwise equality: distinguishes -0.0 from 0.0 and needs no tolerance.
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

::testing::AssertionResult SameVec(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << "sizes " << a.size() << " vs " << b.size();
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i]))
      return ::testing::AssertionFailure() << "entry " << i << ": " << a[i] << " vs " << b[i];
  return ::testing::AssertionSuccess();
}

/// Values that need all 17 significant digits, or are otherwise awkward.
double awkward(int i) {
  static const double v[] = {1.0 / 3.0, -0.1, 6.02214076e23, -1e-300, 4.9e-324 /* denormal */,
                             std::nextafter(1.0, 2.0), -0.0, 2.718281828459045, -123456.789012345678,
                             1e308, 0.7071067811865476, -2.0 / 7.0};
  return v[static_cast<std::size_t>(i) % (sizeof v / sizeof v[0])];
}

Eigen::VectorXd awkward_vec(int n, int offset) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = (i / 12 % 2 ? -1.0 : 1.0) * awkward(i + offset);  // finite, no overflow
  return v;
}

PlantStateData make_plant(int n) {
  PlantStateData s;
  s.step = 18446744073709551000ull;  // near the top of uint64
  s.t_s = 0.01 * 1234567;
  s.q_BN = Eigen::Vector4d(0.5, -0.5, 0.5, 0.5);  // exactly unit
  s.omega_B = Eigen::Vector3d(awkward(0), awkward(1), awkward(3));
  s.h_cluster_B = Eigen::Vector3d(awkward(4), awkward(5), awkward(6));
  s.gimbal_angle = awkward_vec(n, 0);
  s.gimbal_rate = awkward_vec(n, 3);
  s.stepper_angle = -1.5707963267948966;
  s.stepper_rate = awkward(7);
  s.wheel_speed = Eigen::VectorXd::Constant(n, 1047.2) + awkward_vec(n, 5) * 1e-9;
  s.final_sample = true;
  return s;
}

ActuatorStateData make_actuator(int n) {
  ActuatorStateData s;
  s.step = 987654321012ull;
  s.t_s = 1.0 / 3.0;
  s.gimbal_angle = awkward_vec(n, 1);
  s.gimbal_rate = awkward_vec(n, 2);
  s.stepper_angle = -0.123456789012345678;
  s.stepper_rate = 0.87266462599716477;
  s.stepper_microsteps = -9223372036854775807ll;
  s.wheel_speed = awkward_vec(n, 4);
  s.fault_bits = kFaultWatchdog | kFaultStepperLimit | kFaultEstop;
  s.safe = true;
  s.commands_accepted = 4000000000123ull;
  s.rejected[static_cast<int>(RejectReason::kNotFinite)] = 11;
  s.rejected[static_cast<int>(RejectReason::kWrongSize)] = 22;
  s.rejected[static_cast<int>(RejectReason::kOverLimit)] = 33;
  s.rejected[static_cast<int>(RejectReason::kStale)] = 44;
  return s;
}

/// Torque-driven gimbals on sim drives: applied torques, no measured gimbal motion.
ActuatorStateData make_torque_actuator(int n) {
  ActuatorStateData s = make_actuator(n);
  s.gimbal_angle.resize(0);
  s.gimbal_rate.resize(0);
  s.gimbal_torque = awkward_vec(n, 9) * 1e-2;
  return s;
}

/// Serializes and deserializes through the generated CDR code (what DDS does on the wire).
template <class PubSub, class T>
T cdr_round_trip(const T& in) {
  PubSub ts;
  T copy = in;
  const std::uint32_t size = ts.getSerializedSizeProvider(&copy)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  EXPECT_TRUE(ts.serialize(&copy, &payload));
  T out;
  EXPECT_TRUE(ts.deserialize(&payload, &out));
  return out;
}

void expect_same_plant(const PlantStateData& a, const PlantStateData& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.t_s, b.t_s));
  EXPECT_TRUE(SameVec(a.q_BN, b.q_BN));
  EXPECT_TRUE(SameVec(a.omega_B, b.omega_B));
  EXPECT_TRUE(SameVec(a.h_cluster_B, b.h_cluster_B));
  EXPECT_TRUE(SameVec(a.gimbal_angle, b.gimbal_angle));
  EXPECT_TRUE(SameVec(a.gimbal_rate, b.gimbal_rate));
  EXPECT_TRUE(same_bits(a.stepper_angle, b.stepper_angle));
  EXPECT_TRUE(same_bits(a.stepper_rate, b.stepper_rate));
  EXPECT_TRUE(SameVec(a.wheel_speed, b.wheel_speed));
  EXPECT_EQ(a.final_sample, b.final_sample);
}

void expect_same_actuator(const ActuatorStateData& a, const ActuatorStateData& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.t_s, b.t_s));
  EXPECT_TRUE(SameVec(a.gimbal_angle, b.gimbal_angle));
  EXPECT_TRUE(SameVec(a.gimbal_rate, b.gimbal_rate));
  EXPECT_TRUE(same_bits(a.stepper_angle, b.stepper_angle));
  EXPECT_TRUE(same_bits(a.stepper_rate, b.stepper_rate));
  EXPECT_EQ(a.stepper_microsteps, b.stepper_microsteps);
  EXPECT_TRUE(SameVec(a.wheel_speed, b.wheel_speed));
  EXPECT_TRUE(SameVec(a.gimbal_torque, b.gimbal_torque));
  EXPECT_EQ(a.fault_bits, b.fault_bits);
  EXPECT_EQ(a.safe, b.safe);
  EXPECT_EQ(a.commands_accepted, b.commands_accepted);
  for (int r = 0; r < static_cast<int>(RejectReason::kCount); ++r)
    EXPECT_EQ(a.rejected[r], b.rejected[r]) << "reject reason " << r;
}

/// A status with every field set, the per-gimbal vectors of size n (0: gimbal loop off).
ControllerStatusData make_status(int n) {
  ControllerStatusData s;
  s.step = 1999;
  s.t_s = 19.99;
  s.torque_cmd_B = Eigen::Vector3d(awkward(0), awkward(1), awkward(2));
  s.attitude_error_B = Eigen::Vector3d(awkward(3), awkward(4), awkward(5));
  s.manipulability_R = 0.44597865384321298;
  s.manipulability_A = 1.0 / 7.0;
  s.sigma_min = 3.0e-17;
  s.torque_request_B = Eigen::Vector3d(awkward(6), awkward(7), awkward(8));
  s.torque_produced_B = Eigen::Vector3d(awkward(9), awkward(10), awkward(11));
  s.singular_direction_B = Eigen::Vector3d(0.48, -0.6, 0.64);  // unit, exactly
  s.damping = 1.0e-3 / 3.0;
  s.command_error_Nm = 2.0000000000000004e-4;
  s.has_reference = true;
  s.reference_error_Nm = 0.1 / 7.0;
  s.gimbal_accel_cmd = awkward_vec(n, 1);
  s.gimbal_torque_cmd = awkward_vec(n, 7) * 1e-3;
  s.gimbal_rate_saturated = true;
  s.stepper_rate_saturated = false;
  s.stepper_angle_limited = true;
  s.damped_inverse = false;
  s.invalid_state = true;
  return s;
}

void expect_same_status(const ControllerStatusData& a, const ControllerStatusData& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.t_s, b.t_s));
  EXPECT_TRUE(SameVec(a.torque_cmd_B, b.torque_cmd_B));
  EXPECT_TRUE(SameVec(a.attitude_error_B, b.attitude_error_B));
  EXPECT_TRUE(same_bits(a.manipulability_R, b.manipulability_R));
  EXPECT_TRUE(same_bits(a.manipulability_A, b.manipulability_A));
  EXPECT_TRUE(same_bits(a.sigma_min, b.sigma_min));
  EXPECT_TRUE(SameVec(a.torque_request_B, b.torque_request_B));
  EXPECT_TRUE(SameVec(a.torque_produced_B, b.torque_produced_B));
  EXPECT_TRUE(SameVec(a.singular_direction_B, b.singular_direction_B));
  EXPECT_TRUE(same_bits(a.damping, b.damping));
  EXPECT_TRUE(same_bits(a.command_error_Nm, b.command_error_Nm));
  EXPECT_EQ(a.has_reference, b.has_reference);
  EXPECT_TRUE(same_bits(a.reference_error_Nm, b.reference_error_Nm));
  EXPECT_TRUE(SameVec(a.gimbal_accel_cmd, b.gimbal_accel_cmd));
  EXPECT_TRUE(SameVec(a.gimbal_torque_cmd, b.gimbal_torque_cmd));
  EXPECT_EQ(a.gimbal_rate_saturated, b.gimbal_rate_saturated);
  EXPECT_EQ(a.stepper_rate_saturated, b.stepper_rate_saturated);
  EXPECT_EQ(a.stepper_angle_limited, b.stepper_angle_limited);
  EXPECT_EQ(a.damped_inverse, b.damped_inverse);
  EXPECT_EQ(a.invalid_state, b.invalid_state);
}

class ConvertN : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(convertCmgCounts, ConvertN, ::testing::Values(3, 4, 16));

// ------------------------------------------------------------------ round trips

TEST_P(ConvertN, PlantStateRoundTripIsExact) {
  const int n = GetParam();
  const PlantStateData in = make_plant(n);
  const PlantState m = to_idl(in, "plant");
  // The IDL sample itself carries the values.
  EXPECT_EQ(m.header().step(), in.step);
  EXPECT_TRUE(same_bits(m.header().sim_time_s(), in.t_s));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(same_bits(m.q_BN()[i], in.q_BN[i]));
  ASSERT_EQ(m.gimbal_angle_rad().size(), static_cast<std::size_t>(n));
  ASSERT_EQ(m.gimbal_rate_rad_s().size(), static_cast<std::size_t>(n));
  ASSERT_EQ(m.wheel_speed_rad_s().size(), static_cast<std::size_t>(n));
  EXPECT_TRUE(m.final_sample());

  PlantStateData out;
  std::string why = "untouched";
  ASSERT_TRUE(from_idl(m, out, &why)) << why;
  EXPECT_EQ(why, "untouched");  // no reason written for an accepted sample
  expect_same_plant(in, out);

  // And through the wire encoding (sequence<double, 16> holds N = 16).
  PlantStateData wire;
  ASSERT_TRUE(from_idl(cdr_round_trip<PlantStatePubSubType>(m), wire));
  expect_same_plant(in, wire);
}

TEST(convert, PlantStateFinalSampleFalseSurvives) {
  PlantStateData in = make_plant(4);
  in.final_sample = false;
  PlantStateData out;
  out.final_sample = true;
  ASSERT_TRUE(from_idl(to_idl(in, "plant"), out));
  EXPECT_FALSE(out.final_sample);
}

// A reason longer than its IDL bound (string<96>) arrives cut, and says so with "...";
// one that fits arrives as it was.
TEST(convert, AReasonPastItsBoundIsCutVisibly) {
  ActuatorStateData in = make_actuator(4);
  in.safe = true;
  in.safe_reason = "modbus tcp 127.0.0.1:15143: cannot connect: Connection refused";
  ActuatorStateData out;
  ASSERT_TRUE(from_idl(to_idl(in, "gateway"), out));
  EXPECT_EQ(out.safe_reason, in.safe_reason);
  in.safe_reason = std::string(90, 'a') + "0123456789";  // 100 characters
  ASSERT_TRUE(from_idl(to_idl(in, "gateway"), out));
  EXPECT_EQ(out.safe_reason, std::string(90, 'a') + "012...");
  EXPECT_EQ(out.safe_reason.size(), 96u);
  hil::Heartbeat hb;
  hil::convert::set_bounded(hb.host(), std::string(64, 'h'));
  EXPECT_EQ(hb.host().to_string(), std::string(64, 'h')) << "exactly the bound: not cut";
}

TEST_P(ConvertN, ActuatorCommandRoundTripIsExact) {
  const int n = GetParam();
  ActuatorCommandData in;
  in.step = 77;
  in.t_s = 0.77;
  in.gimbal_rate_cmd = awkward_vec(n, 2);
  in.stepper_rate_cmd = -0.87266462599716477;
  in.wheel_speed_cmd = awkward_vec(n, 6);
  in.gimbal_torque_cmd = awkward_vec(n, 8) * 1e-3;
  const ActuatorCommand m = to_idl(in, "controller");
  EXPECT_EQ(m.header().source().to_string(), "controller");
  ASSERT_EQ(m.gimbal_torque_cmd_Nm().size(), static_cast<std::size_t>(n));
  EXPECT_TRUE(same_bits(m.gimbal_torque_cmd_Nm()[1], in.gimbal_torque_cmd[1]));
  for (const ActuatorCommand& mm : {m, cdr_round_trip<ActuatorCommandPubSubType>(m)}) {
    const ActuatorCommandData out = from_idl(mm);
    EXPECT_EQ(out.step, in.step);
    EXPECT_TRUE(same_bits(out.t_s, in.t_s));
    EXPECT_TRUE(SameVec(out.gimbal_rate_cmd, in.gimbal_rate_cmd));
    EXPECT_TRUE(same_bits(out.stepper_rate_cmd, in.stepper_rate_cmd));
    EXPECT_TRUE(SameVec(out.wheel_speed_cmd, in.wheel_speed_cmd));
    EXPECT_TRUE(SameVec(out.gimbal_torque_cmd, in.gimbal_torque_cmd));
  }
}

TEST(convert, ActuatorCommandEmptyWheelSpeedsStayEmpty) {
  ActuatorCommandData in;
  in.gimbal_rate_cmd = awkward_vec(4, 0);
  const ActuatorCommandData out = from_idl(to_idl(in, "controller"));
  EXPECT_EQ(out.wheel_speed_cmd.size(), 0);
  EXPECT_EQ(out.gimbal_torque_cmd.size(), 0);  // rate-driven gimbals: no torques
  EXPECT_TRUE(SameVec(out.gimbal_rate_cmd, in.gimbal_rate_cmd));
}

TEST(convert, ActuatorCommandCopiesNonFiniteAndOddSizesUnchanged) {
  // The gateway core validates commands and counts each rejection by reason, so
  // the conversion must not filter or repair anything.
  ActuatorCommandData in;
  in.step = 5;
  in.t_s = kNaN;
  in.gimbal_rate_cmd = Eigen::VectorXd(3);
  in.gimbal_rate_cmd << 0.1, kNaN, -kInf;
  in.stepper_rate_cmd = kInf;
  in.wheel_speed_cmd = Eigen::VectorXd::Constant(5, kNaN);  // 5 != 3: copied as it is
  in.gimbal_torque_cmd = Eigen::VectorXd(2);                  // 2 != 3: likewise
  in.gimbal_torque_cmd << -kInf, kNaN;
  const ActuatorCommandData out = from_idl(to_idl(in, "controller"));
  EXPECT_EQ(out.step, 5u);
  EXPECT_TRUE(std::isnan(out.t_s));
  ASSERT_EQ(out.gimbal_rate_cmd.size(), 3);
  EXPECT_EQ(out.gimbal_rate_cmd[0], 0.1);
  EXPECT_TRUE(std::isnan(out.gimbal_rate_cmd[1]));
  EXPECT_EQ(out.gimbal_rate_cmd[2], -kInf);
  EXPECT_EQ(out.stepper_rate_cmd, kInf);
  ASSERT_EQ(out.wheel_speed_cmd.size(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(std::isnan(out.wheel_speed_cmd[i]));
  ASSERT_EQ(out.gimbal_torque_cmd.size(), 2);
  EXPECT_EQ(out.gimbal_torque_cmd[0], -kInf);
  EXPECT_TRUE(std::isnan(out.gimbal_torque_cmd[1]));
}

TEST_P(ConvertN, ActuatorStateRoundTripIsExact) {
  const int n = GetParam();
  const ActuatorStateData in = make_actuator(n);
  const ActuatorState m = to_idl(in, "gateway");
  // Reject counters land in the field of their own reason.
  EXPECT_EQ(m.rejected().not_finite(), 11u);
  EXPECT_EQ(m.rejected().wrong_size(), 22u);
  EXPECT_EQ(m.rejected().over_limit(), 33u);
  EXPECT_EQ(m.rejected().stale(), 44u);
  EXPECT_EQ(m.stepper_microsteps(), in.stepper_microsteps);
  ActuatorStateData out;
  std::string why;
  ASSERT_TRUE(from_idl(m, out, &why)) << why;
  expect_same_actuator(in, out);
  ActuatorStateData wire;
  ASSERT_TRUE(from_idl(cdr_round_trip<ActuatorStatePubSubType>(m), wire));
  expect_same_actuator(in, wire);
}

TEST_P(ConvertN, ActuatorStateOfTorqueDrivenGimbalsRoundTripsWithoutAngles) {
  // Sim drives in torque mode measure no gimbal motion: N torques, no angles or rates.
  const int n = GetParam();
  const ActuatorStateData in = make_torque_actuator(n);
  const ActuatorState m = to_idl(in, "gateway");
  EXPECT_TRUE(m.gimbal_angle_rad().empty());
  EXPECT_TRUE(m.gimbal_rate_rad_s().empty());
  ASSERT_EQ(m.gimbal_torque_Nm().size(), static_cast<std::size_t>(n));
  EXPECT_TRUE(same_bits(m.gimbal_torque_Nm()[n - 1], in.gimbal_torque[n - 1]));
  for (const ActuatorState& mm : {m, cdr_round_trip<ActuatorStatePubSubType>(m)}) {
    ActuatorStateData out = make_actuator(n);  // angles and rates must be replaced by empty ones
    std::string why;
    ASSERT_TRUE(from_idl(mm, out, &why)) << why;
    EXPECT_EQ(out.gimbal_angle.size(), 0);
    EXPECT_EQ(out.gimbal_rate.size(), 0);
    expect_same_actuator(in, out);
  }
}

TEST(convert, ActuatorStateOfTorqueDrivenGimbalsWithMeasuredMotionIsAccepted) {
  // A rig whose drives measure the gimbals sends N of everything.
  ActuatorStateData in = make_actuator(4);
  in.gimbal_torque = awkward_vec(4, 2) * 1e-2;
  ActuatorStateData out;
  std::string why;
  ASSERT_TRUE(from_idl(to_idl(in, "gateway"), out, &why)) << why;
  expect_same_actuator(in, out);
  // Rate-driven gimbals: the torques stay empty.
  ASSERT_TRUE(from_idl(to_idl(make_actuator(4), "gateway"), out, &why)) << why;
  EXPECT_EQ(out.gimbal_torque.size(), 0);
}

TEST(convert, ActuatorStateWithoutWheelSpeedsIsAccepted) {
  // Constant-speed wheels: the gateway may leave wheel speeds empty.
  ActuatorStateData in = make_actuator(4);
  in.wheel_speed.resize(0);
  ActuatorStateData out;
  out.wheel_speed = Eigen::VectorXd::Ones(4);
  std::string why;
  ASSERT_TRUE(from_idl(to_idl(in, "gateway"), out, &why)) << why;
  EXPECT_EQ(out.wheel_speed.size(), 0);
  expect_same_actuator(in, out);
}

TEST_P(ConvertN, ControllerStatusRoundTripIsExact) {
  const int n = GetParam();
  ControllerStatusData in = make_status(n);
  const ControllerStatus m = to_idl(in, "controller");
  // The new fields land in their own IDL fields.
  EXPECT_TRUE(same_bits(m.torque_request_B_Nm()[2], in.torque_request_B[2]));
  EXPECT_TRUE(same_bits(m.torque_produced_B_Nm()[0], in.torque_produced_B[0]));
  EXPECT_TRUE(same_bits(m.singular_direction_B()[1], in.singular_direction_B[1]));
  EXPECT_TRUE(same_bits(m.damping(), in.damping));
  EXPECT_TRUE(same_bits(m.command_error_Nm(), in.command_error_Nm));
  EXPECT_TRUE(same_bits(m.reference_error_Nm(), in.reference_error_Nm));
  EXPECT_TRUE(m.has_reference());
  ASSERT_EQ(m.gimbal_accel_cmd_rad_s2().size(), static_cast<std::size_t>(n));
  ASSERT_EQ(m.gimbal_torque_cmd_Nm().size(), static_cast<std::size_t>(n));
  for (const ControllerStatus& mm : {m, cdr_round_trip<ControllerStatusPubSubType>(m)}) {
    ControllerStatusData out;
    std::string why = "untouched";
    ASSERT_TRUE(from_idl(mm, out, &why)) << why;
    EXPECT_EQ(why, "untouched");
    expect_same_status(in, out);
  }
  // The other flags, inverted, land in their own fields.
  in.has_reference = false;
  in.gimbal_rate_saturated = false;
  in.stepper_rate_saturated = true;
  in.stepper_angle_limited = false;
  in.damped_inverse = true;
  in.invalid_state = false;
  ControllerStatusData out;
  out.has_reference = true;
  ASSERT_TRUE(from_idl(to_idl(in, "controller"), out));
  expect_same_status(in, out);
  EXPECT_FALSE(out.has_reference);
  EXPECT_FALSE(out.gimbal_rate_saturated);
  EXPECT_TRUE(out.stepper_rate_saturated);
  EXPECT_FALSE(out.stepper_angle_limited);
  EXPECT_TRUE(out.damped_inverse);
  EXPECT_FALSE(out.invalid_state);
}

TEST(convert, ControllerStatusWithoutGimbalLoopKeepsTheVectorsEmpty) {
  // Rate steering: no gimbal-loop outputs; the status (through CDR too) says so by size 0.
  const ControllerStatusData in = make_status(0);
  const ControllerStatus m = to_idl(in, "controller");
  EXPECT_TRUE(m.gimbal_accel_cmd_rad_s2().empty());
  EXPECT_TRUE(m.gimbal_torque_cmd_Nm().empty());
  for (const ControllerStatus& mm : {m, cdr_round_trip<ControllerStatusPubSubType>(m)}) {
    ControllerStatusData out;
    out.gimbal_accel_cmd = Eigen::VectorXd::Ones(4);
    out.gimbal_torque_cmd = Eigen::VectorXd::Ones(4);
    std::string why;
    ASSERT_TRUE(from_idl(mm, out, &why)) << why;
    EXPECT_EQ(out.gimbal_accel_cmd.size(), 0);
    EXPECT_EQ(out.gimbal_torque_cmd.size(), 0);
    expect_same_status(in, out);
  }
  // Only one of the two filled is accepted: the sizes differ only by an empty one.
  ControllerStatus one = to_idl(make_status(4), "controller");
  one.gimbal_torque_cmd_Nm().clear();
  ControllerStatusData out;
  std::string why;
  ASSERT_TRUE(from_idl(one, out, &why)) << why;
  EXPECT_EQ(out.gimbal_accel_cmd.size(), 4);
  EXPECT_EQ(out.gimbal_torque_cmd.size(), 0);
}

TEST(convert, ControllerStatusPassesNonFiniteDiagnostics) {
  // Documented: diagnostics may carry a non-finite sigma_min; they are not refused.
  ControllerStatusData in;
  in.sigma_min = kNaN;
  in.manipulability_R = kInf;
  ControllerStatusData out;
  ASSERT_TRUE(from_idl(to_idl(in, "controller"), out));
  EXPECT_TRUE(std::isnan(out.sigma_min));
  EXPECT_EQ(out.manipulability_R, kInf);
}

TEST(convert, AttitudeTargetRoundTripIsExact) {
  AttitudeTargetData in;
  in.t_from_s = 2.0000000000000004;
  in.q_des = Eigen::Vector4d(0.70710678118654757, -0.70710678118654757, 0.0, -0.0);
  const AttitudeTarget m = to_idl(in, "operator");
  EXPECT_EQ(m.header().step(), 0u);
  EXPECT_TRUE(same_bits(m.header().sim_time_s(), in.t_from_s));
  EXPECT_TRUE(same_bits(m.t_from_s(), in.t_from_s));
  for (const AttitudeTarget& mm : {m, cdr_round_trip<AttitudeTargetPubSubType>(m)}) {
    AttitudeTargetData out;
    out.t_from_s = -1;
    out.q_des.setZero();
    std::string why;
    ASSERT_TRUE(from_idl(mm, out, &why)) << why;
    EXPECT_TRUE(same_bits(out.t_from_s, in.t_from_s));
    EXPECT_TRUE(SameVec(out.q_des, in.q_des));
  }
}

// ------------------------------------------------------------------ header

TEST(convert, HeaderCarriesStepSimTimeWallClockAndSource) {
  const std::int64_t before = convert::wall_time_ns();
  const SampleHeader h = convert::header(123456789ull, 1.2345678901234567, "gateway-2");
  const std::int64_t after = convert::wall_time_ns();
  EXPECT_EQ(h.step(), 123456789ull);
  EXPECT_TRUE(same_bits(h.sim_time_s(), 1.2345678901234567));
  EXPECT_GE(h.source_time_ns(), before);
  EXPECT_LE(h.source_time_ns(), after);
  EXPECT_EQ(h.source().to_string(), "gateway-2");
  // CLOCK_REALTIME: after 2020-01-01 and within a second of the system clock.
  EXPECT_GT(before, 1577836800LL * 1000000000LL);
}

TEST(convert, HeaderSourcePastItsBoundIsCutVisibly) {
  const std::string exact32 = "abcdefghijklmnopqrstuvwxyz012345";
  ASSERT_EQ(exact32.size(), 32u);
  EXPECT_EQ(convert::header(0, 0, exact32).source().to_string(), exact32);
  const std::string long40 = exact32 + "67890XYZ";
  const std::string cut = "abcdefghijklmnopqrstuvwxyz012...";  // string<32>, ending in "..."
  EXPECT_EQ(convert::header(0, 0, long40).source().to_string(), cut);
  // The same through a typed conversion and the wire encoding.
  const PlantState m = to_idl(make_plant(4), long40);
  EXPECT_EQ(m.header().source().to_string(), cut);
  EXPECT_EQ(cdr_round_trip<PlantStatePubSubType>(m).header().source().to_string(), cut);
  EXPECT_EQ(convert::header(0, 0, "").source().to_string(), "");
}

TEST(convert, EachToIdlFillsTheHeaderFromTheSample) {
  const PlantStateData p = make_plant(4);
  const PlantState pm = to_idl(p, "plant");
  EXPECT_EQ(pm.header().step(), p.step);
  EXPECT_EQ(pm.header().source().to_string(), "plant");
  EXPECT_GT(pm.header().source_time_ns(), 0);

  const ActuatorStateData a = make_actuator(4);
  const ActuatorState am = to_idl(a, "gateway");
  EXPECT_EQ(am.header().step(), a.step);
  EXPECT_TRUE(same_bits(am.header().sim_time_s(), a.t_s));
  EXPECT_EQ(am.header().source().to_string(), "gateway");

  ControllerStatusData c;
  c.step = 9;
  c.t_s = 0.09;
  const ControllerStatus cm = to_idl(c, "controller");
  EXPECT_EQ(cm.header().step(), 9u);
  EXPECT_TRUE(same_bits(cm.header().sim_time_s(), 0.09));
  EXPECT_EQ(cm.header().source().to_string(), "controller");
}

// ------------------------------------------------------------------ refusals: PlantState

struct FieldCase {
  const char* field;  // the name the reason must contain
  std::function<void(PlantState&, double)> set;
};

std::vector<FieldCase> plant_fields() {
  return {
      {"header.sim_time_s", [](PlantState& m, double x) { m.header().sim_time_s(x); }},
      {"q_BN", [](PlantState& m, double x) { m.q_BN()[0] = x; }},
      {"q_BN", [](PlantState& m, double x) { m.q_BN()[3] = x; }},
      {"omega_B_rad_s", [](PlantState& m, double x) { m.omega_B_rad_s()[1] = x; }},
      {"h_cluster_B_Nms", [](PlantState& m, double x) { m.h_cluster_B_Nms()[2] = x; }},
      {"gimbal_angle_rad", [](PlantState& m, double x) { m.gimbal_angle_rad()[0] = x; }},
      {"gimbal_rate_rad_s", [](PlantState& m, double x) { m.gimbal_rate_rad_s()[3] = x; }},
      {"stepper_angle_rad", [](PlantState& m, double x) { m.stepper_angle_rad(x); }},
      {"stepper_rate_rad_s", [](PlantState& m, double x) { m.stepper_rate_rad_s(x); }},
      {"wheel_speed_rad_s", [](PlantState& m, double x) { m.wheel_speed_rad_s()[2] = x; }},
  };
}

TEST(convertReject, PlantStateNonFiniteInEachFieldIsRefusedNamingTheField) {
  const PlantState good = to_idl(make_plant(4), "plant");
  for (const FieldCase& f : plant_fields()) {
    for (double bad : {kNaN, kInf, -kInf}) {
      PlantState m = good;
      f.set(m, bad);
      PlantStateData out;
      out.step = 4242;  // must stay untouched on refusal
      std::string why;
      EXPECT_FALSE(from_idl(m, out, &why)) << f.field << " = " << bad;
      EXPECT_NE(why.find(f.field), std::string::npos) << "why: '" << why << "' for " << f.field;
      EXPECT_NE(why.find("not finite"), std::string::npos) << why;
      EXPECT_EQ(out.step, 4242u) << f.field;
      EXPECT_FALSE(from_idl(m, out)) << "without why: " << f.field;  // nullptr why is fine
    }
  }
}

TEST(convertReject, PlantStateMismatchedSequenceSizesAreRefused) {
  struct Case {
    const char* field;
    std::size_t angles, rates, wheels;
  };
  for (const Case& c : {Case{"gimbal_rate_rad_s", 4, 3, 4}, Case{"gimbal_rate_rad_s", 4, 5, 4},
                        Case{"wheel_speed_rad_s", 4, 4, 3}, Case{"wheel_speed_rad_s", 4, 4, 0},
                        Case{"gimbal_rate_rad_s", 3, 0, 3}}) {
    PlantState m = to_idl(make_plant(4), "plant");
    m.gimbal_angle_rad().resize(c.angles, 0.1);
    m.gimbal_rate_rad_s().resize(c.rates, 0.1);
    m.wheel_speed_rad_s().resize(c.wheels, 0.1);
    PlantStateData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    EXPECT_NE(why.find("expected " + std::to_string(c.angles)), std::string::npos) << why;
  }
}

TEST(convertReject, PlantStateWithZeroOrTooManyCmgsIsRefused) {
  for (std::size_t n : {std::size_t{0}, std::size_t{17}}) {
    PlantState m = to_idl(make_plant(4), "plant");
    m.gimbal_angle_rad().assign(n, 0.0);
    m.gimbal_rate_rad_s().assign(n, 0.0);
    m.wheel_speed_rad_s().assign(n, 1000.0);
    PlantStateData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << n;
    EXPECT_NE(why.find("gimbal_angle_rad"), std::string::npos) << why;
    EXPECT_NE(why.find(std::to_string(n) + " entries"), std::string::npos) << why;
  }
  // One CMG is the smallest valid cluster.
  PlantState one = to_idl(make_plant(1), "plant");
  PlantStateData out;
  EXPECT_TRUE(from_idl(one, out));
  EXPECT_EQ(out.gimbal_angle.size(), 1);
}

TEST(convertReject, PlantStateNonUnitQuaternionIsRefused) {
  for (const Eigen::Vector4d& q : {Eigen::Vector4d(1, 0, 0, 0.01), Eigen::Vector4d(0.5, 0.5, 0.5, 0.4),
                                   Eigen::Vector4d(0, 0, 0, 0), Eigen::Vector4d(2, 0, 0, 0)}) {
    PlantState m = to_idl(make_plant(4), "plant");
    m.q_BN({q[0], q[1], q[2], q[3]});
    PlantStateData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << q.transpose();
    EXPECT_NE(why.find("q_BN"), std::string::npos) << why;
    EXPECT_NE(why.find("unit quaternion"), std::string::npos) << why;
  }
  // A normalised quaternion with rounding error in the last bits is a unit quaternion.
  PlantState m = to_idl(make_plant(4), "plant");
  const Eigen::Vector4d q = Eigen::Vector4d(0.3, -0.4, 0.5, 0.6).normalized();
  m.q_BN({q[0], q[1], q[2], q[3]});
  PlantStateData out;
  std::string why;
  EXPECT_TRUE(from_idl(m, out, &why)) << why;
}

// ------------------------------------------------------------------ refusals: ActuatorState

TEST(convertReject, ActuatorStateNonFiniteInEachFieldIsRefusedNamingTheField) {
  struct Case {
    const char* field;
    std::function<void(ActuatorState&, double)> set;
  };
  const std::vector<Case> cases = {
      {"header.sim_time_s", [](ActuatorState& m, double x) { m.header().sim_time_s(x); }},
      {"gimbal_angle_rad", [](ActuatorState& m, double x) { m.gimbal_angle_rad()[1] = x; }},
      {"gimbal_rate_rad_s", [](ActuatorState& m, double x) { m.gimbal_rate_rad_s()[0] = x; }},
      {"stepper_angle_rad", [](ActuatorState& m, double x) { m.stepper_angle_rad(x); }},
      {"stepper_rate_rad_s", [](ActuatorState& m, double x) { m.stepper_rate_rad_s(x); }},
      {"wheel_speed_rad_s", [](ActuatorState& m, double x) { m.wheel_speed_rad_s()[3] = x; }},
  };
  const ActuatorState good = to_idl(make_actuator(4), "gateway");
  for (const Case& c : cases) {
    for (double bad : {kNaN, kInf, -kInf}) {
      ActuatorState m = good;
      c.set(m, bad);
      ActuatorStateData out;
      out.step = 4242;
      std::string why;
      EXPECT_FALSE(from_idl(m, out, &why)) << c.field << " = " << bad;
      EXPECT_NE(why.find(c.field), std::string::npos) << "why: '" << why << "' for " << c.field;
      EXPECT_NE(why.find("not finite"), std::string::npos) << why;
      EXPECT_EQ(out.step, 4242u);
    }
  }
}

TEST(convertReject, ActuatorStateNonFiniteTorqueIsRefusedNamingTheField) {
  for (const ActuatorStateData& good : {make_torque_actuator(4), [] {
         ActuatorStateData a = make_actuator(4);
         a.gimbal_torque = Eigen::VectorXd::Constant(4, 0.01);
         return a;
       }()}) {
    for (double bad : {kNaN, kInf, -kInf}) {
      ActuatorState m = to_idl(good, "gateway");
      m.gimbal_torque_Nm()[2] = bad;
      ActuatorStateData out;
      out.step = 4242;
      std::string why;
      EXPECT_FALSE(from_idl(m, out, &why)) << bad << " with " << good.gimbal_angle.size() << " angles";
      EXPECT_EQ(why, "gimbal_torque_Nm is not finite");
      EXPECT_EQ(out.step, 4242u);
      EXPECT_EQ(out.gimbal_torque.size(), 0);
    }
  }
}

TEST(convertReject, ActuatorStateTorqueSizesAreRefused) {
  struct Case {
    const char* why;
    std::size_t angles, rates, wheels, torques;
  };
  const Case cases[] = {
      {"gimbal_torque_Nm has 17 entries, expected at most 16", 0, 0, 0, 17},
      {"gimbal_torque_Nm has 17 entries, expected at most 16", 4, 4, 4, 17},
      {"gimbal_torque_Nm has 3 entries, expected 4", 4, 4, 4, 3},
      {"gimbal_torque_Nm has 5 entries, expected 4", 4, 4, 0, 5},
      // Without angles the torques give N: rates alone, or other wheel counts, do not fit.
      {"gimbal_rate_rad_s has 4 entries, expected 0", 0, 4, 4, 4},
      {"wheel_speed_rad_s has 3 entries, expected 4", 0, 0, 3, 4},
      {"gimbal_angle_rad has 0 entries, expected 1..16", 0, 0, 4, 0},
  };
  for (const Case& c : cases) {
    ActuatorState m = to_idl(make_torque_actuator(4), "gateway");
    m.gimbal_angle_rad().assign(c.angles, 0.1);
    m.gimbal_rate_rad_s().assign(c.rates, 0.1);
    m.wheel_speed_rad_s().assign(c.wheels, 0.1);
    m.gimbal_torque_Nm().assign(c.torques, 0.01);
    ActuatorStateData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << c.angles << "/" << c.rates << "/" << c.wheels << "/" << c.torques;
    EXPECT_EQ(why, c.why);
  }
  // 16 torque-driven gimbals is the largest cluster; wheels may be left out.
  ActuatorState m = to_idl(make_torque_actuator(16), "gateway");
  m.wheel_speed_rad_s().clear();
  ActuatorStateData out;
  std::string why;
  EXPECT_TRUE(from_idl(m, out, &why)) << why;
  EXPECT_EQ(out.gimbal_torque.size(), 16);
}

TEST(convertReject, ActuatorStateMismatchedSizesAndZeroEntriesAreRefused) {
  struct Case {
    const char* field;
    std::size_t angles, rates, wheels;
  };
  for (const Case& c : {Case{"gimbal_rate_rad_s", 4, 3, 4}, Case{"gimbal_rate_rad_s", 4, 0, 0},
                        Case{"wheel_speed_rad_s", 4, 4, 5}, Case{"wheel_speed_rad_s", 4, 4, 1},
                        Case{"gimbal_angle_rad", 0, 0, 0}, Case{"gimbal_angle_rad", 17, 17, 17}}) {
    ActuatorState m = to_idl(make_actuator(4), "gateway");
    m.gimbal_angle_rad().assign(c.angles, 0.1);
    m.gimbal_rate_rad_s().assign(c.rates, 0.1);
    m.wheel_speed_rad_s().assign(c.wheels, 0.1);
    ActuatorStateData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << c.field << " " << c.angles << "/" << c.rates << "/" << c.wheels;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
  }
}

// ------------------------------------------------------------------ refusals: ControllerStatus

TEST(convertReject, ControllerStatusNonFiniteFigureFieldIsRefusedNamingTheField) {
  struct Case {
    const char* field;
    std::function<void(ControllerStatus&, double)> set;
  };
  const std::vector<Case> cases = {
      {"torque_request_B_Nm", [](ControllerStatus& m, double x) { m.torque_request_B_Nm()[0] = x; }},
      {"torque_produced_B_Nm", [](ControllerStatus& m, double x) { m.torque_produced_B_Nm()[1] = x; }},
      {"singular_direction_B", [](ControllerStatus& m, double x) { m.singular_direction_B()[2] = x; }},
      {"damping", [](ControllerStatus& m, double x) { m.damping(x); }},
      {"command_error_Nm", [](ControllerStatus& m, double x) { m.command_error_Nm(x); }},
      {"reference_error_Nm", [](ControllerStatus& m, double x) { m.reference_error_Nm(x); }},
      {"gimbal_accel_cmd_rad_s2", [](ControllerStatus& m, double x) { m.gimbal_accel_cmd_rad_s2()[3] = x; }},
      {"gimbal_torque_cmd_Nm", [](ControllerStatus& m, double x) { m.gimbal_torque_cmd_Nm()[0] = x; }},
  };
  const ControllerStatus good = to_idl(make_status(4), "controller");
  for (const Case& c : cases) {
    for (double bad : {kNaN, kInf, -kInf}) {
      ControllerStatus m = good;
      c.set(m, bad);
      ControllerStatusData out;
      out.step = 4242;  // must stay untouched on refusal
      std::string why;
      EXPECT_FALSE(from_idl(m, out, &why)) << c.field << " = " << bad;
      EXPECT_NE(why.find(c.field), std::string::npos) << "why: '" << why << "' for " << c.field;
      EXPECT_NE(why.find("not finite"), std::string::npos) << why;
      EXPECT_EQ(out.step, 4242u) << c.field;
      EXPECT_EQ(out.torque_produced_B, Eigen::Vector3d::Zero()) << c.field;
      EXPECT_FALSE(from_idl(m, out)) << "without why: " << c.field;
    }
  }
  // Any finite value passes: errors and damping are not range-checked here.
  ControllerStatus m = good;
  m.damping(-1e300);
  m.command_error_Nm(1e300);
  m.reference_error_Nm(-0.0);
  ControllerStatusData out;
  std::string why;
  EXPECT_TRUE(from_idl(m, out, &why)) << why;
}

TEST(convertReject, ControllerStatusNaNInTorqueProducedIsRefused) {
  // The figures difference request and produced torque: one NaN would poison them all.
  ControllerStatusData in = make_status(4);
  in.torque_produced_B[2] = kNaN;
  ControllerStatusData out;
  std::string why;
  EXPECT_FALSE(from_idl(to_idl(in, "controller"), out, &why));
  EXPECT_EQ(why, "torque_produced_B_Nm is not finite");
  EXPECT_EQ(out.step, 0u);
}

TEST(convertReject, ControllerStatusTooLongGimbalVectorIsRefused) {
  struct Case {
    const char* field;
    std::size_t accel, torque;
  };
  for (const Case& c : {Case{"gimbal_accel_cmd_rad_s2", 17, 0}, Case{"gimbal_torque_cmd_Nm", 0, 17},
                        Case{"gimbal_accel_cmd_rad_s2", 17, 17}, Case{"gimbal_torque_cmd_Nm", 16, 40}}) {
    ControllerStatus m = to_idl(make_status(4), "controller");
    m.gimbal_accel_cmd_rad_s2().assign(c.accel, 0.5);
    m.gimbal_torque_cmd_Nm().assign(c.torque, 0.01);
    ControllerStatusData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << c.accel << "/" << c.torque;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    EXPECT_NE(why.find("at most 16"), std::string::npos) << why;
    EXPECT_EQ(out.gimbal_accel_cmd.size(), 0);  // untouched
  }
  // 16 of each is the largest valid cluster.
  ControllerStatus m = to_idl(make_status(16), "controller");
  ControllerStatusData out;
  std::string why;
  EXPECT_TRUE(from_idl(m, out, &why)) << why;
  EXPECT_EQ(out.gimbal_torque_cmd.size(), 16);
}

TEST(convertReject, ControllerStatusMismatchedGimbalVectorSizesAreRefused) {
  using Sizes = std::pair<std::size_t, std::size_t>;
  for (const auto& [accel, torque] : {Sizes{4, 3}, Sizes{3, 4}, Sizes{1, 16}}) {
    ControllerStatus m = to_idl(make_status(4), "controller");
    m.gimbal_accel_cmd_rad_s2().assign(accel, 0.5);
    m.gimbal_torque_cmd_Nm().assign(torque, 0.01);
    ControllerStatusData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why)) << accel << "/" << torque;
    EXPECT_EQ(why, "gimbal_torque_cmd_Nm has " + std::to_string(torque) + " entries, expected " +
                       std::to_string(accel));
  }
}

// ------------------------------------------------------------------ refusals: AttitudeTarget

TEST(convertReject, AttitudeTargetNonFiniteIsRefusedNamingTheField) {
  AttitudeTargetData in;
  in.t_from_s = 2.0;
  in.q_des = Eigen::Vector4d(0.5, 0.5, -0.5, 0.5);
  const AttitudeTarget good = to_idl(in, "operator");
  for (double bad : {kNaN, kInf, -kInf}) {
    {
      AttitudeTarget m = good;
      m.t_from_s(bad);
      AttitudeTargetData out;
      std::string why;
      EXPECT_FALSE(from_idl(m, out, &why));
      EXPECT_NE(why.find("t_from_s"), std::string::npos) << why;
      EXPECT_EQ(out.t_from_s, 0.0);  // untouched
    }
    for (int i = 0; i < 4; ++i) {
      AttitudeTarget m = good;
      m.q_des()[static_cast<std::size_t>(i)] = bad;
      AttitudeTargetData out;
      std::string why;
      EXPECT_FALSE(from_idl(m, out, &why)) << "q_des[" << i << "] = " << bad;
      EXPECT_NE(why.find("q_des"), std::string::npos) << why;
      EXPECT_NE(why.find("not finite"), std::string::npos) << why;
      EXPECT_EQ(out.q_des, Eigen::Vector4d(1, 0, 0, 0));  // untouched
    }
  }
}

TEST(convertReject, AttitudeTargetNonUnitQuaternionIsRefused) {
  for (const Eigen::Vector4d& q : {Eigen::Vector4d(0.7, -0.7, 0, 0), Eigen::Vector4d(0, 0, 0, 0),
                                   Eigen::Vector4d(1, 0, 0, 1e-2)}) {
    AttitudeTargetData in;
    in.q_des = q;
    AttitudeTargetData out;
    std::string why;
    EXPECT_FALSE(from_idl(to_idl(in, "operator"), out, &why)) << q.transpose();
    EXPECT_NE(why.find("q_des"), std::string::npos) << why;
    EXPECT_NE(why.find("unit quaternion"), std::string::npos) << why;
  }
}

// The IDL constants (idl/hil.idl) are what another vendor's bench sees; the core enums are
// what the gateway sets. They are written twice, so this keeps them equal.
TEST(convertConstants, IdlFaultBitsEqualTheCoreFaultBits) {
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs = {
      {hil::FAULT_WATCHDOG, kFaultWatchdog},
      {hil::FAULT_COMMAND_REJECTED, kFaultCommandRejected},
      {hil::FAULT_STEPPER_LIMIT, kFaultStepperLimit},
      {hil::FAULT_GIMBAL_RATE_LIMIT, kFaultGimbalRateLimit},
      {hil::FAULT_BACKEND, kFaultBackend},
      {hil::FAULT_ESTOP, kFaultEstop},
      {hil::FAULT_DRIVE_ERROR, kFaultDriveError},
      {hil::FAULT_STEPPER_SLIP, kFaultStepperSlip},
      {hil::FAULT_ENCODER_FROZEN, kFaultEncoderFrozen},
      {hil::FAULT_AWAIT_REARM, kFaultAwaitRearm},
      {hil::FAULT_GIMBAL_TORQUE_LIMIT, kFaultGimbalTorqueLimit},
      {hil::FAULT_POSITION_JUMP, kFaultPositionJump},
      {hil::FAULT_ARMING, kFaultArming},
  };
  ASSERT_EQ(pairs.size(), static_cast<std::size_t>(kFaultBitCount));
  std::uint32_t all = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto [idl, core] = pairs[i];
    EXPECT_EQ(idl, core) << "fault bit " << i;
    EXPECT_EQ(idl, 1u << i) << "fault bit " << i << ": one bit each, in order";
    all |= idl;
  }
  // Every bit up to the highest one is named: a new core bit needs its IDL constant here.
  EXPECT_EQ(all, (1u << kFaultBitCount) - 1);
  for (int i = 0; i < kFaultBitCount; ++i) EXPECT_STRNE(fault_bit_name(1u << i), "?") << i;
  EXPECT_EQ(fault_bit_names(kFaultBackend | kFaultEstop), "backend, estop");
  EXPECT_EQ(fault_bit_names(0), "none");
  // The fault word crosses the wire unchanged.
  ActuatorStateData s;
  s.gimbal_angle = s.gimbal_rate = Eigen::VectorXd::Zero(4);
  s.fault_bits = all;
  EXPECT_EQ(to_idl(s, "gateway").fault_bits(), all);
}

TEST(convertConstants, IdlRejectReasonsIndexTheRejectCountsInFieldOrder) {
  EXPECT_EQ(hil::REJECT_NOT_FINITE, static_cast<std::uint32_t>(RejectReason::kNotFinite));
  EXPECT_EQ(hil::REJECT_WRONG_SIZE, static_cast<std::uint32_t>(RejectReason::kWrongSize));
  EXPECT_EQ(hil::REJECT_OVER_LIMIT, static_cast<std::uint32_t>(RejectReason::kOverLimit));
  EXPECT_EQ(hil::REJECT_STALE, static_cast<std::uint32_t>(RejectReason::kStale));
  EXPECT_EQ(hil::REJECT_UNEXPECTED_SOURCE, static_cast<std::uint32_t>(RejectReason::kUnexpectedSource));
  EXPECT_EQ(hil::REJECT_OUT_OF_SEQUENCE, static_cast<std::uint32_t>(RejectReason::kOutOfSequence));
  EXPECT_EQ(hil::REJECT_REASON_COUNT, static_cast<std::uint32_t>(RejectReason::kCount));
  // Counter REJECT_X of the core lands in the RejectCounts field of that name.
  ActuatorStateData s;
  s.gimbal_angle = s.gimbal_rate = Eigen::VectorXd::Zero(4);
  for (std::uint32_t i = 0; i < hil::REJECT_REASON_COUNT; ++i) s.rejected[i] = 100 + i;
  const RejectCounts r = to_idl(s, "gateway").rejected();
  EXPECT_EQ(r.not_finite(), 100u + hil::REJECT_NOT_FINITE);
  EXPECT_EQ(r.wrong_size(), 100u + hil::REJECT_WRONG_SIZE);
  EXPECT_EQ(r.over_limit(), 100u + hil::REJECT_OVER_LIMIT);
  EXPECT_EQ(r.stale(), 100u + hil::REJECT_STALE);
  EXPECT_EQ(r.unexpected_source(), 100u + hil::REJECT_UNEXPECTED_SOURCE);
  EXPECT_EQ(r.out_of_sequence(), 100u + hil::REJECT_OUT_OF_SEQUENCE);
  ActuatorStateData back;
  ASSERT_TRUE(from_idl(to_idl(s, "gateway"), back));
  for (std::uint32_t i = 0; i < hil::REJECT_REASON_COUNT; ++i) EXPECT_EQ(back.rejected[i], 100u + i) << i;
}

}  // namespace

// ------------------------------------------------------------------ the plant's clock

namespace {

TEST(convert, SimClockRoundTripIsExact) {
  const SimClockData in{1234, 12.340000000000002, 0.5};
  const SimClock m = to_idl(in, "plant");
  EXPECT_EQ(m.header().step(), 1234u);
  EXPECT_EQ(m.header().source().to_string(), "plant");
  for (const SimClock& mm : {m, cdr_round_trip<SimClockPubSubType>(m)}) {
    SimClockData out{0, -1.0, -1.0};
    std::string why;
    ASSERT_TRUE(from_idl(mm, out, &why)) << why;
    EXPECT_EQ(out.step, in.step);
    EXPECT_TRUE(same_bits(out.t_s, in.t_s));
    EXPECT_TRUE(same_bits(out.time_scale, in.time_scale));
  }
  SimClockData asap;
  ASSERT_TRUE(from_idl(to_idl(SimClockData{3, 0.03, 0.0}, "plant"), asap)) << "0: as fast as possible";
  EXPECT_EQ(asap.time_scale, 0.0);
}

TEST(convertReject, SimClockNotFiniteOrNegativeScaleIsRefusedNamingTheField) {
  const SimClock good = to_idl(SimClockData{7, 0.07, 2.0}, "plant");
  for (double bad : {kNaN, kInf, -kInf}) {
    SimClock m = good;
    m.header().sim_time_s(bad);
    SimClockData out;
    std::string why;
    EXPECT_FALSE(from_idl(m, out, &why));
    EXPECT_NE(why.find("header.sim_time_s"), std::string::npos) << why;
    EXPECT_EQ(out.t_s, 0.0);  // untouched
    m = good;
    m.time_scale(bad);
    EXPECT_FALSE(from_idl(m, out, &why));
    EXPECT_NE(why.find("time_scale"), std::string::npos) << why;
  }
  SimClock m = good;
  m.time_scale(-1.0);
  SimClockData out;
  std::string why;
  EXPECT_FALSE(from_idl(m, out, &why));
  EXPECT_NE(why.find("time_scale is negative"), std::string::npos) << why;
  EXPECT_EQ(out.time_scale, 1.0);  // untouched
}

}  // namespace
