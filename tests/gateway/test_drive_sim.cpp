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

namespace {

std::uint16_t statusword(Bench& b, int unit, const RegisterLayout& l) {
  return static_cast<std::uint16_t>(value(b, unit, l.statusword));
}

// Gimbal drive 1 enabled at 10 deg/s with a 100 ms watchdog and the given reaction.
Bench watched(const GatewayParams& p, std::int64_t abort_connection) {
  const RegisterLayout& l = modbus_params(p).layout;
  Bench b(p);
  EXPECT_EQ(b.write(1, l.comm_timeout.address, words(l.comm_timeout, 100)), Answer::kOk);
  EXPECT_EQ(b.write(1, l.abort_connection.address, words(l.abort_connection, abort_connection)), Answer::kOk);
  enable(b, 1, l);
  EXPECT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);
  return b;
}

}  // namespace

// The drive-side communication watchdog: no valid write for comm_timeout -> quick stop
// (statusword bit 5 clear, ramp to zero at the drive's acceleration limit), then at
// standstill the fault abort_connection asks for, error code 0x8130.
TEST(driveSimWatchdog, ASilentMasterMeansQuickStopThenFault) {
  GatewayParams p = modbus_params();
  p.gimbal.accel_max = 100.0 * kDeg;  // a visible ramp: 10 deg/s in 0.1 s
  const RegisterLayout& l = modbus_params(p).layout;
  Bench b = watched(p, 1);
  for (int k = 0; k < 10; ++k) b.step(0.01);  // 100 ms of silence, now
  EXPECT_TRUE(cia402::operation_enabled(statusword(b, 1, l)));
  EXPECT_TRUE(b.take_events().empty());
  b.step(0.01);  // trips at its start: 100 ms without a valid write
  const std::uint16_t sw = statusword(b, 1, l);
  EXPECT_EQ(cia402::state_of(sw), cia402::State::kQuickStopActive);
  EXPECT_FALSE(sw & cia402::sw::kQuickStop);
  auto ev = b.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].unit, 1);
  EXPECT_NE(ev[0].what.find("no valid write for 0.100 s (comm_timeout 100 ms): quick stop, then fault"), std::string::npos)
      << ev[0].what;
  // The ramp: never faster than the acceleration limit, down to zero.
  std::int64_t prev = value(b, 1, l.actual_velocity);
  int steps = 0;
  while (cia402::state_of(statusword(b, 1, l)) == cia402::State::kQuickStopActive && steps < 100) {
    // A target written meanwhile does not restart the motor.
    b.step(0.01);
    ++steps;
    const std::int64_t v = value(b, 1, l.actual_velocity);
    EXPECT_LE(prev - v, 10) << "more than 1 deg/s (100 deg/s^2 over 10 ms) in one step";
    EXPECT_LE(v, prev);
    prev = v;
  }
  EXPECT_GE(steps, 9);
  EXPECT_LE(steps, 11);
  EXPECT_TRUE(cia402::fault(statusword(b, 1, l)));
  EXPECT_EQ(value(b, 1, l.error_code), cia402::kErrorHeartbeat);
  ev = b.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].what.find("stopped: fault, error code 0x8130"), std::string::npos) << ev[0].what;
  // Nothing moves it until a fault reset and a new enable.
  ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);
  for (int k = 0; k < 5; ++k) b.step(0.01);
  EXPECT_EQ(value(b, 1, l.actual_velocity), 0);  // (velocities are step means: 0 from the next step on)
  ASSERT_EQ(b.write(1, l.controlword.address, words(l.controlword, 0)), Answer::kOk);
  ASSERT_EQ(b.write(1, l.controlword.address, words(l.controlword, cia402::cw::kFaultReset)), Answer::kOk);
  EXPECT_EQ(value(b, 1, l.error_code), 0);
  enable(b, 1, l);
  ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);
  b.step(0.01);
  EXPECT_GT(value(b, 1, l.actual_velocity), 0);
}

TEST(driveSimWatchdog, ValidWritesKeepItQuietAndRefusedOnesDoNot) {
  const GatewayParams p = modbus_params();
  const RegisterLayout& l = modbus_params(p).layout;
  Bench b = watched(p, 1);
  for (int k = 0; k < 100; ++k) {  // a second of a live master
    ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);
    b.step(0.01);
  }
  EXPECT_TRUE(cia402::operation_enabled(statusword(b, 1, l)));
  EXPECT_TRUE(b.take_events().empty());
  // Reads are no proof of life, and neither are refused writes (61 deg/s is over the limit).
  for (int k = 0; k < 10; ++k) {
    statusword(b, 1, l);
    EXPECT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 610)), Answer::kIllegalValue);
    b.step(0.01);
  }
  // Quick stop at 1e5 deg/s^2: at standstill within the step, so already in fault.
  EXPECT_EQ(cia402::state_of(statusword(b, 1, l)), cia402::State::kFault);
  EXPECT_EQ(b.take_events().size(), 2u);
  // Other drives of the bus keep their own watchdog: the stepper was never given one.
  EXPECT_EQ(b.control(p.stepper.unit_id)->state(), cia402::State::kSwitchOnDisabled);
}

TEST(driveSimWatchdog, TheReactionFollowsAbortConnectionAndZeroIsOff) {
  const GatewayParams p = modbus_params();
  const RegisterLayout& l = modbus_params(p).layout;
  struct Case {
    std::int64_t option;
    cia402::State end;
  };
  for (const Case c : {Case{2, cia402::State::kSwitchOnDisabled}, Case{3, cia402::State::kQuickStopActive},
                       Case{0, cia402::State::kOperationEnabled}}) {
    Bench b = watched(p, c.option);
    for (int k = 0; k < 20; ++k) b.step(0.01);
    EXPECT_EQ(b.control(1)->state(), c.end) << "abort_connection " << c.option;
    EXPECT_EQ(value(b, 1, l.error_code), 0) << "only option 1 is a fault";
    EXPECT_EQ(value(b, 1, l.actual_velocity), c.option == 0 ? 100 : 0) << "abort_connection " << c.option;
  }
  // comm_timeout 0 (never written: the drive's default) is no watchdog.
  Bench b(p);
  enable(b, 1, l);
  for (int k = 0; k < 100; ++k) b.step(0.01);
  EXPECT_TRUE(b.control(1)->operation_enabled());
  EXPECT_EQ(b.write(1, l.abort_connection.address, words(l.abort_connection, 4)), Answer::kIllegalValue);
}

// Lockstep: the cycle registers are the clock and come after the cycle's target
// velocities, so a gateway in step never trips it; one that stops writing targets does.
TEST(driveSimWatchdog, LockstepCountsCycles) {
  const GatewayParams p = modbus_params();
  const RegisterLayout& l = modbus_params(p).layout;
  const auto& mp = modbus_params(p);
  Bench b = watched(p, 1);
  for (std::uint32_t k = 1; k <= 200; ++k) {
    ASSERT_EQ(b.write(1, l.target_velocity.address, words(l.target_velocity, 100)), Answer::kOk);
    ASSERT_EQ(b.write(mp.sync_unit_id, mp.sync_address, cycle(10000, k)), Answer::kOk);
  }
  EXPECT_TRUE(b.control(1)->operation_enabled());
  for (std::uint32_t k = 201; k <= 211; ++k) ASSERT_EQ(b.write(mp.sync_unit_id, mp.sync_address, cycle(10000, k)), Answer::kOk);
  EXPECT_FALSE(b.control(1)->operation_enabled());
}

// Torque mode: a gimbal drive takes cyclic synchronous torque (mode 10) and torques
// within its limit, reports its rated torque, applies the target torque only while
// enabled and on cycle writes, and does not move the gimbal; the stepper keeps velocity
// mode and takes no torque.
TEST(driveSimBench, TorqueModeGimbalsAreIdealAmplifiersThatRefuseWhatTheyCannotApply) {
  GatewayParams p = modbus_params();
  p.gimbal_mode = GimbalMode::kTorque;
  p.gimbal.torque_max = 0.5;
  p.gimbal.map.rated_torque = 0.25;  // one LSB: 0.25 mN m at the gimbal (gear 1)
  ASSERT_TRUE(checkGatewayParams(p, backends()).empty());
  const RegisterLayout& l = modbus_params(p).layout;
  const int sync = modbus_params(p).sync_unit_id, at = modbus_params(p).sync_address;
  Bench b(p);
  EXPECT_EQ(value(b, 1, l.rated_torque), 250) << "mN m";
  EXPECT_EQ(b.write(1, l.mode.address, words(l.mode, 3)), Answer::kIllegalValue) << "a torque drive is not velocity";
  EXPECT_EQ(b.write(1, l.mode.address, words(l.mode, 10)), Answer::kOk);
  EXPECT_EQ(b.write(5, l.mode.address, words(l.mode, 10)), Answer::kIllegalValue) << "the stepper stays velocity";
  EXPECT_EQ(b.write(5, l.target_torque.address, words(l.target_torque, 10)), Answer::kIllegalValue);
  // 0.5 N m = 2000 per mille of 0.25 N m; one LSB more is rounding, two are over the limit.
  EXPECT_EQ(b.write(1, l.target_torque.address, words(l.target_torque, 2002)), Answer::kIllegalValue);
  EXPECT_EQ(b.write(1, l.target_torque.address, words(l.target_torque, -2001)), Answer::kOk);
  EXPECT_EQ(b.write(1, l.actual_torque.address, words(l.actual_torque, 5)), Answer::kIllegalAddress) << "read-only";
  ASSERT_EQ(b.write(1, l.target_torque.address, words(l.target_torque, 1200)), Answer::kOk);
  ASSERT_EQ(b.write(sync, at, cycle(1000, 1)), Answer::kOk);
  EXPECT_EQ(value(b, 1, l.actual_torque), 0) << "not enabled: applies nothing";
  enable(b, 1, l);
  EXPECT_EQ(value(b, 1, l.actual_torque), 0) << "no cycle write, nothing applied yet";
  ASSERT_EQ(b.write(sync, at, cycle(1000, 2)), Answer::kOk);
  EXPECT_EQ(value(b, 1, l.actual_torque), 1200);
  EXPECT_EQ(value(b, 1, l.actual_position), 0) << "the gimbal's motion is the plant's";
  EXPECT_EQ(value(b, 1, l.actual_velocity), 0);
  // A quick stop takes the torque off at the next cycle.
  ASSERT_EQ(b.write(1, l.controlword.address, words(l.controlword, cia402::cw::kQuickStop)), Answer::kOk);
  ASSERT_EQ(b.write(sync, at, cycle(1000, 3)), Answer::kOk);
  EXPECT_EQ(value(b, 1, l.actual_torque), 0);
}
