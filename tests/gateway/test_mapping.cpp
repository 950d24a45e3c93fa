// Drive mapping (scaling, sign, offsets, gear ratio, quantisation), the CiA 402
// register codec (word order, sizes, refusals), and the shared drive models.
#include "helpers.hpp"

#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/drive_models.hpp"
#include "hil/cia402/objects.hpp"
#include "hil/gateway/modbus/registers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace hil::gateway;
using namespace hil::gateway::modbus;
using gwtest::kDeg;

namespace {

constexpr double kPi = 3.14159265358979323846;

DriveMapParams map_params(VelocityUnit u, double lsb, double gear = 1.0, int sign = 1, std::int64_t cpr = 0,
                          double zero = 0.0) {
  DriveMapParams m;
  m.command_unit = m.feedback_unit = u;
  m.command_lsb = m.feedback_lsb = lsb;
  m.gear_ratio = gear;
  m.sign = sign;
  m.encoder_counts_per_rev = cpr;
  m.zero_offset = zero;
  return m;
}

}  // namespace

TEST(gatewayMapping, RpmTenthsThroughAGearboxWithReversedSign) {
  // 1 rad/s at the gimbal, 50:1, motor mounted reversed: -50 rad/s = -477.46 rpm = -4775 x 0.1 rpm.
  const DriveMap m(map_params(VelocityUnit::kRpm, 0.1, 50.0, -1));
  ASSERT_TRUE(m.velocity_to_register(1.0));
  EXPECT_EQ(*m.velocity_to_register(1.0), -4775);
  EXPECT_EQ(*m.velocity_to_register(-1.0), 4775);
  EXPECT_NEAR(m.command_register_to_velocity(-4775), 1.0, 0.1 * 2 * kPi / 60 / 50);
  // One LSB at the gimbal: 0.1 rpm / 50.
  EXPECT_NEAR(m.command_register_to_velocity(1), -0.1 * 2 * kPi / 60 / 50, 1e-15);
  EXPECT_NEAR(m.feedback_register_to_velocity(-4775), m.command_register_to_velocity(-4775), 1e-15);
}

TEST(gatewayMapping, TenthDegPerSecondAndCountsPerSecond) {
  const DriveMap deci(map_params(VelocityUnit::kDegS, 0.1));
  EXPECT_EQ(*deci.velocity_to_register(12.34 * kDeg), 123);  // 12.34 deg/s -> 123 x 0.1 deg/s
  EXPECT_NEAR(deci.quantise_command(12.34 * kDeg), 12.3 * kDeg, 1e-12);
  const DriveMap counts(map_params(VelocityUnit::kCountsS, 1.0, 50.0, 1, 131072));
  // 60 deg/s at the gimbal = 3000 deg/s at the motor = 8.333 rev/s = 1092267 counts/s.
  EXPECT_EQ(*counts.velocity_to_register(60 * kDeg), 1092267);
  EXPECT_NEAR(counts.command_register_to_velocity(1), 2 * kPi / 131072 / 50, 1e-18);
}

TEST(gatewayMapping, NoRegisterWithoutResolutionAndNeverForNonFinite) {
  const DriveMap ideal(map_params(VelocityUnit::kRadS, 0.0));
  EXPECT_FALSE(ideal.velocity_to_register(1.0));
  EXPECT_EQ(ideal.quantise_command(0.123456789), 0.123456789);
  const DriveMap m(map_params(VelocityUnit::kRpm, 1.0));
  EXPECT_FALSE(m.velocity_to_register(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(m.velocity_to_register(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(m.velocity_to_feedback_register(std::nan("")));
}

TEST(gatewayMapping, PositionWithZeroOffsetSignAndGear) {
  // 4096 counts per motor rev, 10:1, reversed, zero at +30 deg.
  const DriveMap m(map_params(VelocityUnit::kCountsS, 1.0, 10.0, -1, 4096, 30 * kDeg));
  EXPECT_NEAR(m.angle_quantum(), 2 * kPi / (4096 * 10), 1e-18);
  EXPECT_EQ(m.angle_to_counts(30 * kDeg), 0);
  EXPECT_NEAR(m.counts_to_angle(0), 30 * kDeg, 1e-15);
  // +1 gimbal rev past the offset is -40960 counts (reversed).
  EXPECT_EQ(m.angle_to_counts(30 * kDeg + 2 * kPi), -40960);
  EXPECT_NEAR(m.counts_to_angle(-40960), 30 * kDeg + 2 * kPi, 1e-12);
  // Quantisation: the measured angle sits on the grid through the offset, within half a count.
  for (double a = -200 * kDeg; a < 200 * kDeg; a += 0.37 * kDeg) {
    const double q = m.measure(a);
    EXPECT_LE(std::abs(q - a), 0.5 * m.angle_quantum() + 1e-12);
    EXPECT_NEAR(std::remainder(q - 30 * kDeg, m.angle_quantum()), 0.0, 1e-9);
    EXPECT_EQ(m.angle_to_counts(q), m.angle_to_counts(a));  // quantised twice = once
  }
  const DriveMap ideal(map_params(VelocityUnit::kRadS, 0.0));
  EXPECT_EQ(ideal.measure(0.123456789), 0.123456789);
}

TEST(gatewayMapping, StepperMicrostepsThroughAGearAndPulseRegister) {
  StepperParams s;
  s.gear_ratio = 3.0;
  s.sign = -1;
  s.command_lsb = 0.001;
  s.home_offset = 1.0 * kDeg;
  const StepperMap m(s);
  EXPECT_NEAR(m.microstep_angle(), 1.8 * kDeg / 256 / 3, 1e-18);
  EXPECT_EQ(m.microsteps(1.0 * kDeg + 100 * m.microstep_angle()), 100);
  EXPECT_NEAR(m.angle(100), 1.0 * kDeg + 100 * m.microstep_angle(), 1e-15);
  // 10 deg/s at the cluster = 4266.667 pulses/s = 4266667 mHz, sent reversed.
  EXPECT_NEAR(m.pulse_rate(10 * kDeg), 4266.6666667, 1e-6);
  EXPECT_EQ(*m.pulse_rate_to_register(m.pulse_rate(10 * kDeg)), -4266667);
  EXPECT_NEAR(m.register_to_pulse_rate(-4266667), 4266.667, 1e-9);
  EXPECT_EQ(m.register_to_microsteps(-5), 5);
  EXPECT_EQ(m.microsteps_to_register(5), -5);
}

TEST(gatewayRegisters, WordOrderAndSignOf32BitObjects) {
  const RegisterObject i32{0x60FF, 2, true};
  auto hi = encode(i32, WordOrder::kHighFirst, -2);
  auto lo = encode(i32, WordOrder::kLowFirst, -2);
  ASSERT_TRUE(hi && lo);
  EXPECT_EQ(*hi, (std::vector<std::uint16_t>{0xFFFF, 0xFFFE}));
  EXPECT_EQ(*lo, (std::vector<std::uint16_t>{0xFFFE, 0xFFFF}));
  EXPECT_EQ(*encode(i32, WordOrder::kHighFirst, 0x12345678), (std::vector<std::uint16_t>{0x1234, 0x5678}));
  for (std::int64_t v : {std::int64_t{0}, std::int64_t{1}, std::int64_t{-1}, std::int64_t{65536}, std::int64_t{-65537},
                         std::int64_t{2147483647}, std::int64_t{-2147483647 - 1}, std::int64_t{1092267}}) {
    for (auto order : {WordOrder::kHighFirst, WordOrder::kLowFirst}) {
      const auto w = encode(i32, order, v);
      ASSERT_TRUE(w) << v;
      EXPECT_EQ(decode(i32, order, w->data()), v);
    }
  }
  const RegisterObject u32{0x6064, 2, false};
  EXPECT_EQ(decode(u32, WordOrder::kHighFirst, std::vector<std::uint16_t>{0xFFFF, 0xFFFE}.data()), 4294967294LL);
}

TEST(gatewayRegisters, ValuesThatDoNotFitAreRefusedWithTheRange) {
  std::string why;
  EXPECT_FALSE(encode({0x6041, 1, false}, WordOrder::kHighFirst, 70000, &why));
  EXPECT_NE(why.find("does not fit UINT16 [0, 65535]"), std::string::npos) << why;
  EXPECT_FALSE(encode({0x6041, 1, false}, WordOrder::kHighFirst, -1));
  EXPECT_TRUE(encode({0x60FF, 1, true}, WordOrder::kHighFirst, -32768));
  EXPECT_FALSE(encode({0x60FF, 1, true}, WordOrder::kHighFirst, 32768, &why));
  EXPECT_NE(why.find("INT16 [-32768, 32767]"), std::string::npos) << why;
  EXPECT_FALSE(encode({0x60FF, 2, true}, WordOrder::kHighFirst, 2147483648LL));
  EXPECT_EQ(decode({0x60FF, 1, true}, WordOrder::kHighFirst, std::vector<std::uint16_t>{0x8000}.data()), -32768);
}

TEST(gatewayRegisters, LayoutProblemsAreNamed) {
  EXPECT_TRUE(check_layout(RegisterLayout{}).empty());
  RegisterLayout l;
  l.actual_velocity.address = 0x6065;  // inside actual_position (0x6064, 2 words)
  l.statusword.address = -1;           // required
  const auto p = check_layout(l);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("statusword: expected an address"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("actual_position: overlaps actual_velocity"), std::string::npos) << p[1];
  EXPECT_TRUE(hil::cia402::operation_enabled(0x0237));
  EXPECT_FALSE(hil::cia402::operation_enabled(0x0233));
}

TEST(gatewayModels, BandwidthLagsButNeverExceedsTheAccelerationLimit) {
  RateServo fast(1.0e9, 10.0), slow(2.0, 10.0);
  const double dt = 0.01, lag = 1.0 - std::exp(-2 * kPi * 10 * dt);
  fast.step(1.0, dt);
  EXPECT_NEAR(fast.rate(), lag, 1e-12);  // first-order: 1 - exp(-2 pi f dt)
  for (int i = 0; i < 200; ++i) fast.step(1.0, dt);
  EXPECT_NEAR(fast.rate(), 1.0, 1e-12);
  double prev = 0.0;
  for (int i = 0; i < 60; ++i) {
    slow.step(1.0, dt);
    EXPECT_LE(slow.rate() - prev, 2.0 * dt * (1 + 1e-12));
    prev = slow.rate();
  }
}

TEST(gatewayModels, StepperRampAndLostSteps) {
  StepperParams s;
  s.pulse_ramp = 10000.0;  // pulses/s^2
  StepperModel m(s, 0.0);
  const double dt = 0.01, f = 2000.0;
  m.step(f * s.microstep_angle(), dt);
  EXPECT_NEAR(m.pulse_rate(), 100.0, 1e-9);  // 10000 * 0.01
  for (int i = 0; i < 30; ++i) m.step(f * s.microstep_angle(), dt);
  EXPECT_NEAR(m.pulse_rate(), f, 1e-9);
  EXPECT_EQ(m.pulses(), m.position());
  m.lose_steps(4);
  const std::int64_t before = m.pulses();
  for (int i = 0; i < 10; ++i) m.step(f * s.microstep_angle(), dt);
  const std::int64_t sent = m.pulses() - before;
  EXPECT_EQ(sent, 200);
  EXPECT_EQ(m.pulses() - m.position(), sent / 4);  // one in four never moved the motor
}
