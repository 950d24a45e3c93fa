// loadControllerParams: the scenario file layout (run/cluster/controller).
#include "hil/controller/gcmg_controller.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

using hil::att::kDeg;

TEST(ControllerConfig, ReadsTheP1Scenario) {
  const auto doc = hil::config::Document::load(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  const auto p = hil::controller::loadControllerParams(doc.root());
  doc.ignore_sections({"dds", "spacecraft", "initial", "plant", "gateway", "expect"});
  const auto run = doc.root().child("run");
  for (const char* k : {"name", "clock", "duration_s", "step_timeout_s", "start_timeout_s"}) run.ignore(k);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  EXPECT_DOUBLE_EQ(p.kp, 1.6);
  EXPECT_DOUBLE_EQ(p.kw, 3.0);
  EXPECT_EQ(p.steering, hil::controller::Steering::kGcmgNullMotion);
  EXPECT_DOUBLE_EQ(p.kappa, 1.0);
  EXPECT_EQ(p.gamma, (Eigen::VectorXd(5) << 0, 0, 0, 0, 1).finished());
  EXPECT_NEAR(p.stepper_target, -90 * kDeg, 1e-15);
  EXPECT_NEAR(p.gimbal_rate_max, 50 * kDeg, 1e-15);
  EXPECT_NEAR(p.stepper_rate_max, 50 * kDeg, 1e-15);
  EXPECT_NEAR(p.stepper_angle_min, -180 * kDeg, 1e-15);
  EXPECT_NEAR(p.stepper_angle_max, 180 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(p.dt_s, 0.01);
  ASSERT_EQ(p.targets.size(), 1u);
  EXPECT_DOUBLE_EQ(p.targets[0].t_from_s, 2.0);
  // DESIGN: q_des = [cos(-45 deg), sin(-45 deg), 0, 0].
  EXPECT_LT((p.targets[0].q_des - Eigen::Vector4d(std::cos(-45 * kDeg), std::sin(-45 * kDeg), 0, 0)).norm(),
            1e-15);
  EXPECT_NO_THROW(hil::controller::GcmgController{p});
}

TEST(ControllerConfig, QuaternionTargetsAndMoorePenrose) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.02}\ncluster: {type: gcmg}\n"
      "controller:\n  steering: moore_penrose\n  targets:\n"
      "    - {t_s: 1.0, q: [0, 1, 0, 0]}\n    - {t_s: 0.5, euler321_deg: [0, 0, 30]}\n");
  const auto p = hil::controller::loadControllerParams(doc.root());
  EXPECT_NO_THROW(doc.finish());
  EXPECT_EQ(p.steering, hil::controller::Steering::kMoorePenrose);
  ASSERT_EQ(p.targets.size(), 2u);
  EXPECT_EQ(p.targets[0].q_des, Eigen::Vector4d(0, 1, 0, 0));
  EXPECT_NEAR(p.targets[1].q_des[3], std::sin(15 * kDeg), 1e-15);
  EXPECT_DOUBLE_EQ(p.dt_s, 0.02);
}

TEST(ControllerConfig, RefusesBadValuesNamingTheKey) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.01}\ncluster: {type: gcmg}\n"
      "controller:\n  steering: sdb\n  null_motion: {gamma: [1, 1]}\n"
      "  stepper_angle_limits_deg: [10, -10]\n"
      "  targets:\n    - {t_s: 1.0, q: [0.5, 0.5, 0, 0]}\n    - {t_s: 2.0}\n",
      "bad.yaml");
  hil::controller::loadControllerParams(doc.root());
  std::set<std::string> keys;
  for (const auto& i : doc.issues()) keys.insert(i.key);
  EXPECT_TRUE(keys.count("controller.steering"));
  EXPECT_TRUE(keys.count("controller.null_motion.gamma"));
  EXPECT_TRUE(keys.count("controller.stepper_angle_limits_deg"));
  EXPECT_TRUE(keys.count("controller.targets[0].q"));
  EXPECT_TRUE(keys.count("controller.targets[1].euler321_deg"));
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
}
