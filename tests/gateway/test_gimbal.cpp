// Gimbal rate servo: acceleration limit, exact angle integration, encoder quantisation.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using hil::gateway::Gateway;
using hil::gateway::GatewayParams;
using hil::gateway::SimDriveBackend;
using namespace gwtest;

namespace {

constexpr double kDt = 0.01;

struct GimbalRig {
  explicit GimbalRig(const GatewayParams& p) : gw(make_gateway(p)) {}
  hil::ActuatorStateData step(const Eigen::VectorXd& rates) {
    const double t = static_cast<double>(k) * kDt;
    EXPECT_TRUE(gw.submit(cmd(k, rates), t));
    ++k;
    return gw.advance(kDt, t);
  }
  hil::ActuatorStateData step(double rate) { return step(Eigen::VectorXd::Constant(4, rate)); }
  Gateway gw;
  std::uint64_t k = 0;
};

}  // namespace

TEST(gatewayGimbal, AccelLimitedRampWithExactAngle) {
  GatewayParams p = params();
  p.gimbal.accel_max = 10.0;  // rad/s^2: 0.1 rad/s per step
  GimbalRig rig(p);
  // From rest to 0.5 rad/s: five ramp steps with mean rates 0.05, 0.15, ... then hold.
  const double means[] = {0.05, 0.15, 0.25, 0.35, 0.45, 0.5, 0.5};
  double angle = 0.0;
  for (double m : means) {
    const auto s = rig.step(0.5);
    angle += m * kDt;
    EXPECT_NEAR(s.gimbal_rate(0), m, 1e-12);
    EXPECT_NEAR(s.gimbal_angle(0), angle, 1e-14);
  }
  // Five ramp steps cover 0.5 a t^2 = 0.0125 rad, then 0.005 rad per step.
  EXPECT_NEAR(rig.gw.last().gimbal_angle(0), 0.0125 + 2 * 0.005, 1e-14);

  // Reversal to -0.5 rad/s: the mean rate changes by at most a * dt per step.
  double prev = rig.gw.last().gimbal_rate(0);
  int ramp = 0;
  for (int k = 0; k < 15; ++k) {
    const double r = rig.step(-0.5).gimbal_rate(0);
    EXPECT_LE(std::abs(r - prev), p.gimbal.accel_max * kDt * (1 + 1e-12));
    if (r > -0.5 + 1e-12) ++ramp;
    prev = r;
  }
  EXPECT_EQ(ramp, 10);
  EXPECT_NEAR(prev, -0.5, 1e-12);
}

TEST(gatewayGimbal, SetpointReachedWithinTheIntervalIsIntegratedPiecewise) {
  GatewayParams p = params();
  p.gimbal.accel_max = 10.0;
  GimbalRig rig(p);
  // 0.05 rad/s is reached after 5 ms: ramp 0.5 a t^2 = 0.000125 rad, then 0.05 * 0.005 rad.
  const auto s = rig.step(0.05);
  EXPECT_NEAR(s.gimbal_angle(0), 0.000375, 1e-15);
  EXPECT_NEAR(s.gimbal_rate(0), 0.0375, 1e-13);
}

TEST(gatewayGimbal, EachDriveFollowsItsOwnCommand) {
  GatewayParams p = params();
  p.gimbal.accel_max = std::numeric_limits<double>::infinity();  // ideal servo
  p.gimbal_angle_init << 0.1, -0.2, 0.3, -0.4;
  GimbalRig rig(p);
  Eigen::VectorXd r(4);
  r << 0.5, -0.25, 0.0, 1.0;
  for (int k = 0; k < 100; ++k) rig.step(r);
  const auto& s = rig.gw.last();
  EXPECT_TRUE(s.gimbal_rate.isApprox(r));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.gimbal_angle(i), p.gimbal_angle_init(i) + r(i) * 1.0, 1e-12);
  EXPECT_FALSE(s.fault_bits & hil::kFaultGimbalRateLimit);  // 1 rad/s < 60 deg/s
}

TEST(gatewayGimbal, EncoderQuantisesTheMeasuredAngleOnly) {
  GatewayParams p = params();
  p.gimbal.accel_max = std::numeric_limits<double>::infinity();
  p.gimbal.encoder_counts_per_rev = 4096;
  p.gimbal_angle_init = Eigen::VectorXd::Constant(4, 0.3);  // not on a count
  const double q = 2 * M_PI / 4096;
  GimbalRig rig(p);
  EXPECT_NEAR(std::remainder(rig.gw.last().gimbal_angle(0), q), 0.0, 1e-12);

  const double rate = 0.05;  // 0.5 mrad per step, a third of a count
  int unchanged = 0;
  double prev = rig.gw.last().gimbal_angle(0);
  for (int k = 1; k <= 200; ++k) {
    const auto s = rig.step(rate);
    const double truth = 0.3 + rate * kDt * k;
    const double counts = s.gimbal_angle(0) / q;
    EXPECT_NEAR(counts, std::round(counts), 1e-9) << "step " << k;
    EXPECT_LE(std::abs(s.gimbal_angle(0) - truth), q / 2 + 1e-12) << "step " << k;
    EXPECT_NEAR(s.gimbal_rate(0), rate, 1e-15);  // the servo's rate, not a difference of counts
    const auto& sim = dynamic_cast<const SimDriveBackend&>(rig.gw.backend());
    EXPECT_NEAR(sim.gimbal_angle_true()(0), truth, 1e-12);
    if (s.gimbal_angle(0) == prev) ++unchanged;
    prev = s.gimbal_angle(0);
  }
  EXPECT_GT(unchanged, 100);  // most steps stay on the same count

  // Ideal encoder: the measured angle is the true one.
  GatewayParams ideal = p;
  ideal.gimbal.encoder_counts_per_rev = 0;
  GimbalRig rig0(ideal);
  EXPECT_DOUBLE_EQ(rig0.step(rate).gimbal_angle(0), 0.3 + rate * kDt);
}
