// SAFE and its way out: hold-off, re-arm, e-stop, source check, injected drive
// faults (silent drive, lost steps, frozen encoder), per-drive mapping in the gateway.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using hil::ActuatorCommandData;
using hil::RejectReason;
using hil::gateway::Gateway;
using hil::gateway::GatewayParams;
using hil::gateway::ResumePolicy;
using namespace gwtest;

namespace {

constexpr double kDt = 0.01;

// Lockstep-style driver: one command per step on simulation time.
struct Loop {
  explicit Loop(const GatewayParams& p) : gw(make_gateway(p)) {}
  hil::ActuatorStateData step(double gimbal, double stepper = 0.0, const std::string& source = "controller") {
    auto c = cmd(k, gimbal, stepper);
    c.source = source;
    gw.submit(c, c.t_s);
    return gw.advance(kDt, static_cast<double>(k++) * kDt);
  }
  hil::ActuatorStateData silent() { return gw.advance(kDt, static_cast<double>(k++) * kDt); }
  Gateway gw;
  std::uint64_t k = 0;
};

// Mean rate over one step of a servo that starts from rest towards `r`.
double from_rest(double r, const GatewayParams& p) {
  const double t = r / p.gimbal.accel_max;
  return r - 0.5 * r * t / kDt;
}

}  // namespace

TEST(gatewaySafe, HoldOffCountsFromTheFirstCommandAfterTheGap) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.05;
  Loop l(p);
  for (int i = 0; i < 5; ++i) ASSERT_FALSE(l.step(0.2).safe);
  for (int i = 0; i < 12; ++i) l.silent();
  ASSERT_TRUE(l.gw.safe());
  // Heard again at step 17: SAFE for 5 more steps (0.05 s), then the command at once.
  for (int i = 0; i < 5; ++i) {
    const auto s = l.step(0.2);
    EXPECT_TRUE(s.safe) << i;
    EXPECT_TRUE(s.fault_bits & hil::kFaultAwaitRearm) << i;
    EXPECT_TRUE(s.fault_bits & hil::kFaultWatchdog) << "the cause stays named until SAFE is left";
  }
  const auto s = l.step(0.2);
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_TRUE(s.safe_reason.empty());
  EXPECT_NEAR(s.gimbal_rate(0), from_rest(0.2, p), 1e-12);
}

TEST(gatewaySafe, RearmPolicyWaitsForTheRelease) {
  GatewayParams p = params();
  p.resume = ResumePolicy::kRearm;
  Loop l(p);
  l.step(0.2);
  for (int i = 0; i < 12; ++i) l.silent();
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(l.step(0.2).safe) << "commands alone do not re-arm";
  l.gw.emergency_stop(false, "", static_cast<double>(l.k) * kDt);
  const auto s = l.step(0.2);
  EXPECT_FALSE(s.safe);
  EXPECT_NEAR(s.gimbal_rate(0), from_rest(0.2, p), 1e-12);
}

TEST(gatewaySafe, EmergencyStopIsImmediateAndNamed) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.0;
  p.gimbal.accel_max = 10.0;  // 0.1 rad/s per step
  Loop l(p);
  for (int i = 0; i < 10; ++i) l.step(0.3);
  l.gw.emergency_stop(true, "operator", static_cast<double>(l.k) * kDt);
  EXPECT_TRUE(l.gw.safe());
  auto s = l.step(0.3);
  EXPECT_TRUE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultEstop);
  EXPECT_EQ(s.safe_reason, "emergency stop: operator");
  EXPECT_NEAR(s.gimbal_rate(0), 0.25, 1e-12);  // mean of a ramp 0.3 -> 0.2
  for (int i = 0; i < 5; ++i) s = l.step(0.3);
  EXPECT_EQ(s.gimbal_rate(0), 0.0);
  EXPECT_TRUE(s.safe) << "engaged until released";
  l.gw.emergency_stop(false, "", static_cast<double>(l.k) * kDt);
  EXPECT_FALSE(l.step(0.3).safe);
}

TEST(gatewaySafe, UnexpectedSourceIsRejectedBeforeAnythingElse) {
  GatewayParams p = params();
  p.allowed_sources = {"controller", "flight-computer"};
  Loop l(p);
  l.step(0.2);
  auto c = cmd(1, std::nan(""));
  c.source = "intruder";
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(l.gw.submit(c, kDt, &why));
  EXPECT_EQ(why, RejectReason::kUnexpectedSource);
  c = cmd(1, 0.1);
  c.source = "flight-computer";
  EXPECT_TRUE(l.gw.submit(c, kDt));
  const auto s = l.gw.advance(kDt, kDt);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kUnexpectedSource)], 1u);
  EXPECT_EQ(s.rejected[static_cast<int>(RejectReason::kNotFinite)], 0u);
}

TEST(gatewaySafe, InjectedDriveFaultsAreSafeWithTheFaultNamed) {
  {
    GatewayParams p = params();
    sim_params(p).faults.silent_from_s = 0.05;
    sim_params(p).faults.silent_drive = 2;
    Loop l(p);
    hil::ActuatorStateData s;
    for (int i = 0; i < 10; ++i) s = l.step(0.2);
    EXPECT_TRUE(s.safe);
    EXPECT_TRUE(s.fault_bits & hil::kFaultBackend);
    EXPECT_EQ(s.safe_reason, "gimbal drive 3 not answering");
  }
  {
    GatewayParams p = params();
    sim_params(p).faults.slip_from_s = 0.0;
    sim_params(p).faults.slip_every = 10;
    p.stepper.slip_limit = 16;
    Loop l(p);
    hil::ActuatorStateData s;
    for (int i = 0; i < 40 && !l.gw.safe(); ++i) s = l.step(0.0, 40 * kDeg);
    EXPECT_TRUE(s.safe);
    EXPECT_TRUE(s.fault_bits & hil::kFaultStepperSlip);
    EXPECT_NE(s.safe_reason.find("stepper lost 17 microsteps"), std::string::npos) << s.safe_reason;
  }
  {
    GatewayParams p = params();
    sim_params(p).faults.freeze_from_s = 0.095;  // from step 10 (simulated time sums dt)
    sim_params(p).faults.frozen_drive = 1;
    Loop l(p);
    hil::ActuatorStateData s;
    for (int i = 0; i < 40 && !l.gw.safe(); ++i) s = l.step(0.5);  // 0.29 deg per step
    EXPECT_TRUE(s.safe);
    EXPECT_TRUE(s.fault_bits & hil::kFaultEncoderFrozen);
    EXPECT_NE(s.safe_reason.find("gimbal drive 2: encoder frozen"), std::string::npos) << s.safe_reason;
    EXPECT_EQ(l.k, 14u);  // frozen from step 10; 1 deg unseen after 4 steps of 0.29 deg
  }
}

TEST(gatewayDrives, EachDriveHasItsOwnCmgLimitAndQuantum) {
  GatewayParams p = params();
  p.gimbal.accel_max = std::numeric_limits<double>::infinity();  // ideal servos: exact angles
  for (int i = 0; i < 4; ++i) p.gimbal_drives.push_back(p.gimbal);
  // Drive 1 moves CMG 3 and drive 3 moves CMG 1; drive 2 is slower; drive 4 has a coarse encoder.
  p.gimbal_drives[0].map.cmg = 2;
  p.gimbal_drives[2].map.cmg = 0;
  p.gimbal_drives[1].map.cmg = 1;
  p.gimbal_drives[3].map.cmg = 3;
  p.gimbal_drives[1].rate_max = 10 * kDeg;
  p.gimbal_drives[3].map.encoder_counts_per_rev = 360;
  p.gimbal_drives[3].map.gear_ratio = 2.0;  // 0.5 deg at the gimbal
  ASSERT_TRUE(hil::gateway::checkGatewayParams(p).empty());
  Gateway gw = make_gateway(p);
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(gw.submit(cmd(0, Eigen::Vector4d(0.0, 11 * kDeg, 0.0, 0.0)), 0.0, &why));
  EXPECT_EQ(why, RejectReason::kOverLimit);  // CMG 2's own limit
  ASSERT_TRUE(gw.submit(cmd(0, Eigen::Vector4d(0.1, 9 * kDeg, 0.3, 40 * kDeg)), 0.0));
  const auto s = gw.advance(kDt, 0.0);
  EXPECT_NEAR(s.gimbal_angle(0), 0.1 * kDt, 1e-12);
  EXPECT_NEAR(s.gimbal_angle(2), 0.3 * kDt, 1e-12);
  EXPECT_NEAR(s.gimbal_angle(3), 0.5 * kDeg, 1e-12);  // 0.4 deg measured on a 0.5 deg grid
  GatewayParams twice = p;
  twice.gimbal_drives[3].map.cmg = 0;
  const auto problems = hil::gateway::checkGatewayParams(twice);
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems.front().str(), "expected each CMG moved by exactly one drive, got CMG 1 twice (gateway.gimbal_drives[3].cmg)");
}

TEST(gatewaySafe, DriveErrorLatchesUntilAFaultResetAfterTheHoldOff) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.05;
  sim_params(p).faults.error_from_s = 0.095;  // from step 10 (simulated time sums dt)
  sim_params(p).faults.error_drive = 1;
  Loop l(p);
  hil::ActuatorStateData s;
  for (int i = 0; i < 11; ++i) s = l.step(0.2);
  ASSERT_TRUE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultDriveError);
  EXPECT_EQ(s.safe_reason, "gimbal drive 2: drive fault, error code 0x7500");
  // The hold-off since the command was heard has long passed: the reset goes out at
  // once, the sim drive reads clean in that same cycle, and the hold-off runs again
  // from there.
  int safe_steps = 0;
  for (int i = 0; i < 20 && l.gw.safe(); ++i, ++safe_steps) s = l.step(0.2);
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_EQ(safe_steps, 6);  // the reset and first clean readout, then 5 steps (0.05 s)
}

TEST(gatewayWheels, CommandedWheelsRampWithinTheirLimitAndOverSpeedIsRejected) {
  GatewayParams p = params();
  p.wheels.commanded = true;
  p.wheels.accel_max = 50.0;  // rad/s^2: 0.5 rad/s per step
  p.wheels.speed_max = 1100.0;
  Gateway gw = make_gateway(p);
  auto c = cmd(0, 0.0);
  c.wheel_speed_cmd = Eigen::Vector4d(1047.2, 1048.2, 1046.2, 1047.2);
  ASSERT_TRUE(gw.submit(c, 0.0));
  auto s = gw.advance(kDt, 0.0);
  EXPECT_NEAR(s.wheel_speed(1), 1047.7, 1e-9);
  EXPECT_NEAR(s.wheel_speed(2), 1046.7, 1e-9);
  EXPECT_EQ(s.wheel_speed(0), 1047.2);
  c = cmd(1, 0.0);
  c.wheel_speed_cmd = Eigen::Vector4d::Constant(1200.0);
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(gw.submit(c, kDt, &why));
  EXPECT_EQ(why, RejectReason::kOverLimit);
  s = gw.advance(kDt, kDt);
  EXPECT_NEAR(s.wheel_speed(1), 1048.2, 1e-9);  // still the accepted command
  // GCMG (wheels not commanded): the command's wheel speeds are checked, not executed.
  Gateway fixed = make_gateway(params());
  c = cmd(0, 0.0);
  c.wheel_speed_cmd = Eigen::Vector4d::Constant(2000.0);
  ASSERT_TRUE(fixed.submit(c, 0.0));
  EXPECT_EQ(fixed.advance(kDt, 0.0).wheel_speed(0), 1047.2);
}
