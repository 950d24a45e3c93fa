// Stepper microstep accounting: fractional carry, soft limits, reversals, holding.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using hil::gateway::Gateway;
using hil::gateway::GatewayParams;
using hil::gateway::SimDriveBackend;
using namespace gwtest;

namespace {

constexpr double kDt = 0.01;
constexpr double kMu = 1.8 * kDeg / 256.0;  // default microstep angle

// The stepper drive model alone (gimbals at rest), as the gateway drives it each step.
// Limits put the whole gateway in SAFE (gatewayStepperLimit below); here the drive's
// own accounting at and away from a limit is what is tested.
struct StepperRig {
  explicit StepperRig(const GatewayParams& p) : drive(p) {
    last.stepper_microsteps = drive.read().stepper_microsteps;
    last.stepper_angle = drive.read().stepper_angle;
  }
  hil::ActuatorStateData step(double stepper_rate) {
    drive.write_rates(Eigen::VectorXd::Zero(4), stepper_rate);
    drive.cycle(kDt);
    const auto& r = drive.read();
    last.stepper_microsteps = r.stepper_microsteps;
    last.stepper_angle = r.stepper_angle;
    last.stepper_rate = r.stepper_rate;
    last.fault_bits = r.stepper_limited ? hil::kFaultStepperLimit : 0u;
    return last;
  }
  double carry() const { return drive.stepper_carry(); }
  SimDriveBackend drive;
  hil::ActuatorStateData last;
};

GatewayParams wide_limits() {
  GatewayParams p = params();
  p.stepper.angle_min = -1.0e4 * kDeg;
  p.stepper.angle_max = 1.0e4 * kDeg;
  return p;
}

// Position from microsteps, as the hardware has it.
void expect_on_microstep(const hil::ActuatorStateData& s, const GatewayParams& p) {
  const double mu = p.stepper.microstep_angle();
  EXPECT_DOUBLE_EQ(s.stepper_angle, static_cast<double>(s.stepper_microsteps) * mu + p.stepper.home_offset);
}

}  // namespace

TEST(gatewayStepper, FiftyDegPerSecondCarriesTheFraction) {
  // 50 deg/s * 0.01 s = 0.5 deg = 71 1/9 microsteps of 1.8/256 deg per step.
  const GatewayParams p = wide_limits();
  ASSERT_DOUBLE_EQ(p.stepper.microstep_angle(), kMu);
  StepperRig rig(p);
  const double per_step = 50 * kDeg * kDt / kMu;
  ASSERT_NEAR(per_step, 71.0 + 1.0 / 9.0, 1e-9);
  std::int64_t prev = 0;
  double prev_angle = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const auto s = rig.step(50 * kDeg);
    const std::int64_t moved = s.stepper_microsteps - prev;
    EXPECT_TRUE(moved == 71 || moved == 72) << "step " << k << " moved " << moved;
    EXPECT_NEAR(static_cast<double>(s.stepper_microsteps), per_step * k, 0.5 + 1e-9) << "step " << k;
    expect_on_microstep(s, p);
    EXPECT_DOUBLE_EQ(s.stepper_rate, (s.stepper_angle - prev_angle) / kDt);
    EXPECT_LE(std::abs(rig.carry()), 0.5);
    EXPECT_FALSE(s.fault_bits & hil::kFaultStepperLimit);
    if (k % 9 == 0) {
      EXPECT_EQ(s.stepper_microsteps, 640 * k / 9) << "step " << k;  // whole again every 9 steps
    }
    prev = s.stepper_microsteps;
    prev_angle = s.stepper_angle;
  }
  EXPECT_EQ(prev, 71111);  // 1000 * 71 1/9 = 71111.1
}

TEST(gatewayStepper, VaryingCommandTracksItsIntegralWithinHalfAMicrostep) {
  const GatewayParams p = params();
  StepperRig rig(p);
  long double ideal = 0.0L;  // integral of the command, microsteps
  for (int k = 0; k < 1000; ++k) {
    const double r = 45 * kDeg * std::sin(0.013 * k) + 9 * kDeg * std::cos(0.31 * k) + 0.2 * kDeg;
    const auto s = rig.step(r);
    ideal += static_cast<long double>(r * kDt / kMu);
    EXPECT_LE(std::abs(static_cast<double>(ideal) - static_cast<double>(s.stepper_microsteps)), 0.5 + 1e-9)
        << "step " << k;
    expect_on_microstep(s, p);
  }
}

TEST(gatewayStepper, SlowCommandEmitsSingleMicrostepsAndHoldsOnZero) {
  const GatewayParams p = params();
  StepperRig rig(p);
  const double r = 0.3 * kMu / kDt;  // 0.3 microstep per step
  for (int k = 1; k <= 100; ++k) {
    const auto s = rig.step(r);
    EXPECT_NEAR(static_cast<double>(s.stepper_microsteps), 0.3 * k, 0.5 + 1e-9);
  }
  const std::int64_t held = rig.last.stepper_microsteps;
  EXPECT_EQ(held, 30);
  for (int k = 0; k < 100; ++k) {
    const auto s = rig.step(0.0);
    EXPECT_EQ(s.stepper_microsteps, held);
    EXPECT_EQ(s.stepper_rate, 0.0);
  }
}

TEST(gatewayStepper, StopsExactlyAtTheUpperLimitAndReversesAway) {
  GatewayParams p = params();
  p.stepper_angle_init = 170 * kDeg;
  StepperRig rig(p);
  const std::int64_t limit = 25600;  // 180 deg / (1.8/256 deg)
  bool reached = false;
  for (int k = 0; k < 60; ++k) {
    const auto s = rig.step(50 * kDeg);
    ASSERT_LE(s.stepper_microsteps, limit) << "step " << k;
    EXPECT_LE(s.stepper_angle, 180 * kDeg + 1e-12);
    if (s.stepper_microsteps == limit) reached = true;
    // The fault comes with the interval in which the limit stopped the motion, and stays while pushed.
    EXPECT_EQ(static_cast<bool>(s.fault_bits & hil::kFaultStepperLimit), reached) << "step " << k;
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(rig.last.stepper_angle, 180 * kDeg, 1e-12);
  EXPECT_EQ(rig.last.stepper_rate, 0.0);
  EXPECT_EQ(rig.carry(), 0.0);  // nothing wound up against the limit

  // Commanded away: moves at once, by exactly the command (no stored push to undo).
  const auto back = rig.step(-50 * kDeg);
  EXPECT_EQ(back.stepper_microsteps, limit - 71);
  EXPECT_FALSE(back.fault_bits & hil::kFaultStepperLimit);
  EXPECT_LT(back.stepper_rate, 0.0);
}

TEST(gatewayStepper, StopsExactlyAtTheLowerLimit) {
  GatewayParams p = params();
  p.stepper_angle_init = -170 * kDeg;
  StepperRig rig(p);
  for (int k = 0; k < 60; ++k) {
    const auto s = rig.step(-50 * kDeg);
    ASSERT_GE(s.stepper_microsteps, -25600) << "step " << k;
  }
  EXPECT_EQ(rig.last.stepper_microsteps, -25600);
  EXPECT_NEAR(rig.last.stepper_angle, -180 * kDeg, 1e-12);
  EXPECT_TRUE(rig.last.fault_bits & hil::kFaultStepperLimit);
  const auto zero = rig.step(0.0);  // resting on the limit is not a fault
  EXPECT_FALSE(zero.fault_bits & hil::kFaultStepperLimit);
  EXPECT_EQ(rig.step(50 * kDeg).stepper_microsteps, -25600 + 71);
}

TEST(gatewayStepper, LimitBetweenMicrostepsStopsOnTheLastOneInside) {
  GatewayParams p = params();
  p.stepper.home_offset = 0.004 * kDeg;  // the +-180 deg limits now fall between microsteps
  p.stepper_angle_init = 175 * kDeg;
  StepperRig rig(p);
  for (int k = 0; k < 30; ++k) rig.step(50 * kDeg);
  const auto& s = rig.last;
  EXPECT_EQ(s.stepper_microsteps, 25599);  // floor((180 - 0.004) / (1.8/256))
  EXPECT_LE(s.stepper_angle, 180 * kDeg);
  EXPECT_GT(s.stepper_angle + kMu, 180 * kDeg);  // one more microstep would be past it
  expect_on_microstep(s, p);
  EXPECT_TRUE(s.fault_bits & hil::kFaultStepperLimit);

  for (int k = 0; k < 800; ++k) rig.step(-50 * kDeg);  // 400 deg of command: past -180
  EXPECT_EQ(rig.last.stepper_microsteps, -25600);  // ceil((-180 - 0.004) / (1.8/256))
  EXPECT_GE(rig.last.stepper_angle, -180 * kDeg);
}

TEST(gatewayStepper, ReversalReturnsExactlyToTheStart) {
  const GatewayParams p = params();
  StepperRig rig(p);
  for (double r : {50 * kDeg, 37 * kDeg, 3.3 * kDeg}) {
    const std::int64_t start = rig.last.stepper_microsteps;
    for (int k = 0; k < 13; ++k) EXPECT_GT(rig.step(r).stepper_rate, 0.0);
    const std::int64_t out = rig.last.stepper_microsteps;
    EXPECT_NEAR(static_cast<double>(out - start), 13 * r * kDt / kMu, 0.5 + 1e-9);
    for (int k = 0; k < 13; ++k) EXPECT_LT(rig.step(-r).stepper_rate, 0.0);
    EXPECT_EQ(rig.last.stepper_microsteps, start) << "rate " << r / kDeg << " deg/s";
  }
}

TEST(gatewayStepper, ExactlyHalfAMicrostepWaitsForTheNextHalf) {
  // Binary-exact numbers: 1/1024 rad microsteps, dt = 1/16 s, 1/128 rad/s = 0.5 microstep per step.
  GatewayParams p = params();
  p.stepper.step_angle = 1.0 / 1024.0;
  p.stepper.microsteps = 1;
  const double dt = 1.0 / 16.0;
  Gateway gw = make_gateway(p);
  ASSERT_TRUE(gw.submit(cmd(0, 0.0, 1.0 / 128.0, dt), 0.0));
  EXPECT_EQ(gw.advance(dt, 0.0).stepper_microsteps, 0);  // a tie is not yet a pulse
  const auto& sim = dynamic_cast<const SimDriveBackend&>(gw.backend());
  EXPECT_EQ(sim.stepper_carry(), 0.5);
  ASSERT_TRUE(gw.submit(cmd(1, 0.0, 1.0 / 128.0, dt), dt));
  EXPECT_EQ(gw.advance(dt, dt).stepper_microsteps, 1);
  EXPECT_EQ(sim.stepper_carry(), 0.0);
  ASSERT_TRUE(gw.submit(cmd(2, 0.0, -1.0 / 128.0, dt), 2 * dt));
  EXPECT_EQ(gw.advance(dt, 2 * dt).stepper_microsteps, 1);  // -0.5: a tie the other way
  EXPECT_EQ(sim.stepper_carry(), -0.5);
}

TEST(gatewayStepper, InitialAngleIsRoundedToAMicrostep) {
  GatewayParams p = params();
  p.stepper_angle_init = 10.001 * kDeg;
  Gateway gw = make_gateway(p);
  EXPECT_EQ(gw.last().stepper_microsteps, std::llround(10.001 / 0.00703125));
  expect_on_microstep(gw.last(), p);
}

// At the gateway a soft limit is a backend fault: SAFE, named, and left only once the
// cause is gone and the resume rule is met (here: hold-off 0, a command away from it).
TEST(gatewayStepperLimit, ReachingALimitIsSafeWithTheAngleNamed) {
  GatewayParams p = params();
  p.stepper_angle_init = 179.5 * kDeg;
  p.resume_holdoff_s = 0.0;
  Gateway gw = make_gateway(p);
  std::uint64_t k = 0;
  hil::ActuatorStateData s;
  for (; k < 10 && !gw.safe(); ++k) {
    ASSERT_TRUE(gw.submit(cmd(k, 0.0, 50 * kDeg), k * kDt));
    s = gw.advance(kDt, k * kDt);
  }
  ASSERT_TRUE(s.safe);
  EXPECT_EQ(s.stepper_microsteps, 25600);  // exactly on the limit, never one past
  EXPECT_TRUE(s.fault_bits & hil::kFaultStepperLimit);
  EXPECT_NE(s.safe_reason.find("stepper soft limit reached at 180 deg"), std::string::npos) << s.safe_reason;
  // SAFE holds the stepper even though the command still pushes.
  ASSERT_TRUE(gw.submit(cmd(k, 0.0, 50 * kDeg), k * kDt));
  s = gw.advance(kDt, k * kDt);
  ++k;
  EXPECT_EQ(s.stepper_rate, 0.0);
  // The cause is gone (nothing pushes in SAFE): the next command, away, moves at once.
  ASSERT_TRUE(gw.submit(cmd(k, 0.0, -50 * kDeg), k * kDt));
  s = gw.advance(kDt, k * kDt);
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_EQ(s.stepper_microsteps, 25600 - 71);
}
