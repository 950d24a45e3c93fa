// GcmgController: P1 eq. 17-18, 53 (R u = b), eq. 87 saturation, stepper limits, singularity.
#include "hil/controller/gcmg_controller.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <string>

using hil::att::kDeg;
using hil::controller::ControllerParams;
using hil::controller::GcmgController;
using hil::controller::Steering;

namespace {

Eigen::VectorXd deg4(double a, double b, double c, double d) {
  return (Eigen::VectorXd(4) << a, b, c, d).finished() * kDeg;
}

hil::AttitudeTargetData target(double t, double roll_deg, double pitch_deg = 0, double yaw_deg = 0) {
  hil::AttitudeTargetData a;
  a.t_from_s = t;
  a.q_des = hil::controller::quat_from_euler321(Eigen::Vector3d(roll_deg, pitch_deg, yaw_deg) * kDeg);
  return a;
}

// A state away from singularities, moving, cluster rotated.
hil::PlantStateData state_at(std::uint64_t k, double dt = 0.01) {
  hil::PlantStateData s;
  s.step = k;
  s.t_s = k * dt;
  s.q_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, 0.2, -0.1), -3 * kDeg);
  s.omega_B = Eigen::Vector3d(0.02, -0.01, 0.015);
  s.gimbal_angle = deg4(20, -35, 50, 10);
  s.stepper_angle = 0.3;
  return s;
}

// b = T_c - J_zz [0, 0, theta_ddot] - omega x h_cmg (P1 eq. 42).
Eigen::Vector3d rhs(const GcmgController& c, const hil::PlantStateData& s, const hil::ControllerStatusData& st,
                    double theta_ddot) {
  const Eigen::Vector3d h = c.cluster().momentum_B(s.gimbal_angle, s.stepper_angle);
  return st.torque_cmd_B - Eigen::Vector3d(0, 0, c.params().cluster.stepper_inertia * theta_ddot) -
         s.omega_B.cross(h);
}

Eigen::VectorXd u_of(const hil::ActuatorCommandData& c) {
  Eigen::VectorXd u(c.gimbal_rate_cmd.size() + 1);
  u << c.gimbal_rate_cmd, c.stepper_rate_cmd;
  return u;
}

ControllerParams unsaturated(Steering s) {
  ControllerParams p;
  p.steering = s;
  p.gimbal_rate_max = 1e3;
  p.stepper_rate_max = 1e3;
  p.stepper_angle_min = -100;
  p.stepper_angle_max = 100;
  p.targets = {target(0.0, -5, 2, 1)};
  return p;
}

}  // namespace

TEST(Controller, TorqueIsP1Eq17WithErrorQuaternionOfEq18) {
  GcmgController c{unsaturated(Steering::kMoorePenrose)};
  const auto s = state_at(3);
  hil::ControllerStatusData st;
  c.compute(s, &st);
  const Eigen::Vector4d qe = hil::att::multiply(hil::att::conjugate(target(0, -5, 2, 1).q_des), s.q_BN);
  EXPECT_LT((st.attitude_error_B - qe.tail<3>()).norm(), 1e-15);
  EXPECT_LT((st.torque_cmd_B - (1.6 * qe.tail<3>() + 3.0 * s.omega_B)).norm(), 1e-15);
}

TEST(Controller, SteeringSolvesP1Eq41ExactlyBothLaws) {
  for (Steering law : {Steering::kMoorePenrose, Steering::kGcmgNullMotion}) {
    GcmgController c{unsaturated(law)};
    double prev = 0.0, prev2 = 0.0;
    for (std::uint64_t k = 0; k < 4; ++k) {
      hil::PlantStateData s = state_at(k);
      s.stepper_angle += 0.05 * k;  // moving, so theta_ddot != 0 from step 2 on
      hil::ControllerStatusData st;
      const auto cmd = c.compute(s, &st);
      EXPECT_EQ(cmd.step, k);
      EXPECT_EQ(cmd.t_s, s.t_s);
      EXPECT_FALSE(st.gimbal_rate_saturated || st.stepper_rate_saturated || st.stepper_angle_limited);
      const double theta_ddot = (prev - prev2) / 0.01;  // previous step's value (docs/design.md#erratum-eq53)
      const Eigen::MatrixXd R = c.cluster().full_jacobian(s.gimbal_angle, s.stepper_angle, s.omega_B);
      EXPECT_LT((R * u_of(cmd) - rhs(c, s, st, theta_ddot)).norm(), 1e-9) << "step " << k;
      prev2 = prev;
      prev = cmd.stepper_rate_cmd;
    }
    EXPECT_NE(prev, prev2);  // the theta_ddot term was exercised
  }
}

TEST(Controller, NullMotionTermIsP1Eq53) {
  GcmgController mp{unsaturated(Steering::kMoorePenrose)};
  GcmgController nm{unsaturated(Steering::kGcmgNullMotion)};
  const auto s = state_at(1);
  const Eigen::VectorXd d = u_of(nm.compute(s)) - u_of(mp.compute(s));
  const Eigen::MatrixXd R = mp.cluster().full_jacobian(s.gimbal_angle, s.stepper_angle, s.omega_B);
  const Eigen::MatrixXd Rp = R.transpose() * (R * R.transpose()).inverse();
  Eigen::VectorXd e(5);  // Gamma = diag(0, 0, 0, 0, 1): theta_z - theta_z,des only (eq. 54)
  e << 0, 0, 0, 0, s.stepper_angle - (-90 * kDeg);
  const Eigen::VectorXd ref = 1.0 * (Rp * R - Eigen::MatrixXd::Identity(5, 5)) * e;
  EXPECT_LT((d - ref).norm(), 1e-12);
  EXPECT_LT(d[4], 0.0);  // theta_z above its target: the null motion turns it down
  EXPECT_LT((R * d).norm(), 1e-12);  // and produces no torque
}

TEST(Controller, RecomputingTheSameStepGivesTheSameCommand) {
  GcmgController c{unsaturated(Steering::kGcmgNullMotion)};
  c.compute(state_at(0));
  c.compute(state_at(1));
  const auto a = c.compute(state_at(2));
  const auto b = c.compute(state_at(2));
  EXPECT_EQ(u_of(a), u_of(b));
}

TEST(Controller, ZeroCommandsBeforeTheFirstTarget) {
  ControllerParams p;
  p.targets = {target(2.0, -90)};
  GcmgController c(p);
  hil::PlantStateData s = state_at(150);  // t = 1.5 s; omega != 0, theta_z far from -90 deg
  hil::ControllerStatusData st;
  const auto cmd = c.compute(s, &st);
  EXPECT_EQ(cmd.gimbal_rate_cmd, Eigen::VectorXd::Zero(4));
  EXPECT_EQ(cmd.stepper_rate_cmd, 0.0);
  EXPECT_EQ(cmd.wheel_speed_cmd.size(), 0);  // constant-speed GCMG wheels
  EXPECT_EQ(st.torque_cmd_B, Eigen::Vector3d::Zero());
  EXPECT_GT(st.manipulability_R, 0.0);  // diagnostics still reported
  s = state_at(200);  // t = 2.0 s exactly (k dt)
  EXPECT_NE(c.compute(s).gimbal_rate_cmd.norm(), 0.0);
}

TEST(Controller, ExternalTargetTakesEffectFromItsTime) {
  GcmgController c{ControllerParams{}};
  EXPECT_EQ(c.compute(state_at(10)).stepper_rate_cmd, 0.0);  // no target at all
  c.set_target(target(0.5, 10));
  EXPECT_EQ(c.compute(state_at(20)).gimbal_rate_cmd.norm(), 0.0);
  hil::ControllerStatusData st;
  c.compute(state_at(60), &st);
  const Eigen::Vector4d q10 = target(0, 10).q_des;
  EXPECT_LT((st.attitude_error_B -
             hil::att::multiply(hil::att::conjugate(q10), state_at(60).q_BN).tail<3>()).norm(), 1e-15);
  c.set_target(target(0.5, -20));  // same time: replaced
  c.compute(state_at(61), &st);
  EXPECT_LT((st.attitude_error_B -
             hil::att::multiply(hil::att::conjugate(target(0, -20).q_des), state_at(61).q_BN).tail<3>())
                .norm(), 1e-15);
}

TEST(Controller, Eq87ScalesTheGimbalRatesByOneFactor) {
  ControllerParams wide = unsaturated(Steering::kMoorePenrose);
  wide.targets = {target(0, -90)};
  ControllerParams tight = wide;
  tight.gimbal_rate_max = 5 * kDeg;
  GcmgController a(wide), b(tight);
  hil::ControllerStatusData sa, sb;
  const Eigen::VectorXd ua = a.compute(state_at(0), &sa).gimbal_rate_cmd;
  const Eigen::VectorXd ub = b.compute(state_at(0), &sb).gimbal_rate_cmd;
  ASSERT_GT(ua.cwiseAbs().maxCoeff(), 5 * kDeg);
  EXPECT_FALSE(sa.gimbal_rate_saturated);
  EXPECT_TRUE(sb.gimbal_rate_saturated);
  EXPECT_NEAR(ub.cwiseAbs().maxCoeff(), 5 * kDeg, 1e-15);
  EXPECT_LT((ub - ua * (5 * kDeg / ua.cwiseAbs().maxCoeff())).norm(), 1e-15);  // same direction
}

TEST(Controller, StepperRateIsClippedOnItsOwn) {
  ControllerParams wide = unsaturated(Steering::kGcmgNullMotion);
  ControllerParams tight = wide;
  tight.stepper_rate_max = 0.1;
  GcmgController a(wide), b(tight);
  hil::ControllerStatusData sa, sb;
  const auto ca = a.compute(state_at(0), &sa);
  const auto cb = b.compute(state_at(0), &sb);
  ASSERT_LT(ca.stepper_rate_cmd, -0.1);
  EXPECT_DOUBLE_EQ(cb.stepper_rate_cmd, -0.1);
  EXPECT_TRUE(sb.stepper_rate_saturated);
  EXPECT_FALSE(sb.gimbal_rate_saturated);
  EXPECT_EQ(ca.gimbal_rate_cmd, cb.gimbal_rate_cmd);  // gimbals untouched
}

TEST(Controller, StepperAngleLimitsStopMotionThatWouldCrossThem) {
  ControllerParams p = unsaturated(Steering::kGcmgNullMotion);
  p.stepper_angle_min = 0.3 - 0.001;  // theta_z = 0.3 in state_at(); the null term drives it down
  p.stepper_angle_max = 1.0;
  GcmgController c(p);
  hil::ControllerStatusData st;
  const auto cmd = c.compute(state_at(0), &st);
  EXPECT_TRUE(st.stepper_angle_limited);
  EXPECT_NEAR(0.3 + cmd.stepper_rate_cmd * 0.01, p.stepper_angle_min, 1e-15);
  p.stepper_angle_min = 0.3;  // at the limit: no further motion outwards
  GcmgController at(p);
  EXPECT_EQ(at.compute(state_at(0)).stepper_rate_cmd, 0.0);
}

TEST(Controller, NoNanAtAnExactlySingularConfiguration) {
  ControllerParams p;
  p.targets = {target(0, -90)};
  GcmgController c(p);
  hil::PlantStateData s;
  s.gimbal_angle = deg4(-90, 0, 90, 0);  // P1 eq. 77: A's x row is zero, and so is D's at theta_z = 0
  s.stepper_angle = 0.0;
  hil::ControllerStatusData st;
  const auto cmd = c.compute(s, &st);
  EXPECT_TRUE(cmd.gimbal_rate_cmd.allFinite());
  EXPECT_TRUE(std::isfinite(cmd.stepper_rate_cmd));
  EXPECT_TRUE(st.damped_inverse);
  EXPECT_LT(st.sigma_min, 1e-12);
  EXPECT_NEAR(st.manipulability_R, 0.0, 1e-12);
  EXPECT_LE(cmd.gimbal_rate_cmd.cwiseAbs().maxCoeff(), p.gimbal_rate_max * (1 + 1e-15));
  // Away from it the plain inverse is used.
  hil::ControllerStatusData st2;
  c.compute(state_at(1), &st2);
  EXPECT_FALSE(st2.damped_inverse);
  EXPECT_GT(st2.sigma_min, 0.1);
}

TEST(Controller, InvalidStateGivesZeroCommandNotAThrow) {
  GcmgController c{unsaturated(Steering::kGcmgNullMotion)};
  hil::PlantStateData s = state_at(1);
  s.omega_B.x() = std::nan("");
  hil::ControllerStatusData st;
  auto cmd = c.compute(s, &st);
  EXPECT_TRUE(st.invalid_state);
  EXPECT_EQ(cmd.gimbal_rate_cmd, Eigen::VectorXd::Zero(4));
  s = state_at(2);
  s.gimbal_angle = Eigen::VectorXd::Zero(3);
  cmd = c.compute(s, &st);
  EXPECT_TRUE(st.invalid_state);
  EXPECT_EQ(cmd.gimbal_rate_cmd.size(), 4);
  EXPECT_EQ(cmd.step, 2u);
}

namespace {

std::string refusal(const ControllerParams& p) {
  try {
    GcmgController c(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(Controller, RefusesBadParamsWithNumbers) {
  ControllerParams p;
  p.gamma = Eigen::VectorXd::Zero(4);
  EXPECT_NE(refusal(p).find("needs 5"), std::string::npos) << refusal(p);
  EXPECT_NE(refusal(p).find("got 4"), std::string::npos) << refusal(p);
  p = ControllerParams{};
  p.gimbal_rate_max = 0;
  EXPECT_NE(refusal(p).find("gimbal_rate_max"), std::string::npos) << refusal(p);
  p = ControllerParams{};
  p.kw = -1;
  EXPECT_NE(refusal(p).find("-1"), std::string::npos) << refusal(p);
  p = ControllerParams{};
  p.stepper_angle_min = 1;
  p.stepper_angle_max = -1;
  EXPECT_NE(refusal(p).find("min < max"), std::string::npos) << refusal(p);
  p = ControllerParams{};
  p.gimbal_target = Eigen::VectorXd::Zero(2);
  EXPECT_NE(refusal(p).find("gimbal_target"), std::string::npos) << refusal(p);
  p = ControllerParams{};
  hil::AttitudeTargetData bad;
  bad.q_des = Eigen::Vector4d::Zero();
  p.targets = {bad};
  EXPECT_NE(refusal(p).find("targets[0]"), std::string::npos) << refusal(p);
  EXPECT_EQ(refusal(ControllerParams{}), "accepted");
}

TEST(Controller, SensorsSourceUsesTheReadingsAndRefusesAStateWithoutThem) {
  ControllerParams p = unsaturated(Steering::kMoorePenrose);
  p.targets = {target(0.0, -90.0)};
  ControllerParams ps = p;
  ps.attitude_source = hil::controller::AttitudeSource::kSensors;
  GcmgController truth(p), sensors(ps);

  hil::PlantStateData s = state_at(5);
  hil::ControllerStatusData st;
  // No readings on the state: the sensors controller must not fall back on the truth.
  const auto none = sensors.compute(s, &st);
  EXPECT_TRUE(st.invalid_state);
  EXPECT_EQ(none.gimbal_rate_cmd.norm(), 0.0);

  // Readings that differ from the truth: the sensors controller acts on them, exactly as
  // the truth controller acts on a state whose truth equals those readings.
  s.measured = true;
  s.q_BN_meas = hil::att::from_axis_angle(Eigen::Vector3d(0.3, -1, 0.4), 2 * kDeg);
  s.omega_B_meas = Eigen::Vector3d(-0.01, 0.03, 0.002);
  hil::PlantStateData as_truth = s;
  as_truth.q_BN = s.q_BN_meas;
  as_truth.omega_B = s.omega_B_meas;
  hil::ControllerStatusData st_s, st_t, st_true;
  const auto c_s = sensors.compute(s, &st_s);
  const auto c_t = truth.compute(as_truth, &st_t);
  const auto c_true = truth.compute(s, &st_true);  // same controller, same step: recomputed
  EXPECT_FALSE(st_s.invalid_state);
  EXPECT_EQ(c_s.gimbal_rate_cmd, c_t.gimbal_rate_cmd);
  EXPECT_EQ(st_s.torque_cmd_B, st_t.torque_cmd_B);
  EXPECT_GT((c_s.gimbal_rate_cmd - c_true.gimbal_rate_cmd).norm(), 1e-3);

  // A non-finite reading is unusable even though the truth is fine.
  s.omega_B_meas[1] = std::nan("");
  sensors.compute(s, &st);
  EXPECT_TRUE(st.invalid_state);
}
