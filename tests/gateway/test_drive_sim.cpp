// hil-drive-sim's bench without the network: Modbus exceptions for what a drive would
// refuse, CiA 402 enabling, and lockstep stepping only on the cycle registers.
#include "helpers.hpp"

#include "hil/drive_sim/bench.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/cia402/objects.hpp"
#include "hil/gateway/modbus/params.hpp"
#include "hil/gateway/modbus/registers.hpp"

#include <gtest/gtest.h>

using hil::drive_sim::Answer;
using hil::drive_sim::Bench;
using namespace hil::gateway;
using namespace hil::gateway::modbus;
namespace cia402 = hil::cia402;
using gwtest::kDeg;

namespace {

GatewayParams modbus_params() {
  GatewayParams p = gwtest::params();
  p.backend = "modbus";
  p.gimbal.map.encoder_counts_per_rev = 4096;
  p.gimbal.map.command_unit = p.gimbal.map.feedback_unit = VelocityUnit::kDegS;
  p.gimbal.map.command_lsb = p.gimbal.map.feedback_lsb = 0.1;
  p.stepper.command_lsb = 0.001;
  EXPECT_TRUE(checkGatewayParams(p, backends()).empty());
  return p;
}

std::vector<std::uint16_t> words(const RegisterObject& o, std::int64_t v) { return *encode(o, WordOrder::kHighFirst, v); }

std::int64_t value(Bench& b, int unit, const RegisterObject& o) {
  std::vector<std::uint16_t> w;
  EXPECT_EQ(b.read(unit, o.address, o.words, w), Answer::kOk);
  return decode(o, WordOrder::kHighFirst, w.data());
}

void enable(Bench& b, int unit, const RegisterLayout& l) {
  for (std::uint16_t cw : {cia402::cw::kShutdown, cia402::cw::kSwitchOn, cia402::cw::kEnableOperation})
    ASSERT_EQ(b.write(unit, l.controlword.address, words(l.controlword, cw)), Answer::kOk);
}

std::vector<std::uint16_t> cycle(std::uint32_t dt_us, std::uint32_t k) {
  return {static_cast<std::uint16_t>(dt_us >> 16), static_cast<std::uint16_t>(dt_us & 0xFFFF),
          static_cast<std::uint16_t>(k >> 16), static_cast<std::uint16_t>(k & 0xFFFF)};
}

}  // namespace

TEST(driveSimBench, RefusesWhatADriveWouldWithTheRightException) {
  const GatewayParams p = modbus_params();
  const RegisterLayout& l = modbus_params(p).layout;
  Bench b(p);
  // Read-only object, an address outside the layout, half a 32-bit object, a velocity over the limit.
  EXPECT_EQ(b.write(1, l.statusword.address, {0x000F}), Answer::kIllegalAddress);
  EXPECT_EQ(b.write(1, 0x1234, {1}), Answer::kIllegalAddress);
  EXPECT_EQ(b.write(1, l.target_velocity.address, {0x0001}), Answer::kIllegalAddress);
  EXPECT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 601)), Answer::kIllegalValue);  // 60.1 deg/s
  EXPECT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 600)), Answer::kOk);
  EXPECT_EQ(b.write(1, l.mode.address, words(l.mode, 1)), Answer::kIllegalValue);  // only velocity mode
  std::vector<std::uint16_t> w;
  EXPECT_EQ(b.read(1, 0x1234, 1, w), Answer::kIllegalAddress);
  EXPECT_EQ(b.read(9, l.statusword.address, 1, w), Answer::kSilent);  // nobody at unit 9
  const auto log = b.take_log();
  ASSERT_EQ(log.size(), 3u);  // refused requests before decoding are not writes that reached a drive
  EXPECT_FALSE(log[0].accepted);
  EXPECT_EQ(log[0].value, 601);
  EXPECT_TRUE(log[1].accepted);
}

TEST(driveSimBench, DrivesMoveOnlyWhenEnabledAndOnlyOnCycleWrites) {
  const GatewayParams p = modbus_params();
  const RegisterLayout& l = modbus_params(p).layout;
  Bench b(p);
  ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);  // 10 deg/s
  ASSERT_EQ(b.write(modbus_params(p).sync_unit_id, modbus_params(p).sync_address, cycle(10000, 1)), Answer::kOk);
  EXPECT_EQ(value(b, 1, l.actual_position), 0) << "not enabled: does not move";
  EXPECT_FALSE(cia402::operation_enabled(static_cast<std::uint16_t>(value(b, 1, l.statusword))));
  enable(b, 1, l);
  EXPECT_TRUE(cia402::operation_enabled(static_cast<std::uint16_t>(value(b, 1, l.statusword))));
  EXPECT_EQ(value(b, 1, l.actual_position), 0) << "no cycle write, no motion";
  for (std::uint32_t k = 2; k <= 101; ++k)
    ASSERT_EQ(b.write(modbus_params(p).sync_unit_id, modbus_params(p).sync_address, cycle(10000, k)), Answer::kOk);
  // 100 cycles of 10 ms at 10 deg/s (accel 1e5 deg/s^2: 0.5 ms ramp) = 9.9995 deg = 113.77 counts.
  EXPECT_EQ(value(b, 1, l.actual_position), 114);
  EXPECT_EQ(value(b, 1, l.actual_velocity), 100);
  EXPECT_EQ(b.cycles(), 101u);
}

// Realtime: the server steps the drives on its clock and the gateway writes and reads in
// between. A write must not change what a drive reports: the velocity read after the
// gateway's target write is the mean rate of the last step, as before the write.
TEST(driveSimBench, AWriteDoesNotZeroTheReportedVelocity) {
  const GatewayParams p = modbus_params();
  const RegisterLayout& l = modbus_params(p).layout;
  Bench b(p);
  enable(b, 1, l);
  ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);  // 10 deg/s
  b.step(0.01);  // the clock
  b.step(0.01);
  ASSERT_EQ(value(b, 1, l.actual_velocity), 100);  // 10 deg/s held over the whole step
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);
    EXPECT_EQ(value(b, 1, l.actual_velocity), 100) << "after write " << k;
    ASSERT_EQ(b.write(1, l.controlword.address, words(l.controlword, cia402::cw::kEnableOperation)), Answer::kOk);
    EXPECT_EQ(value(b, 1, l.actual_velocity), 100) << "after controlword " << k;
    b.step(0.01);
  }
  // A new target shows in the velocity only once the drive has run on it.
  ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, -200)), Answer::kOk);
  EXPECT_EQ(value(b, 1, l.actual_velocity), 100);
  b.step(0.01);
  // -20 deg/s after a 0.3 ms ramp at 1e5 deg/s^2 from +10: a mean of -19.55 deg/s.
  EXPECT_NEAR(static_cast<double>(value(b, 1, l.actual_velocity)), -195.5, 1.0);
}
