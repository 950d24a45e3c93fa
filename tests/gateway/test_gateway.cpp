// Command validation, counters, fault bits, watchdog, constructor refusals.
#include "helpers.hpp"

#include "hil/gateway/modbus/params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using hil::ActuatorCommandData;
using hil::RejectReason;
using hil::gateway::Gateway;
using hil::gateway::GatewayParams;
using hil::gateway::OverLimitPolicy;
using namespace gwtest;

namespace {

constexpr double kDt = 0.01;

// A gateway on a spy backend, already running on an accepted command of 0.2 rad/s.
struct Rig {
  explicit Rig(GatewayParams p = params()) : gw(p, std::make_unique<SpyBackend>(p, &writes)) {
    EXPECT_TRUE(gw.submit(cmd(0, 0.2, 0.1), 0.0));
    gw.advance(kDt, 0.0);
  }
  std::vector<SpyBackend::Write> writes;
  Gateway gw;
};

// Every setpoint that reached the drives equals the good command's.
void expect_only_good_setpoints(const std::vector<SpyBackend::Write>& writes) {
  for (const auto& w : writes) {
    EXPECT_TRUE(w.gimbal.isApprox(Eigen::VectorXd::Constant(4, 0.2)));
    EXPECT_DOUBLE_EQ(w.stepper, 0.1);
  }
}

}  // namespace

TEST(gatewaySubmit, NotFiniteIsRejectedCountedAndNeverReachesADrive) {
  Rig rig;
  auto bad_gimbal = cmd(1, 0.2, 0.1);
  bad_gimbal.gimbal_rate_cmd(2) = kNaN;
  auto bad_stepper = cmd(2, 0.2, kInf);
  auto bad_time = cmd(3, 0.2, 0.1);
  bad_time.t_s = kNaN;
  auto bad_wheel = cmd(4, 0.2, 0.1);
  bad_wheel.wheel_speed_cmd = Eigen::VectorXd::Constant(4, 1047.2);
  bad_wheel.wheel_speed_cmd(0) = -kInf;

  double t = kDt;
  for (const auto& c : {bad_gimbal, bad_stepper, bad_time, bad_wheel}) {
    RejectReason why = RejectReason::kCount;
    EXPECT_FALSE(rig.gw.submit(c, t));
    EXPECT_FALSE(rig.gw.submit(c, t, &why));
    EXPECT_EQ(why, RejectReason::kNotFinite);
    const auto s = rig.gw.advance(kDt, t);
    EXPECT_TRUE(s.fault_bits & hil::kFaultCommandRejected);
    EXPECT_TRUE(s.gimbal_rate.isApprox(Eigen::VectorXd::Constant(4, 0.2)));  // still the good command
    t += kDt;
  }
  const auto& s = rig.gw.last();
  EXPECT_EQ(s.rejected[idx(RejectReason::kNotFinite)], 8u);
  EXPECT_EQ(s.rejected[idx(RejectReason::kWrongSize)], 0u);
  EXPECT_EQ(s.commands_accepted, 1u);
  EXPECT_EQ(rig.gw.active_command().step, 0u);
  expect_only_good_setpoints(rig.writes);
}

TEST(gatewaySubmit, NonFiniteClockIsRefused) {
  Rig rig;
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(rig.gw.submit(cmd(1, 0.2, 0.1), kNaN, &why));
  EXPECT_EQ(why, RejectReason::kNotFinite);
}

TEST(gatewaySubmit, WrongSizeIsRejectedAndCounted) {
  Rig rig;
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(rig.gw.submit(cmd(1, Eigen::VectorXd::Constant(3, 0.2), 0.1), kDt, &why));
  EXPECT_EQ(why, RejectReason::kWrongSize);
  EXPECT_FALSE(rig.gw.submit(cmd(2, Eigen::VectorXd::Constant(5, 0.2), 0.1), kDt, &why));
  EXPECT_FALSE(rig.gw.submit(cmd(3, Eigen::VectorXd(), 0.1), kDt, &why));
  auto wheels2 = cmd(4, 0.2, 0.1);
  wheels2.wheel_speed_cmd = Eigen::VectorXd::Constant(2, 1000.0);
  EXPECT_FALSE(rig.gw.submit(wheels2, kDt, &why));
  EXPECT_EQ(why, RejectReason::kWrongSize);
  const auto s = rig.gw.advance(kDt, kDt);
  EXPECT_EQ(s.rejected[idx(RejectReason::kWrongSize)], 4u);
  EXPECT_TRUE(s.fault_bits & hil::kFaultCommandRejected);
  expect_only_good_setpoints(rig.writes);

  // No wheel entries, or exactly N, are both fine.
  auto wheels4 = cmd(5, 0.2, 0.1);
  wheels4.wheel_speed_cmd = Eigen::VectorXd::Constant(4, 1000.0);
  EXPECT_TRUE(rig.gw.submit(wheels4, 2 * kDt));
  EXPECT_TRUE(rig.gw.submit(cmd(6, 0.2, 0.1), 2 * kDt));
  EXPECT_EQ(rig.gw.advance(kDt, 2 * kDt).commands_accepted, 3u);
}

TEST(gatewaySubmit, OverLimitIsRejectedUnderRejectPolicy) {
  Rig rig;
  const double g_max = rig.gw.params().gimbal.rate_max;
  const double s_max = rig.gw.params().stepper.rate_max;
  RejectReason why = RejectReason::kCount;
  auto fast_gimbal = cmd(1, 0.2, 0.1);
  fast_gimbal.gimbal_rate_cmd(3) = -g_max * (1 + 1e-9);
  EXPECT_FALSE(rig.gw.submit(fast_gimbal, kDt, &why));
  EXPECT_EQ(why, RejectReason::kOverLimit);
  EXPECT_FALSE(rig.gw.submit(cmd(2, 0.2, s_max * 1.5), kDt, &why));
  EXPECT_EQ(why, RejectReason::kOverLimit);
  const auto s = rig.gw.advance(kDt, kDt);
  EXPECT_EQ(s.rejected[idx(RejectReason::kOverLimit)], 2u);
  EXPECT_FALSE(s.fault_bits & hil::kFaultGimbalRateLimit);
  expect_only_good_setpoints(rig.writes);

  // Exactly at the limit is allowed, and reported as running at the limit.
  EXPECT_TRUE(rig.gw.submit(cmd(3, g_max, -s_max), 2 * kDt));
  const auto at = rig.gw.advance(kDt, 2 * kDt);
  EXPECT_TRUE(at.fault_bits & hil::kFaultGimbalRateLimit);
  EXPECT_FALSE(at.fault_bits & hil::kFaultCommandRejected);
}

TEST(gatewaySubmit, ClampPolicyClampsPerDriveAcceptsAndFlags) {
  GatewayParams p = params();
  p.over_limit = OverLimitPolicy::kClamp;
  p.gimbal.accel_max = kInf;  // ideal servo: achieved rate = setpoint
  Rig rig(p);
  const double g_max = p.gimbal.rate_max;
  const double s_max = p.stepper.rate_max;
  Eigen::VectorXd g(4);
  g << 2 * g_max, -3 * g_max, 0.1, -0.1;
  EXPECT_TRUE(rig.gw.submit(cmd(1, g, -2 * s_max), kDt));
  EXPECT_EQ(rig.gw.clamped(), 1u);
  const auto& a = rig.gw.active_command();
  EXPECT_DOUBLE_EQ(a.gimbal_rate_cmd(0), g_max);
  EXPECT_DOUBLE_EQ(a.gimbal_rate_cmd(1), -g_max);
  EXPECT_DOUBLE_EQ(a.gimbal_rate_cmd(2), 0.1);
  EXPECT_DOUBLE_EQ(a.stepper_rate_cmd, -s_max);
  const auto s = rig.gw.advance(kDt, kDt);
  EXPECT_TRUE(s.fault_bits & hil::kFaultGimbalRateLimit);
  EXPECT_FALSE(s.fault_bits & hil::kFaultCommandRejected);
  EXPECT_EQ(s.commands_accepted, 2u);
  EXPECT_EQ(s.rejected[idx(RejectReason::kOverLimit)], 0u);
  EXPECT_DOUBLE_EQ(s.gimbal_rate(0), g_max);
  EXPECT_DOUBLE_EQ(s.gimbal_rate(1), -g_max);
  EXPECT_LE(std::abs(s.stepper_rate), s_max + p.stepper.microstep_angle() / kDt);
  for (const auto& w : rig.writes) {
    EXPECT_LE(w.gimbal.cwiseAbs().maxCoeff(), g_max);
    EXPECT_LE(std::abs(w.stepper), s_max);
  }

  // Clamping never rescues a non-finite command.
  auto nan = cmd(2, 0.1);
  nan.gimbal_rate_cmd(1) = kNaN;
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(rig.gw.submit(nan, 2 * kDt, &why));
  EXPECT_EQ(why, RejectReason::kNotFinite);
}

TEST(gatewaySubmit, StaleAndDuplicateStepsAreRejected) {
  Gateway gw = make_gateway(params());
  EXPECT_TRUE(gw.submit(cmd(0, 0.1), 0.0));  // the first command may have step 0
  EXPECT_TRUE(gw.submit(cmd(5, 0.2), 0.0));
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(gw.submit(cmd(5, 0.3), 0.0, &why));  // duplicate
  EXPECT_EQ(why, RejectReason::kStale);
  EXPECT_FALSE(gw.submit(cmd(4, 0.3), 0.0, &why));  // older
  EXPECT_EQ(why, RejectReason::kStale);
  EXPECT_EQ(gw.active_command().step, 5u);
  EXPECT_DOUBLE_EQ(gw.active_command().gimbal_rate_cmd(0), 0.2);
  EXPECT_TRUE(gw.submit(cmd(6, 0.3), 0.0));  // gaps forward are fine
  const auto s = gw.advance(kDt, 0.0);
  EXPECT_EQ(s.rejected[idx(RejectReason::kStale)], 2u);
  EXPECT_EQ(s.commands_accepted, 3u);
  // A rejection in the interval is reported even if a good command followed it.
  EXPECT_TRUE(s.fault_bits & hil::kFaultCommandRejected);
}

TEST(gatewaySubmit, RejectedFaultBitLastsOneState) {
  Rig rig;
  EXPECT_FALSE(rig.gw.submit(cmd(0, 0.2), kDt));  // stale
  EXPECT_TRUE(rig.gw.advance(kDt, kDt).fault_bits & hil::kFaultCommandRejected);
  EXPECT_TRUE(rig.gw.submit(cmd(1, 0.2, 0.1), 2 * kDt));
  const auto s = rig.gw.advance(kDt, 2 * kDt);
  EXPECT_FALSE(s.fault_bits & hil::kFaultCommandRejected);
  EXPECT_EQ(s.rejected[idx(RejectReason::kStale)], 1u);  // counters are cumulative
}

TEST(gatewayAdvance, StateCarriesNominalWheelsAndInitialPosition) {
  GatewayParams p = params();
  p.gimbal_angle_init << -70 * kDeg, 0.0, 75 * kDeg, 0.0;
  p.stepper_angle_init = 10 * kDeg;
  Gateway gw = make_gateway(p);
  EXPECT_TRUE(gw.last().gimbal_angle.isApprox(p.gimbal_angle_init));
  const double mu = p.stepper.microstep_angle();
  EXPECT_EQ(gw.last().stepper_microsteps, std::llround(10 * kDeg / mu));
  EXPECT_DOUBLE_EQ(gw.last().stepper_angle, static_cast<double>(gw.last().stepper_microsteps) * mu);
  const auto s = gw.advance(kDt, 0.0);  // no command yet: drives at rest, arming, not SAFE
  EXPECT_FALSE(s.safe);
  EXPECT_EQ(s.fault_bits, static_cast<std::uint32_t>(hil::kFaultArming));
  EXPECT_TRUE(s.gimbal_angle.isApprox(p.gimbal_angle_init));
  EXPECT_TRUE(s.wheel_speed.isApprox(Eigen::VectorXd::Constant(4, p.wheel_speed_nominal)));
  EXPECT_EQ(s.commands_accepted, 0u);
  EXPECT_EQ(gw.active_command().gimbal_rate_cmd.size(), 4);
  EXPECT_EQ(gw.active_command().gimbal_rate_cmd.cwiseAbs().maxCoeff(), 0.0);
}

TEST(gatewayAdvance, NonPositiveDtMovesNothing) {
  Rig rig;
  const auto before = rig.gw.last();
  for (double dt : {0.0, -kDt, kNaN}) {
    const auto s = rig.gw.advance(dt, kDt);
    EXPECT_TRUE(s.gimbal_angle.isApprox(before.gimbal_angle));
    EXPECT_EQ(s.stepper_microsteps, before.stepper_microsteps);
    EXPECT_EQ(s.stepper_rate, 0.0);
  }
}

namespace {

// Lockstep service loop over 500 steps; every 50th command (from step 7) is bad when asked.
std::vector<hil::ActuatorStateData> run_lockstep(const GatewayParams& p, bool with_rejections) {
  Gateway gw = make_gateway(p);
  std::vector<hil::ActuatorStateData> out;
  for (std::uint64_t k = 0; k < 500; ++k) {
    const double x = static_cast<double>(k);
    auto c = cmd(k, 0.3 * std::sin(0.05 * x), 0.4 * std::cos(0.03 * x));
    const bool bad = with_rejections && k % 50 == 7;
    if (bad) c.gimbal_rate_cmd(1) = kNaN;
    gw.submit(c, c.t_s);
    auto s = gw.advance(kDt, c.t_s);
    s.step = k;
    s.t_s = c.t_s;
    EXPECT_FALSE(s.safe) << "step " << k;
    EXPECT_FALSE(s.fault_bits & hil::kFaultWatchdog) << "step " << k;
    EXPECT_EQ(static_cast<bool>(s.fault_bits & hil::kFaultCommandRejected), bad) << "step " << k;
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST(gatewayLockstep, OneCommandPerStepNeverTripsTheWatchdog) {
  GatewayParams p = params();
  p.watchdog_s = 0.005;  // even shorter than dt: now_s = cmd.t_s at both calls
  const auto s = run_lockstep(p, false);
  EXPECT_EQ(s.back().commands_accepted, 500u);
}

TEST(gatewayLockstep, SingleRejectionsStillYieldStatesWithoutTrippingTheWatchdog) {
  const auto s = run_lockstep(params(), true);  // watchdog 0.1 s > one missed 0.01 s step
  EXPECT_EQ(s.back().rejected[idx(RejectReason::kNotFinite)], 10u);
  EXPECT_EQ(s.back().commands_accepted, 490u);
}

TEST(gatewayLockstep, SameCommandsGiveTheSameNumbers) {
  const auto a = run_lockstep(params(), true);
  const auto b = run_lockstep(params(), true);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].gimbal_angle, b[k].gimbal_angle);
    EXPECT_EQ(a[k].gimbal_rate, b[k].gimbal_rate);
    EXPECT_EQ(a[k].stepper_microsteps, b[k].stepper_microsteps);
  }
  // The drives really moved, so the comparison above compares something.
  double g_max = 0.0;
  std::int64_t s_max = 0;
  for (const auto& s : a) {
    g_max = std::max(g_max, s.gimbal_angle.cwiseAbs().maxCoeff());
    s_max = std::max(s_max, std::abs(s.stepper_microsteps));
  }
  EXPECT_GT(g_max, 0.1);
  EXPECT_GT(s_max, 1000);
}

TEST(gatewayLockstep, RejectedCommandKeepsTheDrivesOnTheLastAcceptedOne) {
  GatewayParams p = params();
  p.gimbal.accel_max = kInf;
  Gateway gw = make_gateway(p);
  ASSERT_TRUE(gw.submit(cmd(0, 0.25), 0.0));
  gw.advance(kDt, 0.0);
  ASSERT_FALSE(gw.submit(cmd(1, 10.0), kDt));  // over limit
  const auto s = gw.advance(kDt, kDt);
  EXPECT_TRUE(s.gimbal_rate.isApprox(Eigen::VectorXd::Constant(4, 0.25)));
  EXPECT_NEAR(s.gimbal_angle(0), 0.25 * 2 * kDt, 1e-15);
  EXPECT_TRUE(s.fault_bits & hil::kFaultCommandRejected);
}

TEST(gatewayWatchdog, CommandLossEntersSafeRampsDownHoldsStepperAndResumes) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.0;  // resume at the first valid command (hold-off: gatewaySafe tests)
  p.gimbal.accel_max = 5.0;  // rad/s^2: 0.05 rad/s per 10 ms step
  const double a_dt = p.gimbal.accel_max * kDt;
  Gateway gw = make_gateway(p);
  double t = 0.0;
  std::uint64_t k = 0;
  // Spin up to 0.5 rad/s gimbals and a moving stepper.
  for (; k < 20; ++k, t += kDt) {
    ASSERT_TRUE(gw.submit(cmd(k, 0.5, 0.3), t));
    gw.advance(kDt, t);
  }
  const double last_accept = t - kDt;
  ASSERT_NEAR(gw.last().gimbal_rate(0), 0.5, 1e-12);

  // Commands stop. Not SAFE while now - last accepted <= watchdog_s.
  for (; t - last_accept <= p.watchdog_s - 1e-9; t += kDt) {
    const auto s = gw.advance(kDt, t);
    ASSERT_FALSE(s.safe) << "t - last = " << t - last_accept;
  }
  // Past it: SAFE, gimbal rates ramp down at most accel_max * dt per step, stepper holds.
  t += 0.5 * kDt;
  double prev_rate = gw.last().gimbal_rate(0);
  const std::int64_t held = gw.last().stepper_microsteps;
  int steps_to_zero = 0;
  for (int i = 0; i < 30; ++i, t += kDt) {
    const auto s = gw.advance(kDt, t);
    ASSERT_TRUE(s.safe);
    ASSERT_TRUE(s.fault_bits & hil::kFaultWatchdog);
    EXPECT_EQ(s.stepper_microsteps, held);
    EXPECT_EQ(s.stepper_rate, 0.0);
    // Mean rate over a step of a ramp changes by at most accel_max * dt.
    EXPECT_LE(std::abs(s.gimbal_rate(0) - prev_rate), a_dt * (1 + 1e-12));
    EXPECT_LE(s.gimbal_rate(0), prev_rate);
    prev_rate = s.gimbal_rate(0);
    if (s.gimbal_rate(0) > 0.0) ++steps_to_zero;
  }
  EXPECT_EQ(prev_rate, 0.0);
  EXPECT_EQ(steps_to_zero, 10);  // 0.5 rad/s at 0.05 rad/s per step (last step's mean is 0.025)
  EXPECT_FALSE(gw.submit(cmd(k - 1, 0.1), t));  // stale: does not leave SAFE
  EXPECT_TRUE(gw.advance(kDt, t).safe);

  // A valid command leaves SAFE at once and drives the gimbals again.
  t += kDt;
  ASSERT_TRUE(gw.submit(cmd(k, 0.1, 0.0), t));
  const auto s = gw.advance(kDt, t);
  EXPECT_FALSE(s.safe);
  EXPECT_FALSE(s.fault_bits & hil::kFaultWatchdog);
  EXPECT_NEAR(s.gimbal_rate(0), 0.025, 1e-12);  // from rest towards 0.1 rad/s at 0.05 rad/s per step
}

// Before its first command the gateway is arming: a state of its own (not SAFE, no
// watchdog), bounded by the arming time; then the watchdog period applies.
TEST(gatewayWatchdog, ArmingBeforeTheFirstCommandIsNotSafeButIsBounded) {
  auto p = params();
  p.arming_timeout_s = 2.0;
  Gateway gw = make_gateway(p);
  auto s = gw.advance(kDt, 100.0);  // first contact at 100 s
  EXPECT_FALSE(s.safe);
  EXPECT_EQ(s.fault_bits & ~hil::kFaultArming, 0u) << hil::fault_bit_names(s.fault_bits);
  EXPECT_TRUE(s.fault_bits & hil::kFaultArming);
  s = gw.advance(kDt, 101.9);  // far beyond the watchdog period, within the arming time
  EXPECT_FALSE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultArming);
  s = gw.advance(kDt, 102.01);  // the arming time is over: SAFE by the watchdog, named as such
  EXPECT_TRUE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultWatchdog);
  EXPECT_FALSE(s.fault_bits & hil::kFaultArming);
  EXPECT_NE(gw.safe_reason().find("no valid command since arming"), std::string::npos) << gw.safe_reason();
  EXPECT_NE(gw.safe_reason().find("limit 2 s"), std::string::npos) << gw.safe_reason();
  EXPECT_TRUE(gw.advance(kDt, kNaN).safe);
}

TEST(gatewayWatchdog, TheFirstCommandEndsArmingAndStartsTheWatchdog) {
  Gateway gw = make_gateway(params());
  EXPECT_TRUE(gw.advance(kDt, 100.0).fault_bits & hil::kFaultArming);
  ASSERT_TRUE(gw.submit(cmd(0, 0.1), 100.5));
  auto s = gw.advance(kDt, 100.5);
  EXPECT_FALSE(s.safe);
  EXPECT_FALSE(s.fault_bits & hil::kFaultArming);
  EXPECT_FALSE(gw.advance(kDt, 100.6).safe);
  s = gw.advance(kDt, 100.61);  // 0.11 s without a command: the watchdog's 0.1 s
  EXPECT_TRUE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultWatchdog);
  EXPECT_NE(gw.safe_reason().find("no valid command for"), std::string::npos) << gw.safe_reason();
}

TEST(gatewayWatchdog, NonFiniteClockAtAdvanceIsSafe) {
  Rig rig;
  EXPECT_TRUE(rig.gw.advance(kDt, kNaN).safe);
}

namespace {

void expect_refused(const GatewayParams& p, const std::string& key, const std::string& fragment) {
  try {
    Gateway gw = make_gateway(p);
    ADD_FAILURE() << "accepted, expected a refusal naming " << key;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("(" + key + ")"), std::string::npos) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

}  // namespace

TEST(gatewayConstruct, DefaultsAreAccepted) {
  EXPECT_TRUE(hil::gateway::checkGatewayParams(params()).empty());
  GatewayParams p = params();
  p.gimbal_angle_init.resize(0);  // empty = all zero
  EXPECT_NO_THROW(hil::gateway::make_gateway(p));
}

TEST(gatewayConstruct, RefusalsNameTheKeyAndTheNumbers) {
  {
    GatewayParams p = params();
    p.stepper.microsteps = 0;
    expect_refused(p, "gateway.stepper.microsteps", "expected integer in [1, 1000000], got 0");
  }
  {
    GatewayParams p = params();
    p.backend = "profibus";
    expect_refused(p, "gateway.backend", "'profibus'");
  }
  {
    // Registers hold integers: a modbus drive needs its resolution.
    GatewayParams p = params();
    p.backend = "modbus";
    expect_refused(p, "gateway.gimbal.command_lsb", "command_lsb > 0 with backend modbus, got 0");
  }
  {
    GatewayParams p = params();
    p.count = 0;
    expect_refused(p, "cluster.count", "got 0");
  }
  {
    GatewayParams p = params();
    p.count = 3;
    expect_refused(p, "initial.gimbal_deg", "got 4");
  }
  {
    GatewayParams p = params();
    p.watchdog_s = 0.0;
    expect_refused(p, "gateway.watchdog_s", "expected number in [1e-06, 3600] s, got 0");
  }
  {
    GatewayParams p = params();
    p.gimbal.rate_max = -1.0;
    expect_refused(p, "gateway.gimbal.rate_max_deg_s", "deg/s, got -57.2957795131");  // -1 rad/s in the key's unit
  }
  {
    GatewayParams p = params();
    p.gimbal.accel_max = 0.0;
    expect_refused(p, "gateway.gimbal.accel_max_deg_s2", "expected number >= 1e-09 deg/s^2, got 0");
  }
  {
    GatewayParams p = params();
    p.gimbal.encoder_counts_per_rev = -4;
    expect_refused(p, "gateway.gimbal.encoder_counts_per_rev", "got -4");
  }
  {
    GatewayParams p = params();
    p.stepper.step_angle = 0.0;
    expect_refused(p, "gateway.stepper.step_angle_deg", "expected number in [1e-09, 360] deg, got 0");
  }
  {
    GatewayParams p = params();
    p.stepper.rate_max = kNaN;
    expect_refused(p, "gateway.stepper.rate_max_deg_s", "expected finite number in [1e-09, 1000000] deg/s, got nan");
  }
  {
    GatewayParams p = params();
    p.stepper.angle_min = 10 * kDeg;
    p.stepper.angle_max = -10 * kDeg;
    expect_refused(p, "gateway.stepper.angle_limits_deg", "expected [min, max] with min < max, got [10, -10]");
  }
  {
    GatewayParams p = params();
    p.stepper.angle_min = 0.001 * kDeg;  // no whole 1.8/256 deg microstep in between
    p.stepper.angle_max = 0.002 * kDeg;
    p.stepper_angle_init = 0.0015 * kDeg;
    expect_refused(p, "gateway.stepper.angle_limits_deg", "whole microstep");
  }
  {
    GatewayParams p = params();
    p.stepper_angle_init = 200 * kDeg;
    expect_refused(p, "initial.stepper_deg", "(200 deg)");
  }
  {
    GatewayParams p = params();
    p.wheel_speed_nominal = -1.0;
    expect_refused(p, "cluster.wheel_speed_rad_s", "got -1 rad/s");
  }
  {
    GatewayParams p = params();
    p.gimbal.torque_max = 0.0;
    expect_refused(p, "gateway.gimbal.torque_max_Nm", "expected number in [1e-09, 1000000] N m, got 0");
  }
  {
    GatewayParams p = params();
    p.gimbal_drives = std::vector<hil::gateway::GimbalDriveParams>(4, p.gimbal);
    p.gimbal_drives[2].torque_max = -kInf;
    expect_refused(p, "gateway.gimbal_drives[2].torque_max_Nm", "N m, got -inf");
  }
  {
    GatewayParams p = params();
    p.backend = "modbus";
    p.gimbal_mode = hil::gateway::GimbalMode::kTorque;
    p.gimbal.map.encoder_counts_per_rev = 4096;
    p.gimbal.map.command_lsb = p.gimbal.map.feedback_lsb = 0.1;
    p.stepper.command_lsb = 0.001;
    expect_refused(p, "gateway.gimbal.rated_torque_Nm",
                   "expected the motor's rated torque > 0 N m with gimbal.mode torque and backend modbus (CiA 402 "
                   "0x6076), got 0");
    // The backend factory refuses it on its own too.
    try {
      hil::gateway::make_backend(p);
      ADD_FAILURE() << "make_backend accepted torque mode on modbus without a rated torque";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("(gateway.gimbal.rated_torque_Nm)"), std::string::npos) << e.what();
    }
    // Torque mode needs both torque objects in the register layout.
    p.gimbal.map.rated_torque = 1.0;
    hil::gateway::modbus_params(p).layout.actual_torque.address = -1;
    expect_refused(p, "gateway.modbus.layout.actual_torque.address",
                   "expected an address for actual_torque (CiA 402 0x6077) with gimbal.mode torque, got -1 (none)");
  }
}

TEST(gatewayConstruct, AllProblemsAreListedAtOnce) {
  GatewayParams p = params();
  p.stepper.microsteps = 0;
  p.watchdog_s = -1;
  EXPECT_EQ(hil::gateway::checkGatewayParams(p).size(), 2u);
}
