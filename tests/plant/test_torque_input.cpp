// plant.gimbal_input torque: the full-order model driven by gimbal-axis torques (P2 eq.
// 30-35), the gimbal motion a state. Invariants, the state it starts from, what it refuses.
#include "hil/plant/cluster_plant.hpp"
#include "hil/plant/plant.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>

using hil::att::kDeg;
using hil::core::ClusterType;
using hil::plant::ClusterPlant;
using hil::plant::PlantParams;

namespace {

// P2 Table 1 cluster (inertias as read in docs/design.md#erratum-p2-inertia), a tumbling non-diagonal body.
PlantParams torque_driven(ClusterType type) {
  PlantParams p;
  p.cluster.type = type;
  p.cluster.skew_angle = 54.74 * kDeg;
  p.cluster.wheel_inertia = 0.05;
  p.cluster.wheel_speed = 36.0;
  p.cluster.transverse_inertia = 0.04;
  p.cluster.gimbal_inertia = 0.03;
  p.cluster.frame_spin_inertia = 0.01;
  p.cluster.stepper_inertia = 0.2;
  p.fidelity = hil::plant::Fidelity::kFullOrder;
  p.gimbal_input = hil::plant::GimbalInput::kTorque;
  p.inertia_B << 86.2, 1.0, -0.5, 1.0, 85.1, 0.7, -0.5, 0.7, 113.6;
  p.omega0_B = Eigen::Vector3d(0.02, -0.03, 0.01);
  p.q0_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, 2, 3), 0.7);
  p.initial.gimbal_angle = Eigen::Vector4d(13.5, -13.5, -54.3, 54.3) * kDeg;
  p.initial.gimbal_rate = Eigen::Vector4d(5.5, 9.2, 10.8, -2.0) * kDeg;
  p.initial.stepper_angle = type == ClusterType::kGcmg ? 0.3 : 0.0;
  return p;
}

}  // namespace

TEST(TorqueInput, StartsFromTheGivenRatesAndBodyRate) {
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    const PlantParams p = torque_driven(type);
    ClusterPlant plant(p);
    EXPECT_LT((plant.state().omega_B - p.omega0_B).norm(), 1e-15);
    EXPECT_LT((plant.state().gimbal_rate - p.initial.gimbal_rate).norm(), 1e-15);
    EXPECT_LT((plant.state().gimbal_angle - p.initial.gimbal_angle).norm(), 1e-15);
  }
}

TEST(TorqueInput, Rk4ConservesInertialMomentumWithArbitraryGimbalTorquesAndTheStepperMoving) {
  // Gimbal motor torques are internal: C_NB H_B stays constant (P2 eq. 30 with g_e = 0).
  for (ClusterType type : {ClusterType::kSgcmg, ClusterType::kGcmg}) {
    ClusterPlant plant(torque_driven(type));
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Eigen::Vector3d H0 = plant.inertial_momentum();
    double worst = 0.0, worst_q = 0.0;
    for (int k = 0; k < 2000; ++k) {  // 20 s at dt = 0.01 s
      Eigen::VectorXd tau(4);
      for (int i = 0; i < 4; ++i) tau[i] = 0.02 * u(rng);  // N m, a few deg/s^2 on I_g = 0.03
      plant.advance_torque(tau, 0.05 * u(rng), 0.01);
      worst = std::max(worst, (plant.inertial_momentum() - H0).norm() / H0.norm());
      worst_q = std::max(worst_q, std::abs(plant.state().q_BN.norm() - 1.0));
      ASSERT_TRUE(plant.state().gimbal_rate.allFinite());
    }
    std::cout << hil::core::to_string(type) << " torque input: momentum drift " << worst << ", |q| - 1 " << worst_q
              << ", final gimbal rates " << plant.state().gimbal_rate.transpose() / kDeg << " deg/s\n";
    EXPECT_LT(worst, 1e-10);
    EXPECT_LT(worst_q, 1e-9);
    // The torques did move the gimbals away from their initial rates.
    EXPECT_GT((plant.state().gimbal_rate - torque_driven(type).initial.gimbal_rate).norm(), 1e-3);
  }
}

TEST(TorqueInput, AGimbalTorqueAcceleratesItsGimbalByTauOverIgAtRest) {
  // Body and gimbals at rest, so the gyroscopic term of P2 eq. 31 is zero at the start:
  // delta_ddot_1 = tau / I_g minus what the body's reaction takes (I_g g g^T omega_dot).
  PlantParams p = torque_driven(ClusterType::kSgcmg);
  p.omega0_B.setZero();
  p.initial.gimbal_rate.setZero();
  ClusterPlant plant(p);
  const Eigen::Vector3d H0 = plant.inertial_momentum();  // the wheels' (they spin)
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(4);
  tau[0] = 0.003;  // N m
  const double dt = 1e-4;
  plant.advance_torque(tau, 0.0, dt);
  const double acc = plant.state().gimbal_rate[0] / dt;
  // The body reacts with I omega_dot ~ -g tau (its inertia is ~3000 x I_g): within 0.1 %.
  EXPECT_NEAR(acc, tau[0] / p.cluster.gimbal_inertia, 1e-3 * tau[0] / p.cluster.gimbal_inertia);
  EXPECT_LT(std::abs(plant.state().gimbal_rate[1]), 1e-3 * std::abs(plant.state().gimbal_rate[0]));
  // The momentum the gimbal took is the body's loss.
  EXPECT_LT((plant.inertial_momentum() - H0).norm(), 1e-15 * H0.norm() + 1e-18);
  EXPECT_GT(plant.state().omega_B.norm(), 0.0);
}

TEST(TorqueInput, StepTakesTheAppliedTorquesAndRefusesAStateWithoutThem) {
  ClusterPlant plant(torque_driven(ClusterType::kSgcmg));
  hil::ActuatorStateData a;
  a.step = 0;
  std::string why;
  EXPECT_FALSE(plant.step(a, &why));
  EXPECT_NE(why.find("gimbal_torque has 0 entries, expected 4"), std::string::npos) << why;
  a.gimbal_torque = Eigen::Vector4d(0.01, 0, 0, std::nan(""));
  EXPECT_FALSE(plant.step(a, &why));
  EXPECT_NE(why.find("gimbal_torque not finite"), std::string::npos) << why;
  a.gimbal_torque = Eigen::Vector4d(0.01, 0, 0, 0);
  ClusterPlant twin(torque_driven(ClusterType::kSgcmg));
  ASSERT_TRUE(plant.step(a, &why)) << why;  // angles and rates not measured: not needed
  twin.advance_torque(a.gimbal_torque, 0.0, twin.params().dt_s);
  EXPECT_EQ(plant.state().step, 1u);
  EXPECT_EQ(plant.state().gimbal_angle, twin.state().gimbal_angle);
  EXPECT_EQ(plant.state().omega_B, twin.state().omega_B);
  // Rate inputs are ignored by a torque-driven plant (nothing moves them).
  const Eigen::Vector4d q = twin.state().q_BN;
  twin.advance(Eigen::VectorXd::Constant(4, 1.0), 0.0, 0.01);
  EXPECT_EQ(twin.state().q_BN, q);
}

TEST(TorqueInput, RefusedWithoutTheFullOrderModelOrTheGimbalInertia) {
  const auto issues_of = [](const std::string& yaml) {
    const auto doc = hil::config::Document::parse(yaml, "bad.yaml");
    hil::plant::loadPlantParams(doc.root(), hil::loadRunConfig(doc.root()));
    std::string all;
    for (const auto& i : doc.issues()) all += i.str() + "\n";
    return all;
  };
  const std::string base = "run: {dt_s: 0.01, duration_s: 1}\ninitial: {gimbal_deg: [0, 0, 0, 0]}\nspacecraft: {}\n";
  const std::string reduced = issues_of(base + "cluster: {type: sgcmg, gimbal_inertia_kgm2: 0.03}\n"
                                               "plant: {gimbal_input: torque}\n");
  EXPECT_NE(reduced.find("bad.yaml: plant.gimbal_input: expected rate unless plant.fidelity is full_order"),
            std::string::npos)
      << reduced;
  const std::string no_ig = issues_of(base + "cluster: {type: sgcmg}\nplant: {gimbal_input: torque, fidelity: full_order}\n");
  EXPECT_NE(no_ig.find("I_g 0 kg m^2"), std::string::npos) << no_ig;
  const std::string vscmg = issues_of(base + "cluster: {type: vscmg, gimbal_inertia_kgm2: 0.03}\n"
                                             "plant: {gimbal_input: torque, fidelity: full_order}\n");
  EXPECT_NE(vscmg.find("cluster.type vscmg"), std::string::npos) << vscmg;
  EXPECT_NE(issues_of(base + "cluster: {type: sgcmg}\nplant: {gimbal_input: force}\n").find("plant.gimbal_input"),
            std::string::npos);
  // The constructor refuses the same, with the numbers.
  PlantParams p = torque_driven(ClusterType::kSgcmg);
  p.cluster.gimbal_inertia = 0.0;
  try {
    ClusterPlant plant(p);
    FAIL() << "accepted I_g = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ClusterPlant: expected rate unless cluster.gimbal_inertia_kgm2 > 0 (eq. 32 "
                                         "divides by I_g), got 'torque' with I_g 0 kg m^2 (plant.gimbal_input)"),
              std::string::npos)
        << e.what();
  }
}
