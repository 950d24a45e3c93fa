// loadPlantParams: the scenario file layout (run/cluster/spacecraft/initial/plant).
#include "hil/plant/gcmg_plant.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

using hil::att::kDeg;

TEST(PlantConfig, ReadsTheP1Scenario) {
  const auto doc = hil::config::Document::load(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  const hil::plant::PlantParams p = hil::plant::loadPlantParams(doc.root(), hil::loadRunConfig(doc.root()));
  doc.ignore_sections({"dds", "controller", "gateway", "expect"});
  const auto run = doc.root().child("run");
  for (const char* k : {"name", "clock", "step_timeout_s", "start_timeout_s"}) run.ignore(k);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  EXPECT_DOUBLE_EQ(p.dt_s, 0.01);
  EXPECT_DOUBLE_EQ(p.duration_s, 20.0);
  EXPECT_DOUBLE_EQ(p.cluster.wheel_inertia, 9.5e-4);
  EXPECT_DOUBLE_EQ(p.cluster.skew_angle, 54.73 * kDeg);
  EXPECT_EQ(p.inertia_B, Eigen::Matrix3d::Identity());
  EXPECT_EQ(p.q0_BN, Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_NEAR(p.initial.gimbal_angle[0], -70 * kDeg, 1e-15);
  EXPECT_NEAR(p.initial.gimbal_angle[2], 75 * kDeg, 1e-15);
  EXPECT_EQ(p.integrator, hil::plant::Integrator::kRk4);
  EXPECT_EQ(p.substeps, 1);
  EXPECT_NO_THROW(hil::plant::GcmgPlant{p});
}

TEST(PlantConfig, FullInertiaAndEulerExp) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.005, duration_s: 1}\n"
      "cluster: {type: gcmg, count: 4}\n"
      "spacecraft: {inertia_kgm2: [2, 0.1, 0, 0.1, 3, 0, 0, 0, 4], q0: [0, 1, 0, 0], omega0_deg_s: [1, 2, 3]}\n"
      "initial: {gimbal_deg: [1, 2, 3, 4], stepper_deg: 10}\n"
      "plant: {integrator: euler_exp, substeps: 2}\n");
  const auto p = hil::plant::loadPlantParams(doc.root(), hil::loadRunConfig(doc.root()));
  EXPECT_NO_THROW(doc.finish());
  EXPECT_DOUBLE_EQ(p.inertia_B(0, 1), 0.1);
  EXPECT_DOUBLE_EQ(p.inertia_B(2, 2), 4.0);
  EXPECT_EQ(p.q0_BN, Eigen::Vector4d(0, 1, 0, 0));
  EXPECT_NEAR(p.omega0_B.z(), 3 * kDeg, 1e-15);
  EXPECT_NEAR(p.initial.gimbal_angle[3], 4 * kDeg, 1e-15);
  EXPECT_NEAR(p.initial.stepper_angle, 10 * kDeg, 1e-15);
  EXPECT_EQ(p.integrator, hil::plant::Integrator::kEulerExp);
  EXPECT_EQ(p.substeps, 2);
  EXPECT_DOUBLE_EQ(p.dt_s, 0.005);
}

TEST(PlantConfig, RefusesBadValuesNamingTheKey) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.01, duration_s: 1}\n"
      "cluster: {type: gcmg, count: 4}\n"
      "spacecraft: {inertia_kgm2: [1, 1], q0: [1, 1, 0, 0]}\n"
      "initial: {gimbal_deg: [1, 2, 3]}\n"
      "plant: {integrator: rk45}\n",
      "bad.yaml");
  hil::plant::loadPlantParams(doc.root(), hil::loadRunConfig(doc.root()));
  std::set<std::string> keys;
  for (const auto& i : doc.issues()) keys.insert(i.key);
  EXPECT_TRUE(keys.count("spacecraft.inertia_kgm2"));
  EXPECT_TRUE(keys.count("spacecraft.q0"));
  EXPECT_TRUE(keys.count("initial.gimbal_deg"));
  EXPECT_TRUE(keys.count("plant.integrator"));
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
}
