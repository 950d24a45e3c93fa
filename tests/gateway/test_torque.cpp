// Torque-driven gimbals (gateway.gimbal.mode torque): what is executed and reported,
// every rejection by reason with nothing reaching a drive, SAFE with zero torque, and
// the sim backend as an ideal torque amplifier.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using hil::ActuatorCommandData;
using hil::RejectReason;
using hil::gateway::Gateway;
using hil::gateway::GatewayParams;
using hil::gateway::OverLimitPolicy;
using hil::gateway::SimDriveBackend;
using namespace gwtest;

namespace {

constexpr double kDt = 0.01;

const Eigen::Vector4d kGood(0.2, -0.1, 0.05, -0.3);  // N m

// A torque-mode gateway on a spy backend, running on kGood (stepper at 0.1 rad/s).
struct TorqueRig {
  explicit TorqueRig(GatewayParams p = torque_params()) : gw(p, std::make_unique<SpyBackend>(p, &writes)) {
    EXPECT_TRUE(gw.submit(torque_cmd(0, kGood, 0.3, 0.1), 0.0));
    gw.advance(kDt, 0.0);
  }
  std::vector<SpyBackend::Write> writes;
  Gateway gw;
};

void expect_only_good_torques(const std::vector<SpyBackend::Write>& writes) {
  ASSERT_FALSE(writes.empty());
  for (const auto& w : writes) {
    EXPECT_TRUE(w.torque.isApprox(kGood)) << w.torque.transpose();
    EXPECT_EQ(w.gimbal.size(), 0) << "no rate setpoints in torque mode";
    EXPECT_DOUBLE_EQ(w.stepper, 0.1);
  }
}

}  // namespace

TEST(gatewayTorque, GoodCommandIsAppliedAndReportedWithoutGimbalMotion) {
  const GatewayParams p = torque_params();
  std::vector<SpyBackend::Write> writes;
  Gateway gw(p, std::make_unique<SpyBackend>(p, &writes));
  // Before any command: zero torque on N drives, and no gimbal motion to report.
  EXPECT_TRUE(gw.last().gimbal_torque.isApprox(Eigen::VectorXd::Zero(4)));
  EXPECT_EQ(gw.last().gimbal_torque.size(), 4);
  EXPECT_EQ(gw.last().gimbal_angle.size(), 0);
  EXPECT_EQ(gw.active_command().gimbal_torque_cmd.size(), 4);

  // The monitoring rates may exceed the rate limit: they are not executed.
  const double fast = 2.0 * p.gimbal.rate_max;
  hil::ActuatorStateData s;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(gw.submit(torque_cmd(static_cast<std::uint64_t>(k), kGood, fast, 0.2), k * kDt));
    s = gw.advance(kDt, k * kDt);
  }
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_EQ(s.fault_bits, 0u);
  EXPECT_EQ(s.commands_accepted, 5u);
  ASSERT_EQ(s.gimbal_torque.size(), 4);
  EXPECT_TRUE(s.gimbal_torque.isApprox(kGood));
  EXPECT_EQ(s.gimbal_angle.size(), 0);
  EXPECT_EQ(s.gimbal_rate.size(), 0);
  // Stepper and wheels as in rate mode.
  EXPECT_NEAR(s.stepper_angle, 0.2 * 5 * kDt, p.stepper.microstep_angle());
  EXPECT_GT(s.stepper_microsteps, 0);
  EXPECT_TRUE(s.wheel_speed.isApprox(Eigen::VectorXd::Constant(4, p.wheel_speed_nominal)));
  ASSERT_EQ(writes.size(), 5u);
  EXPECT_TRUE(writes.back().torque.isApprox(kGood));
  EXPECT_EQ(writes.back().gimbal.size(), 0);
}

TEST(gatewayTorque, BadTorquesAreRejectedCountedAndNeverReachADrive) {
  TorqueRig rig;
  const double t_max = rig.gw.params().gimbal.torque_max;
  struct Case {
    ActuatorCommandData c;
    RejectReason why;
  };
  std::vector<Case> cases;
  std::uint64_t k = 1;
  auto with = [&](auto change, RejectReason why) {
    ActuatorCommandData c = torque_cmd(k++, kGood, 0.3, 0.1);
    change(c);
    cases.push_back({c, why});
  };
  with([](ActuatorCommandData& c) { c.gimbal_torque_cmd(1) = kNaN; }, RejectReason::kNotFinite);
  with([](ActuatorCommandData& c) { c.gimbal_torque_cmd(3) = -kInf; }, RejectReason::kNotFinite);
  // Monitoring rates too: nothing non-finite passes.
  with([](ActuatorCommandData& c) { c.gimbal_rate_cmd(0) = kNaN; }, RejectReason::kNotFinite);
  with([](ActuatorCommandData& c) { c.gimbal_torque_cmd = Eigen::VectorXd::Constant(3, 0.1); }, RejectReason::kWrongSize);
  with([](ActuatorCommandData& c) { c.gimbal_torque_cmd = Eigen::VectorXd::Constant(5, 0.1); }, RejectReason::kWrongSize);
  with([](ActuatorCommandData& c) { c.gimbal_torque_cmd.resize(0); }, RejectReason::kWrongSize);  // a rate command
  with([](ActuatorCommandData& c) { c.gimbal_rate_cmd = Eigen::VectorXd::Constant(3, 0.1); }, RejectReason::kWrongSize);
  with([&](ActuatorCommandData& c) { c.gimbal_torque_cmd(2) = t_max * (1 + 1e-9); }, RejectReason::kOverLimit);
  with([&](ActuatorCommandData& c) { c.gimbal_torque_cmd(0) = -10 * t_max; }, RejectReason::kOverLimit);
  // The stepper limit still applies.
  with([&](ActuatorCommandData& c) { c.stepper_rate_cmd = 2 * rig.gw.params().stepper.rate_max; },
       RejectReason::kOverLimit);

  double t = kDt;
  for (const Case& c : cases) {
    RejectReason why = RejectReason::kCount;
    EXPECT_FALSE(rig.gw.submit(c.c, t, &why)) << "step " << c.c.step;
    EXPECT_EQ(why, c.why) << "step " << c.c.step;
    const auto s = rig.gw.advance(kDt, t);
    EXPECT_TRUE(s.fault_bits & hil::kFaultCommandRejected);
    EXPECT_FALSE(s.safe) << "single rejections within the watchdog";
    EXPECT_TRUE(s.gimbal_torque.isApprox(kGood)) << "still the good command";
    t += kDt;
  }
  const auto& s = rig.gw.last();
  EXPECT_EQ(s.rejected[idx(RejectReason::kNotFinite)], 3u);
  EXPECT_EQ(s.rejected[idx(RejectReason::kWrongSize)], 4u);
  EXPECT_EQ(s.rejected[idx(RejectReason::kOverLimit)], 3u);
  EXPECT_EQ(s.commands_accepted, 1u);
  EXPECT_EQ(rig.gw.active_command().step, 0u);
  EXPECT_EQ(rig.writes.size(), cases.size() + 1);
  expect_only_good_torques(rig.writes);
}

TEST(gatewayTorque, EachDriveHasItsOwnTorqueLimitAndExactlyAtItIsAccepted) {
  GatewayParams p = torque_params();
  for (int i = 0; i < 4; ++i) p.gimbal_drives.push_back(p.gimbal);
  p.gimbal_drives[1].torque_max = 0.5;
  TorqueRig rig(p);
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(rig.gw.submit(torque_cmd(1, Eigen::Vector4d(0.0, 0.6, 0.0, 0.0)), kDt, &why));
  EXPECT_EQ(why, RejectReason::kOverLimit);
  ASSERT_TRUE(rig.gw.submit(torque_cmd(2, Eigen::Vector4d(0.9, -0.5, 0.0, 0.0)), kDt));
  const auto s = rig.gw.advance(kDt, kDt);
  EXPECT_DOUBLE_EQ(s.gimbal_torque(1), -0.5);
  EXPECT_TRUE(s.fault_bits & hil::kFaultGimbalTorqueLimit) << "drive 2 at its limit";
  EXPECT_FALSE(s.fault_bits & hil::kFaultGimbalRateLimit);
  ASSERT_TRUE(rig.gw.submit(torque_cmd(3, Eigen::Vector4d(0.9, -0.4, 0.0, 0.0)), 2 * kDt));
  EXPECT_FALSE(rig.gw.advance(kDt, 2 * kDt).fault_bits & hil::kFaultGimbalTorqueLimit);
}

TEST(gatewayTorque, ClampPolicyClampsTorquesPerDriveAcceptsAndFlags) {
  GatewayParams p = torque_params();
  p.over_limit = OverLimitPolicy::kClamp;
  TorqueRig rig(p);
  ASSERT_TRUE(rig.gw.submit(torque_cmd(1, Eigen::Vector4d(2.0, -3.0, 0.1, -0.1), 5.0), kDt));
  EXPECT_EQ(rig.gw.clamped(), 1u);
  const auto& a = rig.gw.active_command();
  EXPECT_TRUE(a.gimbal_torque_cmd.isApprox(Eigen::Vector4d(1.0, -1.0, 0.1, -0.1)));
  EXPECT_DOUBLE_EQ(a.gimbal_rate_cmd(0), 5.0) << "monitoring rates are not clamped";
  const auto s = rig.gw.advance(kDt, kDt);
  EXPECT_TRUE(s.gimbal_torque.isApprox(Eigen::Vector4d(1.0, -1.0, 0.1, -0.1)));
  EXPECT_TRUE(s.fault_bits & hil::kFaultGimbalTorqueLimit);
  EXPECT_FALSE(s.fault_bits & hil::kFaultGimbalRateLimit);
  EXPECT_FALSE(s.fault_bits & hil::kFaultCommandRejected);
  EXPECT_EQ(s.rejected[idx(RejectReason::kOverLimit)], 0u);
  for (const auto& w : rig.writes) EXPECT_LE(w.torque.cwiseAbs().maxCoeff(), p.gimbal.torque_max);
  // Clamping never rescues a non-finite torque.
  auto nan = torque_cmd(2, kGood);
  nan.gimbal_torque_cmd(0) = kNaN;
  RejectReason why = RejectReason::kCount;
  EXPECT_FALSE(rig.gw.submit(nan, 2 * kDt, &why));
  EXPECT_EQ(why, RejectReason::kNotFinite);
}

TEST(gatewayTorque, WatchdogIsSafeWithZeroTorqueAtOnceAndResumes) {
  GatewayParams p = torque_params();
  p.resume_holdoff_s = 0.0;
  std::vector<SpyBackend::Write> writes;
  Gateway gw(p, std::make_unique<SpyBackend>(p, &writes));
  double t = 0.0;
  std::uint64_t k = 0;
  for (; k < 10; ++k, t += kDt) {
    ASSERT_TRUE(gw.submit(torque_cmd(k, kGood, 0.0, 0.3), t));
    gw.advance(kDt, t);
  }
  const double last_accept = t - kDt;
  for (; t - last_accept <= p.watchdog_s - 1e-9; t += kDt) ASSERT_FALSE(gw.advance(kDt, t).safe);
  ASSERT_TRUE(gw.last().gimbal_torque.isApprox(kGood)) << "the last command holds until the watchdog trips";
  const std::int64_t held = gw.last().stepper_microsteps;
  t += 0.5 * kDt;
  writes.clear();
  for (int i = 0; i < 3; ++i, t += kDt) {
    const auto s = gw.advance(kDt, t);
    ASSERT_TRUE(s.safe);
    EXPECT_TRUE(s.fault_bits & hil::kFaultWatchdog);
    // No ramp: the first SAFE state already has zero torque (the gimbals coast).
    EXPECT_EQ(s.gimbal_torque, Eigen::VectorXd::Zero(4)) << i;
    EXPECT_EQ(s.stepper_microsteps, held);
    EXPECT_EQ(s.gimbal_angle.size(), 0);
  }
  for (const auto& w : writes) EXPECT_EQ(w.torque, Eigen::VectorXd::Zero(4));
  ASSERT_TRUE(gw.submit(torque_cmd(k, kGood), t));
  const auto s = gw.advance(kDt, t);
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_TRUE(s.gimbal_torque.isApprox(kGood));
}

TEST(gatewayTorque, EmergencyStopZeroesTheTorque) {
  TorqueRig rig;
  rig.gw.emergency_stop(true, "operator", kDt);
  ASSERT_TRUE(rig.gw.submit(torque_cmd(1, kGood), kDt));
  const auto s = rig.gw.advance(kDt, kDt);
  EXPECT_TRUE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultEstop);
  EXPECT_EQ(s.gimbal_torque, Eigen::VectorXd::Zero(4));
  EXPECT_EQ(rig.writes.back().torque, Eigen::VectorXd::Zero(4));
}

TEST(gatewayTorque, RateModeChecksTorquesButNeverExecutesThem) {
  GatewayParams p = params();
  p.gimbal.accel_max = kInf;  // ideal servo: achieved rate = setpoint
  std::vector<SpyBackend::Write> writes;
  Gateway gw(p, std::make_unique<SpyBackend>(p, &writes));
  ASSERT_TRUE(gw.submit(torque_cmd(0, Eigen::Vector4d::Constant(50.0), 0.2), 0.0)) << "no torque limit in rate mode";
  const auto s = gw.advance(kDt, 0.0);
  EXPECT_EQ(s.gimbal_torque.size(), 0) << "rate-driven gimbals report no torque";
  EXPECT_TRUE(s.gimbal_rate.isApprox(Eigen::VectorXd::Constant(4, 0.2)));
  EXPECT_EQ(writes.back().torque.size(), 0);
  RejectReason why = RejectReason::kCount;
  auto nan = torque_cmd(1, kGood, 0.2);
  nan.gimbal_torque_cmd(2) = kNaN;
  EXPECT_FALSE(gw.submit(nan, kDt, &why));
  EXPECT_EQ(why, RejectReason::kNotFinite);
  EXPECT_FALSE(gw.submit(torque_cmd(2, Eigen::VectorXd::Constant(3, 0.1), 0.2), kDt, &why));
  EXPECT_EQ(why, RejectReason::kWrongSize);
}

TEST(gatewayTorque, FrozenEncoderDoesNotApplyButDriveFaultsDo) {
  {
    GatewayParams p = torque_params();
    sim_params(p).faults.freeze_from_s = 0.0;
    Gateway gw = make_gateway(p);
    hil::ActuatorStateData s;
    for (std::uint64_t k = 0; k < 50; ++k) {
      ASSERT_TRUE(gw.submit(torque_cmd(k, kGood, 0.5), static_cast<double>(k) * kDt));
      s = gw.advance(kDt, static_cast<double>(k) * kDt);
    }
    EXPECT_FALSE(s.safe) << s.safe_reason;
    EXPECT_FALSE(s.fault_bits & hil::kFaultEncoderFrozen);
  }
  {
    GatewayParams p = torque_params();
    sim_params(p).faults.silent_from_s = 0.05;
    sim_params(p).faults.silent_drive = 2;
    Gateway gw = make_gateway(p);
    hil::ActuatorStateData s;
    for (std::uint64_t k = 0; k < 10; ++k) {
      gw.submit(torque_cmd(k, kGood), static_cast<double>(k) * kDt);
      s = gw.advance(kDt, static_cast<double>(k) * kDt);
    }
    EXPECT_TRUE(s.safe);
    EXPECT_TRUE(s.fault_bits & hil::kFaultBackend);
    EXPECT_EQ(s.safe_reason, "gimbal drive 3 not answering");
  }
}

TEST(simBackendTorque, IdealAmplifierWithinTheLimitNonFiniteIsZero) {
  GatewayParams p = torque_params();
  p.gimbal_angle_init = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  SimDriveBackend sim(p);
  EXPECT_EQ(sim.read().gimbal_angle.size(), 0);
  EXPECT_EQ(sim.read().gimbal_rate.size(), 0);
  EXPECT_EQ(sim.read().gimbal_torque, Eigen::VectorXd::Zero(4));
  hil::gateway::DriveSetpoints sp;
  sp.gimbal_torque = Eigen::Vector4d(0.3, 2.0, kNaN, -5.0);
  sp.gimbal_rate = Eigen::VectorXd::Constant(4, 1.0);  // not a torque-mode setpoint: ignored
  sim.write(sp);
  sim.cycle(kDt);
  EXPECT_EQ(sim.read().gimbal_torque, Eigen::Vector4d(0.3, 1.0, 0.0, -1.0));
  EXPECT_FALSE(sim.read().error);
  EXPECT_EQ(sim.read().gimbal_angle.size(), 0);
  EXPECT_TRUE(sim.gimbal_angle_true().isApprox(p.gimbal_angle_init)) << "no gimbal physics in torque mode";
  // Held over the cycle, cycle after cycle, until the next setpoint.
  sim.cycle(kDt);
  EXPECT_EQ(sim.read().gimbal_torque(0), 0.3);
  // A zero interval applies nothing.
  sim.cycle(0.0);
  EXPECT_EQ(sim.read().gimbal_torque, Eigen::VectorXd::Zero(4));
}
