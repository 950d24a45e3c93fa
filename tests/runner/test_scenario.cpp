// loadScenario: the shipped P1 scenario, and a broken copy whose every problem is listed.
#include "hil/config/config.hpp"
#include "hil/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace {

const std::string kScenario = std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml";
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs with HIL_DOMAIN_ID unset (the file's domain is read), restoring it afterwards.
class runnerScenario : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("HIL_DOMAIN_ID")) saved_ = v;
    ::unsetenv("HIL_DOMAIN_ID");
  }
  void TearDown() override {
    if (saved_) ::setenv("HIL_DOMAIN_ID", saved_->c_str(), 1);
    if (!tmp_.empty()) std::remove(tmp_.c_str());
  }
  std::string write_tmp(const std::string& text) {
    tmp_ = ::testing::TempDir() + "runner_bad_scenario_" + std::to_string(::getpid()) + ".yaml";
    std::ofstream(tmp_) << text;
    return tmp_;
  }
  std::optional<std::string> saved_;
  std::string tmp_;
};

TEST_F(runnerScenario, LoadsTheShippedP1Scenario) {
  const hil::runner::Scenario s = hil::runner::loadScenario(kScenario);
  EXPECT_EQ(s.file, kScenario);
  // run
  EXPECT_EQ(s.run.name, "gcmg_roll90");
  EXPECT_EQ(s.run.clock, hil::ClockMode::kLockstep);
  EXPECT_EQ(s.run.dt_s, 0.01);
  EXPECT_EQ(s.run.duration_s, 20.0);
  EXPECT_EQ(s.run.steps(), 2000);
  EXPECT_EQ(s.run.step_timeout_s, 5.0);
  EXPECT_EQ(s.run.start_timeout_s, 30.0);
  // dds
  EXPECT_EQ(s.dds.domain_id, 42);
  EXPECT_EQ(s.dds.partition, "bench0");
  EXPECT_EQ(s.dds.transport, "loopback");
  // plant
  EXPECT_EQ(s.plant.cluster.count, 4);
  EXPECT_DOUBLE_EQ(s.plant.cluster.skew_angle, 54.73 * kDeg);
  EXPECT_EQ(s.plant.cluster.wheel_inertia, 9.5e-4);  // the erratum value, not Table 1's 9.5e-5
  EXPECT_EQ(s.plant.cluster.wheel_speed, 1047.2);
  EXPECT_EQ(s.plant.cluster.stepper_inertia, 38.0e-4);
  EXPECT_TRUE(s.plant.inertia_B.isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_EQ(s.plant.q0_BN, Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_EQ(s.plant.omega0_B, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.plant.initial.gimbal_angle.size(), 4);
  EXPECT_NEAR(s.plant.initial.gimbal_angle[0], -70.0 * kDeg, 1e-15);
  EXPECT_EQ(s.plant.initial.gimbal_angle[1], 0.0);
  EXPECT_NEAR(s.plant.initial.gimbal_angle[2], 75.0 * kDeg, 1e-15);
  EXPECT_EQ(s.plant.integrator, hil::plant::Integrator::kRk4);
  EXPECT_EQ(s.plant.substeps, 1);
  EXPECT_EQ(s.plant.dt_s, 0.01);
  // controller
  EXPECT_EQ(s.controller.kp, 1.6);
  EXPECT_EQ(s.controller.kw, 3.0);
  EXPECT_EQ(s.controller.steering, hil::controller::Steering::kGcmgNullMotion);
  EXPECT_EQ(s.controller.kappa, 1.0);
  EXPECT_NEAR(s.controller.stepper_target, -90.0 * kDeg, 1e-15);
  EXPECT_NEAR(s.controller.gimbal_rate_max, 50.0 * kDeg, 1e-15);
  EXPECT_NEAR(s.controller.stepper_rate_max, 50.0 * kDeg, 1e-15);
  ASSERT_EQ(s.controller.targets.size(), 1u);
  EXPECT_EQ(s.controller.targets[0].t_from_s, 2.0);
  const Eigen::Vector4d q_des(std::cos(-45.0 * kDeg), std::sin(-45.0 * kDeg), 0, 0);
  EXPECT_LT((s.controller.targets[0].q_des - q_des).norm(), 1e-12) << s.controller.targets[0].q_des.transpose();
  // gateway
  EXPECT_EQ(s.gateway.count, 4);
  EXPECT_EQ(s.gateway.backend, "sim");
  EXPECT_EQ(s.gateway.watchdog_s, 0.1);
  EXPECT_NEAR(s.gateway.gimbal.rate_max, 60.0 * kDeg, 1e-15);
  EXPECT_EQ(s.gateway.stepper.microsteps, 256);
  EXPECT_NEAR(s.gateway.stepper.step_angle, 1.8 * kDeg, 1e-15);
  EXPECT_NEAR(s.gateway.stepper.angle_min, -180.0 * kDeg, 1e-15);
  EXPECT_NEAR(s.gateway.stepper.angle_max, 180.0 * kDeg, 1e-15);
}

TEST_F(runnerScenario, EveryProblemOfABrokenScenarioIsListed) {
  std::string text = read_text(kScenario);
  ASSERT_FALSE(text.empty()) << kScenario;
  auto edit = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << "the shipped scenario no longer has '" << from << "'";
    text.replace(at, from.size(), to);
  };
  edit("  substeps: 1 ", "  extra_key: 3\n  substeps: many ");                        // depth 2 + wrong type
  edit("  kp: 1.6 ", "  kp: -1 ");                                                     // out of range
  edit("    kappa: 1.0 ", "    bogus: 1\n    kappa: 1.0 ");                              // depth 3
  edit("      euler321_deg: [-90.0, 0.0, 0.0]", "      euler321_deg: [-90.0, 0.0, 0.0]\n      note: x");  // in a list
  text += "surprise: 1\n";                                                               // depth 1
  const std::string file = write_tmp(text);

  try {
    hil::runner::loadScenario(file);
    FAIL() << "a broken scenario was accepted";
  } catch (const hil::config::ConfigError& e) {
    struct Want {
      std::string key, expected_has, found;
    };
    const Want wants[] = {
        {"surprise", "a known key", "unknown key"},
        {"plant.extra_key", "a known key", "unknown key"},
        {"controller.null_motion.bogus", "a known key", "unknown key"},
        {"controller.targets[0].note", "a known key", "unknown key"},
        {"plant.substeps", "integer", "'many'"},
        {"controller.kp", "number in [0", "-1"},
    };
    std::string all;
    for (const auto& i : e.issues()) all += i.str() + "\n";
    for (const Want& w : wants) {
      bool found = false;
      for (const auto& i : e.issues()) {
        if (i.key != w.key) continue;
        found = true;
        EXPECT_EQ(i.file, file);
        EXPECT_NE(i.expected.find(w.expected_has), std::string::npos) << i.str();
        EXPECT_EQ(i.found, w.found) << i.str();
        // The message names all four parts.
        const std::string msg = i.str();
        EXPECT_NE(msg.find(file), std::string::npos) << msg;
        EXPECT_NE(msg.find(w.key), std::string::npos) << msg;
        EXPECT_NE(msg.find(i.expected), std::string::npos) << msg;
        EXPECT_NE(msg.find(i.found), std::string::npos) << msg;
      }
      EXPECT_TRUE(found) << "no issue for " << w.key << "; issues:\n" << all;
      EXPECT_NE(std::string(e.what()).find(w.key), std::string::npos) << e.what();
    }
    // Nothing else of the (otherwise valid) file is reported.
    EXPECT_EQ(e.issues().size(), std::size(wants)) << all;
  }
}

// One file holds both processes' limits: a rejecting gateway below the controller's
// rates is refused by name; a clamping one is accepted with a warning.
TEST_F(runnerScenario, GatewayLimitsBelowTheControllersAreRefusedByName) {
  std::string text = read_text(kScenario);
  auto edit = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << "the shipped scenario no longer has '" << from << "'";
    text.replace(at, from.size(), to);
  };
  edit("    rate_max_deg_s: 60.0     # drive limit", "    rate_max_deg_s: 30.0     # drive limit");
  edit("    rate_max_deg_s: 60.0\n    angle_limits_deg", "    rate_max_deg_s: 40.0\n    angle_limits_deg");
  const std::string file = write_tmp(text);
  try {
    hil::runner::loadScenario(file);
    FAIL() << "a gateway below the controller's limits was accepted";
  } catch (const hil::config::ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 2u) << e.what();
    EXPECT_EQ(e.issues()[0].key, "gateway.gimbal.rate_max_deg_s") << e.what();
    EXPECT_EQ(e.issues()[0].found, "30 deg/s");
    EXPECT_NE(e.issues()[0].expected.find("controller.gimbal_rate_max_deg_s = 50 deg/s"), std::string::npos)
        << e.issues()[0].str();
    EXPECT_EQ(e.issues()[1].key, "gateway.stepper.rate_max_deg_s") << e.what();
    EXPECT_EQ(e.issues()[1].found, "40 deg/s");
  }
  edit("  watchdog_s: 0.1 ", "  over_limit: clamp\n  watchdog_s: 0.1 ");
  const auto s = hil::runner::loadScenario(write_tmp(text));
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("gateway.gimbal.rate_max_deg_s 30 deg/s is below controller.gimbal_rate_max_deg_s 50 deg/s"),
            std::string::npos)
      << s.warnings[0];
  EXPECT_TRUE(hil::runner::loadScenario(kScenario).warnings.empty());
}

TEST_F(runnerScenario, MissingFileIsRefusedNamingIt) {
  const std::string missing = ::testing::TempDir() + "no_such_scenario.yaml";
  try {
    hil::runner::loadScenario(missing);
    FAIL() << "a missing scenario file was accepted";
  } catch (const hil::config::ConfigError& e) {
    ASSERT_FALSE(e.issues().empty());
    EXPECT_EQ(e.issues().front().file, missing);
  }
}

}  // namespace
