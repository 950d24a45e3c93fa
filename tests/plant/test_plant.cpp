// GcmgPlant: invariants of the dynamics, lockstep stepping, refusals.
#include "hil/plant/gcmg_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using hil::att::kDeg;
using hil::plant::GcmgPlant;
using hil::plant::Integrator;
using hil::plant::PlantParams;

namespace {

// Non-trivial body and initial motion so every term of the dynamics is exercised.
PlantParams tumbling() {
  PlantParams p;
  p.inertia_B << 1.2, 0.05, -0.02, 0.05, 0.9, 0.03, -0.02, 0.03, 1.1;
  p.omega0_B = Eigen::Vector3d(0.1, -0.2, 0.15);
  p.q0_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, 2, 3), 0.7);
  p.initial.stepper_angle = 0.4;
  return p;
}

// Arbitrary rates, drawn anew every step within +-amp (stepper included: an impulse
// every step). With amp = 20 deg/s the body turns at up to ~20 deg/s, as in P1's run.
void drive(GcmgPlant& plant, int steps, double dt, std::mt19937& rng, double amp = 20 * kDeg) {
  std::uniform_real_distribution<double> g(-amp, amp);
  for (int k = 0; k < steps; ++k) {
    Eigen::VectorXd rate(4);
    rate << g(rng), g(rng), g(rng), g(rng);
    plant.advance(rate, g(rng), dt);
  }
}

double drift_over(GcmgPlant& plant, int steps, double amp, unsigned seed) {
  const Eigen::Vector3d H0 = plant.inertial_momentum();
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    drive(plant, 1, 0.01, rng, amp);
    worst = std::max(worst, (plant.inertial_momentum() - H0).norm() / H0.norm());
  }
  return worst;
}

std::string why_of(GcmgPlant& plant, const hil::ActuatorStateData& a) {
  std::string why;
  EXPECT_FALSE(plant.step(a, &why));
  return why;
}

hil::ActuatorStateData hold(const GcmgPlant& plant) {
  hil::ActuatorStateData a;
  a.step = plant.state().step;
  a.gimbal_rate = Eigen::VectorXd::Zero(4);
  a.gimbal_angle = plant.state().gimbal_angle;
  a.stepper_angle = plant.state().stepper_angle;
  return a;
}

}  // namespace

TEST(Plant, InitialStateAndClusterMomentumOfP1Eq32) {
  const PlantParams p;
  GcmgPlant plant(p);
  const auto& s = plant.state();
  EXPECT_EQ(s.step, 0u);
  EXPECT_EQ(s.t_s, 0.0);
  EXPECT_EQ(s.gimbal_angle.size(), 4);
  EXPECT_EQ(s.wheel_speed.size(), 4);
  EXPECT_DOUBLE_EQ(s.wheel_speed[2], 1047.2);
  EXPECT_LT((s.h_cluster_B - plant.cluster().momentum(p.initial.gimbal_angle)).norm(), 1e-15);
  EXPECT_FALSE(s.final_sample);
}

TEST(Plant, Rk4ConservesInertialMomentumWithArbitraryRates) {
  GcmgPlant plant(tumbling());
  const Eigen::Vector3d H0 = plant.inertial_momentum();
  std::mt19937 rng(5);
  double worst = 0.0, worst_q = 0.0;
  for (int block = 0; block < 20; ++block) {  // 20 s at dt = 0.01
    drive(plant, 100, 0.01, rng);
    worst = std::max(worst, (plant.inertial_momentum() - H0).norm() / H0.norm());
    worst_q = std::max(worst_q, std::abs(plant.state().q_BN.norm() - 1.0));
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(worst_q, 1e-9);
  // The stepper term is part of h_cluster_B (P1 eq. 32): it moved.
  EXPECT_NE(plant.state().stepper_rate, 0.0);
}

TEST(Plant, Rk4DriftIsTruncationErrorOfFourthOrder) {
  // At P1's rate limits (50 deg/s on all five axes, random every step) the drift is RK4's
  // truncation error: halving the step divides it by ~16. A dynamics term that broke
  // conservation would not shrink with the step.
  PlantParams p = tumbling();
  GcmgPlant one(p);
  p.substeps = 2;
  GcmgPlant two(p);
  const double d1 = drift_over(one, 2000, 50 * kDeg, 21);
  const double d2 = drift_over(two, 2000, 50 * kDeg, 21);
  EXPECT_GT(d1 / d2, 10.0) << d1 << " " << d2;
  EXPECT_LT(d2, 1e-10);
}

TEST(Plant, StepperRateJumpIsAnImpulseThatKeepsMomentum) {
  PlantParams p;
  GcmgPlant plant(p);
  const Eigen::Vector3d H0 = plant.inertial_momentum();
  plant.advance(Eigen::VectorXd::Zero(4), 0.8, 1e-9);  // nearly no integration: the jump alone
  EXPECT_LT((plant.inertial_momentum() - H0).norm(), 1e-14);
  // J delta_omega = -J_zz delta_theta_dot e_z with J = I.
  EXPECT_NEAR(plant.state().omega_B.z(), -38e-4 * 0.8, 1e-12);
  EXPECT_NEAR(plant.state().h_cluster_B.z() - plant.cluster().momentum_B(plant.state().gimbal_angle,
                                                                        plant.state().stepper_angle).z(),
              38e-4 * 0.8, 1e-15);
}

TEST(Plant, EulerExpIsThePaperSchemeAndDriftsMore) {
  PlantParams p = tumbling();
  p.integrator = Integrator::kEulerExp;
  GcmgPlant euler(p);
  GcmgPlant rk4(tumbling());
  const Eigen::Vector3d H0 = euler.inertial_momentum();
  std::mt19937 r1(9), r2(9);
  drive(euler, 2000, 0.01, r1);
  drive(rk4, 2000, 0.01, r2);
  const double drift_e = (euler.inertial_momentum() - H0).norm() / H0.norm();
  const double drift_r = (rk4.inertial_momentum() - H0).norm() / H0.norm();
  EXPECT_GT(drift_e, 100.0 * drift_r);
  EXPECT_LT(drift_e, 0.01);  // still the same motion, first order
  EXPECT_NEAR(euler.state().q_BN.norm(), 1.0, 1e-12);
  // Same held rates: the angles agree exactly (they are integrated exactly by both).
  EXPECT_LT((euler.state().gimbal_angle - rk4.state().gimbal_angle).norm(), 1e-9);
}

TEST(Plant, EulerExpUsesTheUpdatedOmegaInEq86) {
  PlantParams p;
  p.integrator = Integrator::kEulerExp;
  p.omega0_B = Eigen::Vector3d(0.3, 0, 0);
  p.initial.gimbal_angle = Eigen::VectorXd::Zero(4);  // h = 0: no gyroscopic coupling
  GcmgPlant plant(p);
  Eigen::VectorXd rate = Eigen::VectorXd::Zero(4);
  rate[1] = 0.5;
  const Eigen::Vector3d torque = -plant.cluster().jacobian(p.initial.gimbal_angle) * rate;  // J omega_dot
  plant.advance(rate, 0.0, 0.01);
  const Eigen::Vector3d w1 = p.omega0_B + 0.01 * torque;
  EXPECT_LT((plant.state().omega_B - w1).norm(), 1e-15);
  const Eigen::Vector4d q1 = hil::att::propagate_exp(p.q0_BN, w1, 0.01);
  EXPECT_LT((plant.state().q_BN - q1).norm(), 1e-15);
}

TEST(Plant, SubstepsConvergeToTheSameMotion) {
  PlantParams p = tumbling();
  GcmgPlant one(p);
  p.substeps = 4;
  GcmgPlant four(p);
  std::mt19937 r1(3), r2(3);
  drive(one, 200, 0.01, r1);
  drive(four, 200, 0.01, r2);
  EXPECT_LT((one.state().omega_B - four.state().omega_B).norm(), 1e-7);
}

TEST(Plant, LockstepStepAdvancesAndTakesMeasuredAngles) {
  PlantParams p;
  p.dt_s = 0.01;
  p.duration_s = 0.03;
  GcmgPlant plant(p);
  hil::ActuatorStateData a = hold(plant);
  a.gimbal_rate << 0.1, 0.2, -0.1, 0.0;
  a.stepper_rate = 0.5;
  a.gimbal_angle = plant.state().gimbal_angle + 0.01 * a.gimbal_rate;
  a.stepper_angle = 1.8 * kDeg / 256 * 17;  // quantised: authoritative
  std::string why;
  ASSERT_TRUE(plant.step(a, &why)) << why;
  EXPECT_EQ(plant.state().step, 1u);
  EXPECT_EQ(plant.state().stepper_angle, a.stepper_angle);
  EXPECT_EQ(plant.state().gimbal_angle, a.gimbal_angle);
  EXPECT_EQ(plant.state().stepper_rate, 0.5);
  EXPECT_EQ(plant.state().gimbal_rate, a.gimbal_rate);
  EXPECT_NE(plant.state().omega_B.norm(), 0.0);
  for (int k = 1; k < 3; ++k) {
    hil::ActuatorStateData b = hold(plant);
    ASSERT_TRUE(plant.step(b, &why)) << why;
  }
  EXPECT_EQ(plant.state().t_s, 3 * 0.01);  // computed, not accumulated
  EXPECT_TRUE(plant.state().final_sample);
}

TEST(Plant, RefusesBadActuatorStateAndKeepsTheState) {
  GcmgPlant plant{PlantParams{}};
  const hil::PlantStateData before = plant.state();
  hil::ActuatorStateData a = hold(plant);
  a.step = 5;
  EXPECT_NE(why_of(plant, a).find("step 5"), std::string::npos);
  a = hold(plant);
  a.gimbal_rate = Eigen::VectorXd::Zero(3);
  EXPECT_NE(why_of(plant, a).find("3 entries, expected 4"), std::string::npos);
  a = hold(plant);
  a.gimbal_angle = Eigen::VectorXd::Zero(5);
  EXPECT_NE(why_of(plant, a).find("gimbal_angle has 5"), std::string::npos);
  a = hold(plant);
  a.gimbal_rate[2] = std::nan("");
  EXPECT_NE(why_of(plant, a).find("not finite"), std::string::npos);
  a = hold(plant);
  a.stepper_rate = INFINITY;
  EXPECT_NE(why_of(plant, a).find("stepper_rate"), std::string::npos);
  EXPECT_EQ(plant.state().step, before.step);
  EXPECT_EQ(plant.state().omega_B, before.omega_B);
  EXPECT_EQ(plant.state().q_BN, before.q_BN);
  EXPECT_EQ(plant.state().gimbal_angle, before.gimbal_angle);
  // advance/sync never throw and ignore unusable input.
  plant.advance(Eigen::VectorXd::Zero(2), 0.0, 0.01);
  plant.advance(Eigen::VectorXd::Zero(4), NAN, 0.01);
  plant.sync_actuators(Eigen::VectorXd::Zero(3), 0.0);
  EXPECT_EQ(plant.state().gimbal_angle, before.gimbal_angle);
  EXPECT_EQ(plant.state().omega_B, before.omega_B);
}

TEST(Plant, SyncActuatorsOverwritesPositions) {
  GcmgPlant plant{PlantParams{}};
  const Eigen::VectorXd d = Eigen::VectorXd::Constant(4, 0.25);
  plant.sync_actuators(d, -0.5);
  EXPECT_EQ(plant.state().gimbal_angle, d);
  EXPECT_EQ(plant.state().stepper_angle, -0.5);
  EXPECT_LT((plant.state().h_cluster_B - plant.cluster().momentum_B(d, -0.5)).norm(), 1e-15);
}

namespace {

std::string refusal(const PlantParams& p) {
  try {
    GcmgPlant plant(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(Plant, RefusesBadParamsWithNumbers) {
  PlantParams p;
  p.inertia_B(1, 1) = -2.0;
  EXPECT_NE(refusal(p).find("positive definite"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.inertia_B = Eigen::Matrix3d::Zero();
  EXPECT_NE(refusal(p).find("(spacecraft.inertia_kgm2)"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.inertia_B(0, 1) = 0.1;
  EXPECT_NE(refusal(p).find("symmetric"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.inertia_B = Eigen::Vector3d(1, 1, 3).asDiagonal();
  EXPECT_NE(refusal(p).find("triangle"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.initial.gimbal_angle = Eigen::VectorXd::Zero(3);
  EXPECT_NE(refusal(p).find("expected 4 numbers in [-10000, 10000] deg, got 3 numbers (initial.gimbal_deg)"),
            std::string::npos)
      << refusal(p);
  p = PlantParams{};
  p.q0_BN = Eigen::Vector4d(1, 1, 0, 0);
  EXPECT_NE(refusal(p).find("unit quaternion"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.dt_s = 0.0;
  EXPECT_NE(refusal(p).find("expected a plant step > 0 s, got 0 (run.dt_s)"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.substeps = 0;
  EXPECT_NE(refusal(p).find("expected integer in [1, 100000], got 0 (plant.substeps)"), std::string::npos)
      << refusal(p);
  p = PlantParams{};
  p.cluster.wheel_speed = -3;
  EXPECT_NE(refusal(p).find("got -3 (cluster.wheel_speed_rad_s)"), std::string::npos) << refusal(p);
  EXPECT_EQ(refusal(PlantParams{}), "accepted");
}
