// The model library: every model through the Plant interface (make_plant), momentum
// invariants with gimbals, wheels and stepper moving, impulses, the P1 paper-replication
// wheel option, disturbance torque, sensors, refusals at load.
#include "hil/plant/cluster_plant.hpp"
#include "hil/plant/gcmg_plant.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant/sensors.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

using hil::att::kDeg;
using hil::core::ClusterType;
using hil::plant::Fidelity;
using hil::plant::Plant;
using hil::plant::PlantParams;

namespace {

struct Model {
  const char* name;
  ClusterType type;
  Fidelity fidelity;
  hil::core::Geometry geometry = hil::core::Geometry::kPyramid;
  int count = 4;
};

const std::vector<Model>& models() {
  static const std::vector<Model> m = {
      {"gcmg reduced (P1)", ClusterType::kGcmg, Fidelity::kReduced},
      {"gcmg full_order", ClusterType::kGcmg, Fidelity::kFullOrder},
      {"vscmg reduced", ClusterType::kVscmg, Fidelity::kReduced},
      {"vscmg full_order", ClusterType::kVscmg, Fidelity::kFullOrder},
      {"sgcmg reduced", ClusterType::kSgcmg, Fidelity::kReduced},
      {"sgcmg full_order", ClusterType::kSgcmg, Fidelity::kFullOrder},
      {"vscmg full_order roof of 6", ClusterType::kVscmg, Fidelity::kFullOrder, hil::core::Geometry::kRoof, 6},
      {"gcmg full_order pyramid of 3", ClusterType::kGcmg, Fidelity::kFullOrder, hil::core::Geometry::kPyramid, 3},
  };
  return m;
}

// Non-trivial body, initial motion and CMG inertias (P1 Table 1 VSCMG column, with the
// J_s erratum) so every term of the dynamics is exercised.
PlantParams tumbling(const Model& m) {
  PlantParams p;
  p.cluster.type = m.type;
  p.cluster.count = m.count;
  p.cluster.geometry = m.geometry;
  p.cluster.transverse_inertia = 9.5e-5;
  p.cluster.gimbal_inertia = 9.5e-5;
  p.cluster.frame_spin_inertia = 2e-5;
  p.fidelity = m.fidelity;
  p.inertia_B << 1.2, 0.05, -0.02, 0.05, 0.9, 0.03, -0.02, 0.03, 1.1;
  p.omega0_B = Eigen::Vector3d(0.1, -0.2, 0.15);
  p.q0_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, 2, 3), 0.7);
  p.initial.gimbal_angle = Eigen::VectorXd::LinSpaced(m.count, -1.0, 1.2);
  p.initial.stepper_angle = m.type == ClusterType::kGcmg ? 0.4 : 0.0;
  return p;
}

// Arbitrary held rates drawn anew every step within +-amp (stepper too: an impulse every
// step); the wheels take a random walk of up to +-amp_wheel rad/s^2 (a VSCMG's wheel
// motor), bounded to +-5 % of nominal.
struct Driver {
  std::mt19937 rng;
  double amp, amp_wheel;
  Eigen::VectorXd Om;
  Driver(unsigned seed, int n, double amp_rad_s, double wheel_rad_s2 = 200.0)
      : rng(seed), amp(amp_rad_s), amp_wheel(wheel_rad_s2), Om(Eigen::VectorXd::Constant(n, 1047.2)) {}
  void step(Plant& plant, double dt) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = static_cast<int>(Om.size());
    Eigen::VectorXd rate(n);
    for (int i = 0; i < n; ++i) rate[i] = amp * u(rng);
    const double st = amp * u(rng);
    for (int i = 0; i < n; ++i)
      Om[i] = std::clamp(Om[i] + amp_wheel * dt * u(rng), 0.95 * 1047.2, 1.05 * 1047.2);
    plant.advance(rate, st, dt, Om);
  }
};

double rel_drift(Plant& plant, Driver& d, int steps, double dt, double* worst_q = nullptr) {
  const Eigen::Vector3d H0 = plant.inertial_momentum();
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    d.step(plant, dt);
    worst = std::max(worst, (plant.inertial_momentum() - H0).norm() / H0.norm());
    if (worst_q) *worst_q = std::max(*worst_q, std::abs(plant.state().q_BN.norm() - 1.0));
  }
  return worst;
}

std::string refusal(const PlantParams& p) {
  try {
    hil::plant::make_plant(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(Models, FactoryPicksTheModelOfTypeAndFidelity) {
  for (const auto& m : models()) {
    const auto plant = hil::plant::make_plant(tumbling(m));
    const bool spine = m.type == ClusterType::kGcmg && m.fidelity == Fidelity::kReduced;
    EXPECT_EQ(dynamic_cast<const hil::plant::GcmgPlant*>(plant.get()) != nullptr, spine) << m.name;
    EXPECT_EQ(dynamic_cast<const hil::plant::ClusterPlant*>(plant.get()) != nullptr, !spine) << m.name;
    EXPECT_EQ(plant->state().gimbal_angle.size(), m.count) << m.name;
    EXPECT_EQ(plant->state().wheel_speed.size(), m.count) << m.name;
    EXPECT_FALSE(plant->state().measured) << m.name;
  }
  PlantParams p;
  p.sensors.enabled = true;
  EXPECT_NE(dynamic_cast<const hil::plant::SensedPlant*>(hil::plant::make_plant(p).get()), nullptr);
}

TEST(Models, Rk4ConservesInertialMomentumForEveryModelWithEverythingMoving) {
  for (const auto& m : models()) {
    auto plant = hil::plant::make_plant(tumbling(m));
    Driver d(5, m.count, 20 * kDeg);
    double worst_q = 0.0;
    const double drift = rel_drift(*plant, d, 2000, 0.01, &worst_q);  // 20 s at dt = 0.01
    EXPECT_LT(drift, 1e-10) << m.name;
    EXPECT_LT(worst_q, 1e-9) << m.name;
    // Everything moved: the wheels of a VSCMG follow the driver, the stepper turned.
    if (m.type == ClusterType::kVscmg)
      EXPECT_GT((plant->state().wheel_speed.array() - 1047.2).abs().maxCoeff(), 1.0) << m.name;
    else
      EXPECT_EQ(plant->state().wheel_speed, Eigen::VectorXd::Constant(m.count, 1047.2)) << m.name;
    if (m.type == ClusterType::kGcmg) EXPECT_NE(plant->state().stepper_rate, 0.0) << m.name;
    else EXPECT_EQ(plant->state().stepper_angle, 0.0) << m.name;
    std::cout << m.name << ": relative momentum drift over 20 s " << drift << "\n";
  }
}

// Realtime rejoin (docs/interface.md#rejoin): a new plant takes the bench's step and the
// drives' actuators, keeps the body it has (the scenario's initial one) and steps on from there.
TEST(Models, ResumeAtTakesTheBenchStepAndTheDrivesAndKeepsTheBody) {
  for (const auto& m : models()) {
    const PlantParams p = tumbling(m);
    auto plant = hil::plant::make_plant(p);
    const Eigen::Index n = m.count;
    hil::ActuatorStateData a;
    a.step = 1233;
    a.gimbal_angle = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
    a.gimbal_rate = Eigen::VectorXd::Constant(n, 0.05);
    a.stepper_angle = 0.4;
    a.stepper_rate = 0.01;
    a.wheel_speed = Eigen::VectorXd::Constant(n, 900.0);
    plant->resume_at(1234, a);
    const auto& s = plant->state();
    EXPECT_EQ(s.step, 1234u) << m.name;
    EXPECT_DOUBLE_EQ(s.t_s, 1234 * p.dt_s) << m.name;
    EXPECT_EQ(s.gimbal_angle, a.gimbal_angle) << m.name;
    EXPECT_EQ(s.gimbal_rate, a.gimbal_rate) << m.name;
    const bool stepper = m.type == ClusterType::kGcmg;
    EXPECT_EQ(s.stepper_angle, stepper ? 0.4 : 0.0) << m.name;
    EXPECT_EQ(s.stepper_rate, stepper ? 0.01 : 0.0) << m.name;
    EXPECT_EQ(s.wheel_speed, Eigen::VectorXd::Constant(n, m.type == ClusterType::kVscmg ? 900.0 : 1047.2)) << m.name;
    EXPECT_LT((s.omega_B - p.omega0_B).norm(), 1e-12) << m.name;
    EXPECT_LT((s.q_BN - p.q0_BN).norm(), 1e-12) << m.name;
    hil::ActuatorStateData next = a;
    next.step = 1234;
    next.gimbal_angle = a.gimbal_angle + a.gimbal_rate * p.dt_s;
    next.stepper_angle = a.stepper_angle + a.stepper_rate * p.dt_s;
    std::string why;
    ASSERT_TRUE(plant->step(next, &why)) << m.name << ": " << why;
    EXPECT_EQ(plant->state().step, 1235u) << m.name;
  }
}

TEST(Models, Rk4DriftShrinksWithTheStepForEveryModel) {
  // At P1's rate limits (50 deg/s, random every step) the drift is RK4's truncation
  // error: halving the step divides it by ~16. A term that broke conservation would not.
  for (const auto& m : models()) {
    PlantParams p = tumbling(m);
    auto one = hil::plant::make_plant(p);
    p.substeps = 2;
    auto two = hil::plant::make_plant(p);
    Driver d1(21, m.count, 50 * kDeg, 2000.0), d2(21, m.count, 50 * kDeg, 2000.0);
    const double e1 = rel_drift(*one, d1, 2000, 0.01), e2 = rel_drift(*two, d2, 2000, 0.01);
    EXPECT_GT(e1 / e2, 10.0) << m.name << ": " << e1 << " " << e2;
  }
}

TEST(Models, EulerExpIsFirstOrderAndAgreesWithRk4) {
  for (const auto& m : models()) {
    PlantParams p = tumbling(m);
    auto rk4 = hil::plant::make_plant(p);
    p.integrator = hil::plant::Integrator::kEulerExp;
    auto euler = hil::plant::make_plant(p);
    Driver d1(9, m.count, 20 * kDeg), d2(9, m.count, 20 * kDeg);
    const double er = rel_drift(*rk4, d1, 2000, 0.01), ee = rel_drift(*euler, d2, 2000, 0.01);
    EXPECT_GT(ee, 100.0 * er) << m.name;
    EXPECT_LT(ee, 0.02) << m.name;  // still the same motion, first order
    EXPECT_LT((euler->state().gimbal_angle - rk4->state().gimbal_angle).norm(), 1e-9) << m.name;
    EXPECT_NEAR(euler->state().q_BN.norm(), 1.0, 1e-12) << m.name;
  }
}

TEST(Models, MomentumFormAgreesWithTheSpineGcmgPlant) {
  // The same P1 GCMG equations (eq. 32-35) in two forms: GcmgPlant integrates omega,
  // ClusterPlant integrates H_B (P2 eq. 30). Both RK4: they agree to truncation error.
  const Model m{"gcmg reduced", ClusterType::kGcmg, Fidelity::kReduced};
  const PlantParams p = tumbling(m);
  hil::plant::GcmgPlant spine(p);
  hil::plant::ClusterPlant general(p);
  Driver d1(4, 4, 20 * kDeg), d2(4, 4, 20 * kDeg);
  for (int k = 0; k < 500; ++k) {
    d1.step(spine, 0.01);
    d2.step(general, 0.01);
  }
  EXPECT_LT((spine.state().omega_B - general.state().omega_B).norm(), 1e-9);
  EXPECT_LT((spine.state().q_BN - general.state().q_BN).norm(), 1e-9);
  EXPECT_LT((spine.state().h_cluster_B - general.state().h_cluster_B).norm(), 1e-9);
}

TEST(Models, RateAndSpeedChangesAreImpulsesThatKeepMomentum) {
  // Full order: a gimbal rate step r on CMG 1 gives the frame momentum I_g r g_1 (P2 eq. 11);
  // a wheel speed change dOmega gives J_s dOmega s_1. The body takes the opposite.
  PlantParams p;
  p.cluster.type = ClusterType::kVscmg;
  p.cluster.gimbal_inertia = 0.03;
  p.fidelity = Fidelity::kFullOrder;
  p.initial.gimbal_angle = Eigen::VectorXd::Zero(4);
  hil::plant::ClusterPlant plant(p);
  const Eigen::Vector3d H0 = plant.inertial_momentum();
  Eigen::VectorXd rate = Eigen::VectorXd::Zero(4);
  rate[0] = 0.5;
  Eigen::VectorXd Om = Eigen::VectorXd::Constant(4, 1047.2);
  plant.advance(rate, 0.0, 1e-9, Om);  // nearly no integration: the jump alone
  EXPECT_LT((plant.inertial_momentum() - H0).norm(), 1e-14);
  const Eigen::Vector3d g1 = plant.cluster().gimbal_axes().col(0), s1 = plant.cluster().spin_axes0().col(0);
  Eigen::Matrix3d I_cmg = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d g = plant.cluster().gimbal_axes().col(i), s = plant.cluster().spin_axes0().col(i);
    I_cmg += 9.5e-4 * s * s.transpose() + 0.03 * g * g.transpose();
  }
  const Eigen::Matrix3d M = p.inertia_B + I_cmg;
  // (the wheels' J_s Omega s_i cancel at delta = 0; over 1e-9 s gimbal 1 turned 5e-10 rad)
  const Eigen::Vector3d h_w = plant.cluster().momentum(plant.state().gimbal_angle);
  EXPECT_LT((M * plant.state().omega_B + 0.03 * 0.5 * g1 + h_w).norm(), 1e-12);
  // Wheel 1 up by 10 rad/s over a short interval: the body takes -J_s 10 s_1 (plus the frame's).
  hil::plant::ClusterPlant wheel(p);
  Om[0] += 10.0;
  wheel.advance(Eigen::VectorXd::Zero(4), 0.0, 1e-6, Om);
  EXPECT_LT((wheel.inertial_momentum() - H0).norm(), 1e-14);
  EXPECT_LT((M * wheel.state().omega_B + 9.5e-4 * 10.0 * s1).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(wheel.state().wheel_speed[0], 1047.2 + 10.0);
}

TEST(Models, PaperReplicationRestartsTheWheelsFromOmegaDesAndLosesTheirMomentum) {
  PlantParams p;
  p.cluster.type = ClusterType::kVscmg;
  p.vscmg_wheel_model = hil::plant::WheelModel::kPaperReplication;
  p.initial.gimbal_angle = Eigen::VectorXd::Zero(4);
  p.duration_s = 0.0;
  auto paper = hil::plant::make_plant(p);
  p.vscmg_wheel_model = hil::plant::WheelModel::kPhysical;
  auto physical = hil::plant::make_plant(p);
  const Eigen::Vector3d H0 = physical->inertial_momentum();
  // The steering law commands Omega + Omega_dot dt with Omega_dot = 500 rad/s^2 on wheel 1.
  for (int k = 0; k < 3; ++k) {
    for (Plant* plant : {paper.get(), physical.get()}) {
      hil::ActuatorStateData a;
      a.step = plant->state().step;
      a.gimbal_rate = Eigen::VectorXd::Zero(4);
      a.gimbal_angle = plant->state().gimbal_angle;
      a.wheel_speed = plant->state().wheel_speed;
      a.wheel_speed[0] += 500.0 * 0.01;
      std::string why;
      ASSERT_TRUE(plant->step(a, &why)) << why;
    }
  }
  // P1's bookkeeping: Omega_{k+1} = Omega_des + Omega_dot_k dt; physical: accumulated.
  EXPECT_NEAR(paper->state().wheel_speed[0], 1047.2 + 5.0, 1e-9);
  EXPECT_NEAR(physical->state().wheel_speed[0], 1047.2 + 15.0, 1e-9);
  // Both bodies took the same reaction torque -J_s Omega_dot s_1 for 0.03 s.
  EXPECT_LT((paper->state().omega_B - physical->state().omega_B).norm(), 1e-6);
  EXPECT_NEAR(physical->state().omega_B.y(), -9.5e-4 * 15.0, 1e-6);
  // Physical conserves momentum; the replication loses J_s (Omega_k - Omega_des) each step.
  EXPECT_LT((physical->inertial_momentum() - H0).norm(), 1e-14);
  EXPECT_NEAR((paper->inertial_momentum() - H0).norm(), 9.5e-4 * 10.0, 1e-8);
}

TEST(Models, DisturbanceTorqueChangesMomentumByExactlyItsImpulse) {
  for (const auto& m : models()) {
    PlantParams p = tumbling(m);
    p.disturbance_torque_N = Eigen::Vector3d(0.01, -0.02, 0.005);
    auto plant = hil::plant::make_plant(p);
    const Eigen::Vector3d H0 = plant->inertial_momentum();
    Driver d(7, m.count, 20 * kDeg);
    double worst = 0.0;
    for (int k = 1; k <= 2000; ++k) {
      d.step(*plant, 0.01);
      const Eigen::Vector3d expect = H0 + p.disturbance_torque_N * (0.01 * k);
      worst = std::max(worst, (plant->inertial_momentum() - expect).norm() / expect.norm());
    }
    EXPECT_LT(worst, 1e-10) << m.name;
    // And the impulse is really there: 20 s of it moved H far more than the tolerance.
    EXPECT_GT((plant->inertial_momentum() - H0).norm(), 0.4) << m.name;
  }
}

TEST(Models, WithoutStepperTheStepperInputIsIgnoredAndVscmgNeedsWheelSpeeds) {
  PlantParams p;
  p.cluster.type = ClusterType::kVscmg;
  auto plant = hil::plant::make_plant(p);
  hil::ActuatorStateData a;
  a.step = 0;
  a.gimbal_rate = Eigen::VectorXd::Zero(4);
  a.gimbal_angle = plant->state().gimbal_angle;
  a.stepper_rate = 1.0;
  a.stepper_angle = 0.01;
  std::string why;
  EXPECT_FALSE(plant->step(a, &why));
  EXPECT_NE(why.find("wheel_speed has 0 entries, expected 4"), std::string::npos) << why;
  EXPECT_EQ(plant->state().step, 0u);
  a.wheel_speed = Eigen::VectorXd::Constant(4, 1047.2);
  ASSERT_TRUE(plant->step(a, &why)) << why;
  EXPECT_EQ(plant->state().stepper_angle, 0.0);
  EXPECT_EQ(plant->state().omega_B, Eigen::Vector3d::Zero());
  a = hil::ActuatorStateData{};
  a.step = 1;
  a.gimbal_rate = Eigen::VectorXd::Zero(4);
  a.gimbal_angle = plant->state().gimbal_angle;
  a.wheel_speed = Eigen::VectorXd::Constant(4, NAN);
  EXPECT_FALSE(plant->step(a, &why));
  EXPECT_NE(why.find("wheel_speed not finite"), std::string::npos) << why;
}

TEST(Models, SyncKeepsMomentumInTheMomentumForm) {
  // A quantised stepper angle or a re-synchronised gimbal changes omega, not H.
  const Model m{"gcmg full_order", ClusterType::kGcmg, Fidelity::kFullOrder};
  auto plant = hil::plant::make_plant(tumbling(m));
  const Eigen::Vector3d H0 = plant->inertial_momentum();
  plant->sync_actuators(Eigen::VectorXd::Constant(4, 0.3), -0.2);
  EXPECT_EQ(plant->state().stepper_angle, -0.2);
  EXPECT_LT((plant->inertial_momentum() - H0).norm(), 1e-15);
}

TEST(Sensors, ReadingsAreSeededTruthPlusBiasAndNoiseOfTheRightSize) {
  PlantParams p;
  p.omega0_B = Eigen::Vector3d(0.01, 0.02, -0.01);
  p.duration_s = 0.0;
  p.sensors.enabled = true;
  p.sensors.attitude_noise_rad = 1e-3;
  p.sensors.gyro_noise_rad_s = 2e-4;
  p.sensors.gyro_bias_rad_s = Eigen::Vector3d(1e-3, -2e-3, 5e-4);
  p.sensors.seed = 42;
  auto a = hil::plant::make_plant(p), b = hil::plant::make_plant(p);
  p.sensors.seed = 43;
  auto c = hil::plant::make_plant(p);
  Eigen::Vector3d sum_g = Eigen::Vector3d::Zero(), sq_g = Eigen::Vector3d::Zero(), sq_a = Eigen::Vector3d::Zero();
  const int n = 4000;
  bool differs = false;
  for (int k = 0; k < n; ++k) {
    for (Plant* plant : {a.get(), b.get(), c.get()}) {
      hil::ActuatorStateData act;
      act.step = plant->state().step;
      act.gimbal_rate = Eigen::VectorXd::Zero(4);
      act.gimbal_angle = plant->state().gimbal_angle;
      ASSERT_TRUE(plant->step(act));
    }
    const auto& s = a->state();
    ASSERT_TRUE(s.measured);
    EXPECT_EQ(s.q_BN_meas, b->state().q_BN_meas);  // same seed, same readings
    EXPECT_EQ(s.omega_B_meas, b->state().omega_B_meas);
    differs = differs || s.omega_B_meas != c->state().omega_B_meas;
    const Eigen::Vector3d e_g = s.omega_B_meas - s.omega_B - p.sensors.gyro_bias_rad_s;
    sum_g += s.omega_B_meas - s.omega_B;
    sq_g += e_g.cwiseAbs2();
    const Eigen::Vector4d dq = hil::att::multiply(hil::att::conjugate(s.q_BN), s.q_BN_meas);
    sq_a += (2.0 * dq.tail<3>() * (dq[0] < 0 ? -1.0 : 1.0)).cwiseAbs2();
    EXPECT_NEAR(s.q_BN_meas.norm(), 1.0, 1e-12);
  }
  EXPECT_TRUE(differs);
  const Eigen::Vector3d mean_g = sum_g / n;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean_g[i], p.sensors.gyro_bias_rad_s[i], 4.0 * 2e-4 / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sq_g[i] / n), 2e-4, 0.05 * 2e-4);
    EXPECT_NEAR(std::sqrt(sq_a[i] / n), 1e-3, 0.05 * 1e-3);
  }
  // The truth is untouched by the sensors.
  PlantParams q = p;
  q.sensors = hil::plant::SensorParams{};
  auto truth = hil::plant::make_plant(q);
  for (int k = 0; k < n; ++k) {
    hil::ActuatorStateData act;
    act.step = truth->state().step;
    act.gimbal_rate = Eigen::VectorXd::Zero(4);
    act.gimbal_angle = truth->state().gimbal_angle;
    ASSERT_TRUE(truth->step(act));
  }
  EXPECT_EQ(truth->state().q_BN, c->state().q_BN);
  EXPECT_EQ(truth->state().omega_B, c->state().omega_B);
}

TEST(ModelsConfig, ReadsModelDisturbanceAndSensorKeys) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.01, duration_s: 1}\n"
      "cluster: {type: vscmg, count: 4, transverse_inertia_kgm2: 9.5e-5, gimbal_inertia_kgm2: 9.5e-5}\n"
      "spacecraft: {inertia_kgm2: [1, 1, 1], disturbance_torque_Nm: [0.001, 0, -0.002]}\n"
      "initial: {gimbal_deg: [-70, 0, 75, 0]}\n"
      "plant:\n  fidelity: full_order\n  vscmg_wheel_model: paper_replication\n"
      "  sensors: {attitude_noise_rad: 1.0e-4, gyro_noise_rad_s: 1.0e-5, gyro_bias_rad_s: [1.0e-4, 0, 0], seed: 7}\n");
  const PlantParams p = hil::plant::loadPlantParams(doc.root(), hil::loadRunConfig(doc.root()));
  EXPECT_NO_THROW(doc.finish());
  EXPECT_EQ(p.cluster.type, ClusterType::kVscmg);
  EXPECT_EQ(p.fidelity, Fidelity::kFullOrder);
  EXPECT_EQ(p.vscmg_wheel_model, hil::plant::WheelModel::kPaperReplication);
  EXPECT_EQ(p.disturbance_torque_N, Eigen::Vector3d(0.001, 0, -0.002));
  EXPECT_TRUE(p.sensors.enabled);
  EXPECT_DOUBLE_EQ(p.sensors.attitude_noise_rad, 1e-4);
  EXPECT_DOUBLE_EQ(p.sensors.gyro_bias_rad_s.x(), 1e-4);
  EXPECT_EQ(p.sensors.seed, 7u);
  EXPECT_NO_THROW(hil::plant::make_plant(p));
}

TEST(ModelsConfig, RefusesBadParametersAtLoadWithTheKeyAndTheNumber) {
  const auto issues_of = [](const std::string& yaml) {
    const auto doc = hil::config::Document::parse(yaml, "bad.yaml");
    hil::plant::loadPlantParams(doc.root(), hil::loadRunConfig(doc.root()));
    std::vector<hil::config::Issue> v = doc.issues();
    EXPECT_THROW(doc.finish(), hil::config::ConfigError) << yaml;
    return v;
  };
  const auto has = [](const std::vector<hil::config::Issue>& v, const std::string& key,
                      const std::string& number) {
    for (const auto& i : v)
      if (i.key == key && i.found.find(number) != std::string::npos) return true;
    for (const auto& i : v) std::cout << "  " << i.str() << "\n";
    return false;
  };
  const std::string run = "run: {dt_s: 0.01, duration_s: 1}\ninitial: {gimbal_deg: [0, 0, 0, 0]}\n";
  // Negative inertia.
  EXPECT_TRUE(has(issues_of(run + "cluster: {count: 4}\nspacecraft: {inertia_kgm2: [1, -2, 1]}\n"),
                  "spacecraft.inertia_kgm2", "-2"));
  // A singular inertia matrix (rank 2).
  EXPECT_TRUE(has(issues_of(run + "cluster: {count: 4}\nspacecraft: {inertia_kgm2: [1, 1, 0, 1, 1, 0, 0, 0, 1]}\n"),
                  "spacecraft.inertia_kgm2", "singular"));
  // Zero wheel momentum.
  EXPECT_TRUE(has(issues_of(run + "cluster: {count: 4, wheel_speed_rad_s: 0}\nspacecraft: {}\n"),
                  "cluster.wheel_speed_rad_s", "0"));
  EXPECT_TRUE(has(issues_of(run + "cluster: {count: 4, wheel_inertia_kgm2: 0}\nspacecraft: {}\n"),
                  "cluster.wheel_inertia_kgm2", "0"));
  // N outside 3..16.
  EXPECT_TRUE(has(issues_of(run + "cluster: {count: 2}\nspacecraft: {}\n"), "cluster.count", "2"));
  EXPECT_TRUE(has(issues_of(run + "cluster: {count: 17}\nspacecraft: {}\n"), "cluster.count", "17"));
  // Gimbal axes that are not unit vectors.
  EXPECT_TRUE(has(issues_of("run: {dt_s: 0.01}\ninitial: {gimbal_deg: [0, 0, 0]}\nspacecraft: {}\n"
                            "cluster:\n  count: 3\n  gimbals:\n"
                            "    - {gimbal_axis: [1, 0, 0], spin_axis0: [0, 1, 0]}\n"
                            "    - {gimbal_axis: [0, 1.2, 0], spin_axis0: [0, 0, 1]}\n"
                            "    - {gimbal_axis: [0, 0, 1], spin_axis0: [1, 0, 0]}\n"),
                  "cluster.gimbals[1].gimbal_axis", "1.2"));
  // A stepper angle for a cluster without a stepper, paper replication for a GCMG.
  EXPECT_TRUE(has(issues_of("run: {dt_s: 0.01}\ninitial: {gimbal_deg: [0, 0, 0, 0], stepper_deg: 5}\n"
                            "spacecraft: {}\ncluster: {type: sgcmg}\n"),
                  "initial.stepper_deg", "5"));
  EXPECT_TRUE(has(issues_of(run + "spacecraft: {}\ncluster: {type: gcmg}\nplant: {vscmg_wheel_model: paper_replication}\n"),
                  "plant.vscmg_wheel_model", "paper_replication"));
}

TEST(ModelsConfig, ConstructorsRefuseWithTheFieldAndTheNumber) {
  PlantParams p;
  p.cluster.type = ClusterType::kVscmg;
  p.inertia_B = Eigen::Vector3d(1, 1, 0).asDiagonal();
  EXPECT_NE(refusal(p).find("singular"), std::string::npos) << refusal(p);
  p.inertia_B = Eigen::Vector3d(1, -1, 1).asDiagonal();
  EXPECT_NE(refusal(p).find("positive definite"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.cluster.type = ClusterType::kSgcmg;
  p.initial.stepper_angle = 0.1;
  EXPECT_NE(refusal(p).find("expected 0 (cluster.type sgcmg has no stepper), got 5.729577951 (initial.stepper_deg)"),
            std::string::npos)
      << refusal(p);
  p = PlantParams{};
  p.sensors.gyro_noise_rad_s = -1.0;
  EXPECT_NE(refusal(p).find("gyro_noise_rad_s"), std::string::npos) << refusal(p);
  p = PlantParams{};
  p.cluster.count = 6;  // gimbal_angle0 still has 4 entries
  EXPECT_NE(refusal(p).find("expected 6 numbers in [-10000, 10000] deg, got 4 numbers (initial.gimbal_deg)"),
            std::string::npos)
      << refusal(p);
  p = PlantParams{};
  p.fidelity = Fidelity::kFullOrder;
  EXPECT_THROW(hil::plant::GcmgPlant{p}, std::invalid_argument);  // GcmgPlant is the reduced model only
  EXPECT_EQ(refusal(p), "accepted");  // make_plant picks ClusterPlant for it
}

TEST(Models, FullOrderSatisfiesP2Eq33WithTheTable1Data) {
  // P2 Table 1 (docs/design.md#erratum-p2-inertia: I_s = 0.05, I_t = 0.04, I_g = 0.03), h_swr = 1.8 N m s,
  // Table 2's start (delta_0, delta_dot_0), a tumbling body. The plant's omega must solve
  // P2 eq. 33 with h_ga = I_g (A_g^T omega + delta_dot) (eq. 11, 17).
  PlantParams p;
  p.cluster.type = ClusterType::kSgcmg;
  p.cluster.skew_angle = 54.74 * kDeg;
  p.cluster.wheel_inertia = 0.05;  // I_sw
  p.cluster.wheel_speed = 1.8 / 0.05;
  p.cluster.transverse_inertia = 0.04;
  p.cluster.gimbal_inertia = 0.03;
  p.fidelity = Fidelity::kFullOrder;
  p.inertia_B = Eigen::Vector3d(86.2, 85.1, 113.6).asDiagonal();
  p.initial.gimbal_angle = (Eigen::VectorXd(4) << 13.5, -13.5, -54.3, 54.3).finished() * kDeg;
  p.omega0_B = Eigen::Vector3d(0.01, -0.02, 0.03);
  hil::plant::ClusterPlant plant(p);
  const Eigen::VectorXd d_dot = (Eigen::VectorXd(4) << 5.54, 9.20, 10.82, -1.98).finished() * kDeg;
  plant.advance(d_dot, 0.0, 0.5);
  const auto& s = plant.state();
  const auto& c = plant.cluster();
  const Eigen::Matrix3Xd As = c.spin_axes(s.gimbal_angle), At = -c.torque_axes(s.gimbal_angle);  // a_t = a_s x a_g
  const Eigen::Matrix3Xd& Ag = c.gimbal_axes();
  const Eigen::Vector3d& w = s.omega_B;
  const Eigen::VectorXd h_ga = 0.03 * (Ag.transpose() * w + s.gimbal_rate);
  const Eigen::VectorXd h_swr = Eigen::VectorXd::Constant(4, 1.8);
  const Eigen::Matrix3d Itot = p.inertia_B + 0.04 * At * At.transpose() + 0.05 * As * As.transpose();
  const Eigen::Vector3d rhs = plant.body_momentum() - As * h_swr - Ag * h_ga;  // P2 eq. 33
  EXPECT_LT((Itot * w - rhs).norm(), 1e-13);
  // P2 eq. 30 with no external torque: |h| is invariant in body axes too (one 0.5 s RK4
  // step: truncation error only).
  hil::plant::ClusterPlant start(p);
  EXPECT_NEAR(plant.body_momentum().norm(), start.body_momentum().norm(), 1e-10);
  EXPECT_GT((plant.body_momentum() - start.body_momentum()).norm(), 1e-3);  // but it turned
}
