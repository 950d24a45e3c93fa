// run_in_process on the shipped P1 scenario: deterministic and on target.
#include "hil/runner/in_process.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace {

const std::string kScenario = std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml";
constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;

hil::runner::Scenario scenario() {
  ::unsetenv("HIL_DOMAIN_ID");  // not used by the in-process run; keeps the file's values
  return hil::runner::loadScenario(kScenario);
}

std::string csv(const hil::runner::Record& r) {
  std::ostringstream os;
  hil::runner::write_csv(os, r);
  return os.str();
}

TEST(runnerInProcess, TwoRunsGiveIdenticalCsv) {
  const auto s = scenario();
  const auto a = hil::runner::run_in_process(s);
  const auto b = hil::runner::run_in_process(s);
  ASSERT_EQ(a.rows.size(), static_cast<std::size_t>(s.run.steps() + 1));
  const std::string ca = csv(a), cb = csv(b);
  EXPECT_GT(ca.size(), 100000u);
  EXPECT_TRUE(ca == cb) << "two in-process runs of one scenario differ";
}

TEST(runnerInProcess, RollsToTargetWithThetaZAtMinus90) {
  const auto s = scenario();
  const auto r = hil::runner::run_in_process(s);
  ASSERT_EQ(r.rows.size(), 2001u);
  // Steps in order, one per dt, the last flagged final.
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    ASSERT_EQ(r.rows[k].state.step, k);
    ASSERT_TRUE(r.rows[k].has_status);
    ASSERT_EQ(r.rows[k].state.final_sample, k + 1 == r.rows.size()) << k;
  }
  EXPECT_NEAR(r.rows.back().state.t_s, 20.0, 1e-9);
  const double theta_z_deg = r.rows.back().state.stepper_angle * kRad2Deg;
  EXPECT_NEAR(theta_z_deg, -90.0, 0.2);
  // Nothing moves before the first target at 2 s.
  EXPECT_EQ(r.rows[100].state.stepper_angle, 0.0);
  const auto sum = hil::runner::summarize(r, s.controller.targets.back().q_des, s.run.dt_s);
  EXPECT_NEAR(sum.final_theta_z_deg, theta_z_deg, 1e-12);
  EXPECT_LT(sum.final_attitude_error_deg, 1.0);
  EXPECT_GT(sum.settle_1deg_s, 2.0);
  EXPECT_LT(sum.settle_1deg_s, 20.0);
}

}  // namespace

TEST(runnerInProcess, ControllerOnSeededSensorsCompletesTheManoeuvreReproducibly) {
  // plant.sensors + controller.attitude_source sensors: the loop closes on readings
  // (attitude noise, gyro noise and bias), not on the truth.
  auto s = scenario();
  s.plant.sensors.enabled = true;
  s.plant.sensors.attitude_noise_rad = 1e-4;
  s.plant.sensors.gyro_noise_rad_s = 1e-4;
  s.plant.sensors.gyro_bias_rad_s = Eigen::Vector3d(2e-4, -1e-4, 1e-4);
  s.plant.sensors.seed = 7;
  s.controller.attitude_source = hil::controller::AttitudeSource::kSensors;
  const auto truth = hil::runner::run_in_process(scenario());
  const auto a = hil::runner::run_in_process(s);
  const auto b = hil::runner::run_in_process(s);
  EXPECT_TRUE(csv(a) == csv(b)) << "the same seed must give the same run";
  const Eigen::Vector4d q_des = s.controller.targets.back().q_des;
  const auto err_deg = [&](const hil::runner::Record& r) {
    return hil::runner::summarize(r, q_des, s.run.dt_s).final_attitude_error_deg;
  };
  const double e_truth = err_deg(truth), e_sensors = err_deg(a);
  std::cout << "final attitude error: truth " << e_truth << " deg, on sensors " << e_sensors << " deg\n";
  EXPECT_LT(e_sensors, 1.0);
  EXPECT_GT(std::abs(e_sensors - e_truth), 1e-4);  // the readings, not the truth, closed the loop
  for (const auto& row : a.rows) ASSERT_FALSE(row.has_status && row.status.invalid_state) << "t = " << row.state.t_s;
  s.plant.sensors.seed = 8;
  EXPECT_FALSE(csv(hil::runner::run_in_process(s)) == csv(a)) << "another seed, other readings";
}

TEST(runnerInProcess, ARefusedActuatorStateStopsTheRunNamingTheStep) {
  // Torque-driven gimbals: the gateway reports torques and no gimbal angles, which a
  // plant that integrates gimbal rates (this scenario's) refuses. The run must stop
  // there, not go on with a plant that stands still.
  auto s = scenario();
  s.gateway.gimbal_mode = hil::gateway::GimbalMode::kTorque;
  try {
    hil::runner::run_in_process(s);
    ADD_FAILURE() << "the run went on past a refused actuator state";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("the plant refused the actuator state for step 0: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("gimbal_rate has 0 entries"), std::string::npos) << msg;
  }
}

TEST(runnerInProcess, EveryShippedScenarioPassesItsOwnPaperCheck) {
  // Each file in scenarios/ that carries `expect:` must reproduce its figures in process
  // (the modbus ones need hil-drive-sim and run in the integration tests).
  ::unsetenv("HIL_DOMAIN_ID");
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(HIL_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const auto s = hil::runner::loadScenario(entry.path().string());
    if (s.gateway.backend != "sim" || s.expect.figures.empty()) continue;
    const auto r = hil::runner::run_in_process(s);
    Eigen::Vector4d q(1, 0, 0, 0);  // the latest target, as `hil run` takes it
    double t_latest = -1;
    for (const auto& t : s.controller.targets)
      if (t.t_from_s >= t_latest) t_latest = t.t_from_s, q = t.q_des;
    const auto rows = hil::runner::check(s.expect, r, q, s.run.dt_s);
    ASSERT_EQ(rows.size(), s.expect.figures.size()) << entry.path();
    for (const auto& row : rows) EXPECT_TRUE(row.ok) << entry.path().filename() << ": " << row.e.figure << " = "
                                                     << (row.value ? std::to_string(*row.value) : "n/a")
                                                     << ", paper " << row.e.paper << " +- " << row.e.tol;
    ++checked;
  }
  std::cout << checked << " scenarios checked\n";
  EXPECT_GE(checked, 5);  // gcmg_roll90, vscmg_roll90_paper, vscmg_roll90_physical, p2_example1, p2_example2
}
