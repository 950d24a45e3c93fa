// loadControllerParams: the scenario file layout (run/cluster/controller).
#include "hil/controller/gcmg_controller.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <set>
#include <string>
#include <vector>

using hil::att::kDeg;

TEST(ControllerConfig, ReadsTheP1Scenario) {
  const auto doc = hil::config::Document::load(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  const auto p = hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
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
  // docs/design.md#erratum-error-quaternion: q_des = [cos(-45 deg), sin(-45 deg), 0, 0].
  EXPECT_LT((p.targets[0].q_des - Eigen::Vector4d(std::cos(-45 * kDeg), std::sin(-45 * kDeg), 0, 0)).norm(),
            1e-15);
  EXPECT_NO_THROW(hil::controller::GcmgController{p});
}

TEST(ControllerConfig, QuaternionTargetsAndMoorePenrose) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.02, duration_s: 1}\ncluster: {type: gcmg}\n"
      "controller:\n  steering: moore_penrose\n  targets:\n"
      "    - {t_s: 1.0, q: [0, 1, 0, 0]}\n    - {t_s: 0.5, euler321_deg: [0, 0, 30]}\n");
  const auto p = hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
  EXPECT_NO_THROW(doc.finish());
  EXPECT_EQ(p.steering, hil::controller::Steering::kMoorePenrose);
  ASSERT_EQ(p.targets.size(), 2u);
  EXPECT_EQ(p.targets[0].q_des, Eigen::Vector4d(0, 1, 0, 0));
  EXPECT_NEAR(p.targets[1].q_des[3], std::sin(15 * kDeg), 1e-15);
  EXPECT_DOUBLE_EQ(p.dt_s, 0.02);
}

TEST(ControllerConfig, RefusesBadValuesNamingTheKey) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.01, duration_s: 1}\ncluster: {type: gcmg}\n"
      "controller:\n  steering: sdb\n  null_motion: {gamma: [1, 1]}\n"
      "  stepper_angle_limits_deg: [10, -10]\n"
      "  targets:\n    - {t_s: 1.0, q: [0.5, 0.5, 0, 0]}\n    - {t_s: 2.0}\n",
      "bad.yaml");
  hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
  std::set<std::string> keys;
  for (const auto& i : doc.issues()) keys.insert(i.key);
  EXPECT_TRUE(keys.count("controller.steering"));
  EXPECT_TRUE(keys.count("controller.null_motion.gamma"));
  EXPECT_TRUE(keys.count("controller.stepper_angle_limits_deg"));
  EXPECT_TRUE(keys.count("controller.targets[0].q"));
  EXPECT_TRUE(keys.count("controller.targets[1].euler321_deg"));
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
}

// ---------------------------------------------------------------------------------------
// torque_law, gimbal_loop, reference_steering (P2 eq. 47, 56-57, 80)
// ---------------------------------------------------------------------------------------

namespace {

// P2's cluster (Table 1) and spacecraft; `controller` is the body of the controller section.
std::string p2_scenario(const std::string& controller, const std::string& inertia = "[86.2, 85.1, 113.6]") {
  return "run: {dt_s: 0.01, duration_s: 1}\n"
         "cluster: {type: sgcmg, skew_angle_deg: 54.74, wheel_inertia_kgm2: 0.05, wheel_speed_rad_s: 36,\n"
         "          transverse_inertia_kgm2: 0.04, gimbal_inertia_kgm2: 0.03}\n"
         "spacecraft: {inertia_kgm2: " + inertia + "}\n"
         "controller:\n" + controller;
}

// The issues recorded while loading `text` as file "p2.yaml"; the spacecraft section is
// the plant's too, so only its inertia is read here.
std::vector<hil::config::Issue> issues_of(const std::string& text) {
  const auto doc = hil::config::Document::parse(text, "p2.yaml");
  hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
  doc.ignore_sections({"spacecraft"});
  return doc.issues();
}

// The one issue on `key`; fails if there is none or more than one.
hil::config::Issue issue_on(const std::vector<hil::config::Issue>& issues, const std::string& key) {
  hil::config::Issue found;
  int n = 0;
  for (const auto& i : issues)
    if (i.key == key) {
      found = i;
      ++n;
    }
  EXPECT_EQ(n, 1) << "issues on " << key;
  for (const auto& i : issues) std::cout << "  " << i.str() << "\n";
  return found;
}

}  // namespace

TEST(ControllerConfig, ReadsP2TorqueLawGimbalLoopAndReference) {
  const auto doc = hil::config::Document::parse(
      p2_scenario("  steering: sda\n  torque_law: constant\n  constant_torque_Nm: [0, -0.5, 0.5]\n"
                  "  gimbal_loop: acceleration\n  k_delta_per_s: 100\n  reference_steering: singularity_robust\n"),
      "p2.yaml");
  const auto p = hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
  EXPECT_NO_THROW(doc.finish());
  EXPECT_EQ(p.torque_law, hil::controller::TorqueLaw::kConstant);
  EXPECT_EQ(p.constant_torque_B, Eigen::Vector3d(0, -0.5, 0.5));
  EXPECT_EQ(p.gimbal_loop, hil::controller::GimbalLoop::kAcceleration);
  EXPECT_DOUBLE_EQ(p.k_delta, 100.0);
  EXPECT_TRUE(p.has_reference);
  EXPECT_EQ(p.reference_steering, hil::controller::Steering::kSingularityRobust);
  EXPECT_EQ(p.spacecraft_inertia_B, Eigen::Matrix3d(Eigen::Vector3d(86.2, 85.1, 113.6).asDiagonal()));
  EXPECT_NO_THROW(hil::controller::GcmgController{p});
  // Defaults: pd, rate loop, no reference; the spacecraft inertia is not needed then.
  const auto d = hil::config::Document::parse("run: {dt_s: 0.01, duration_s: 1}\ncluster: {type: sgcmg}\ncontroller: {}\n");
  const auto q = hil::controller::loadControllerParams(d.root(), hil::loadRunConfig(d.root()));
  EXPECT_NO_THROW(d.finish());
  EXPECT_EQ(q.torque_law, hil::controller::TorqueLaw::kPd);
  EXPECT_EQ(q.gimbal_loop, hil::controller::GimbalLoop::kRate);
  EXPECT_FALSE(q.has_reference);
}

TEST(ControllerConfig, RefusesConstantTorqueLawWithoutItsTorque) {
  const auto i = issue_on(issues_of(p2_scenario("  torque_law: constant\n")), "controller.constant_torque_Nm");
  EXPECT_EQ(i.file, "p2.yaml");
  EXPECT_NE(i.expected.find("3"), std::string::npos) << i.expected;
  EXPECT_EQ(i.found, "missing");
  EXPECT_NE(i.str().find("p2.yaml"), std::string::npos);
  EXPECT_NE(i.str().find("controller.constant_torque_Nm"), std::string::npos);
}

TEST(ControllerConfig, RefusesZeroKDelta) {
  const auto i = issue_on(issues_of(p2_scenario("  gimbal_loop: acceleration\n  k_delta_per_s: 0\n")),
                          "controller.k_delta_per_s");
  EXPECT_EQ(i.file, "p2.yaml");
  EXPECT_NE(i.expected.find("1/s"), std::string::npos) << i.expected;
  EXPECT_EQ(i.found, "0");
}

TEST(ControllerConfig, RefusesVscmgWeightedAsReference) {
  const auto i = issue_on(issues_of(p2_scenario("  steering: sda\n  reference_steering: vscmg_weighted\n")),
                          "controller.reference_steering");
  EXPECT_EQ(i.file, "p2.yaml");
  EXPECT_NE(i.expected.find("gimbal-only"), std::string::npos) << i.expected;
  EXPECT_NE(i.found.find("vscmg_weighted"), std::string::npos) << i.found;
}

TEST(ControllerConfig, RefusesASingularInertiaForLyapunov) {
  const auto issues = issues_of(p2_scenario("  torque_law: lyapunov\n", "[1, 1, 0]"));
  const auto i = issue_on(issues, "spacecraft.inertia_kgm2");
  EXPECT_EQ(i.file, "p2.yaml");
  EXPECT_NE(i.found.find("singular"), std::string::npos) << i.found;
  EXPECT_NE(i.str().find("spacecraft.inertia_kgm2"), std::string::npos);
  // The acceleration loop needs it too (eq. 57's omega_dot); pd with the rate loop does not read it.
  issue_on(issues_of(p2_scenario("  gimbal_loop: acceleration\n", "[1, 1, 0]")), "spacecraft.inertia_kgm2");
  EXPECT_TRUE(issues_of(p2_scenario("  torque_law: pd\n", "[1, 1, 0]")).empty());
}

TEST(ControllerConfig, RefusesAnUnknownTorqueLaw) {
  const auto i = issue_on(issues_of(p2_scenario("  torque_law: lqr\n")), "controller.torque_law");
  EXPECT_EQ(i.file, "p2.yaml");
  for (const char* law : {"pd", "lyapunov", "constant"}) EXPECT_NE(i.expected.find(law), std::string::npos) << i.expected;
  EXPECT_NE(i.found.find("lqr"), std::string::npos) << i.found;
}

TEST(ControllerConfig, GimbalCommandTorqueNeedsTheAccelerationLoop) {
  const std::string base =
      "run: {dt_s: 0.01, duration_s: 1}\ncluster: {type: sgcmg, gimbal_inertia_kgm2: 0.03}\nspacecraft: {inertia_kgm2: [86.2, 85.1, 113.6]}\n";
  {
    const auto doc = hil::config::Document::parse(base + "controller: {steering: sda, gimbal_command: torque}\n", "c.yaml");
    hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
    std::string all;
    for (const auto& i : doc.issues()) all += i.str() + "\n";
    EXPECT_NE(all.find("c.yaml: controller.gimbal_command: expected rate unless gimbal_loop is acceleration"),
              std::string::npos)
        << all;
  }
  const auto doc = hil::config::Document::parse(
      base + "controller: {steering: sda, gimbal_loop: acceleration, gimbal_command: torque}\n", "c.yaml");
  const auto p = hil::controller::loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
  EXPECT_TRUE(doc.issues().empty());
  EXPECT_EQ(p.gimbal_command, hil::controller::GimbalCommand::kTorque);
  // The constructor refuses the same combination when built in code.
  auto q = p;
  q.gimbal_loop = hil::controller::GimbalLoop::kRate;
  EXPECT_THROW(hil::controller::make_controller(q), std::invalid_argument);
  // A VSCMG controller refuses every P2 option instead of ignoring it.
  hil::controller::ControllerParams v;
  v.cluster.type = hil::core::ClusterType::kVscmg;
  v.steering = hil::controller::Steering::kVscmgWeighted;
  v.gimbal_loop = hil::controller::GimbalLoop::kAcceleration;
  try {
    hil::controller::make_controller(v);
    FAIL() << "vscmg_weighted accepted gimbal_loop acceleration";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("VscmgController: expected rate with steering vscmg_weighted (P1's rate law), "
                                         "got acceleration (controller.gimbal_loop)"),
              std::string::npos)
        << e.what();
  }
}
