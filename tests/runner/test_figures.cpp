// The paper check: named figures of a run, expectations from YAML, verdicts.
#include "hil/config/config.hpp"
#include "hil/core/attitude.hpp"
#include "hil/runner/figures.hpp"
#include "hil/runner/in_process.hpp"
#include "hil/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using hil::runner::Record;
using hil::runner::Row;

// Three steps: the wheel of CMG 2 speeds up by 2 % and back; manipulability dips at step 1.
Record wheels() {
  Record r;
  for (int k = 0; k < 3; ++k) {
    Row row;
    row.state.step = static_cast<std::uint64_t>(k);
    row.state.t_s = 0.01 * k;
    row.state.gimbal_angle = Eigen::VectorXd::Zero(4);
    row.state.wheel_speed = Eigen::VectorXd::Constant(4, 1000.0);
    if (k == 1) row.state.wheel_speed[1] = 1020.0;
    row.has_status = true;
    row.status.manipulability_R = k == 1 ? 0.2 : 0.9;
    row.status.manipulability_A = k == 1 ? 0.1 : 0.5;
    row.status.gimbal_rate_saturated = k <= 1;
    r.rows.push_back(row);
  }
  return r;
}

const Eigen::Vector4d kIdentity(1, 0, 0, 0);

TEST(runnerFigures, NamedFiguresComeFromTheRecord) {
  const Record r = wheels();
  EXPECT_NEAR(*hil::runner::figure(r, kIdentity, 0.01, "max_wheel_deviation_pct"), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(*hil::runner::figure(r, kIdentity, 0.01, "initial_manipulability_A"), 0.5);
  EXPECT_DOUBLE_EQ(*hil::runner::figure(r, kIdentity, 0.01, "min_manipulability_R"), 0.2);
  EXPECT_DOUBLE_EQ(*hil::runner::figure(r, kIdentity, 0.01, "min_manipulability_R_t_s"), 0.01);
  // Saturated during steps 0 and 1: the interval of step 1 ends at 0.02 s.
  EXPECT_DOUBLE_EQ(*hil::runner::figure(r, kIdentity, 0.01, "gimbal_rate_saturated_until_s"), 0.02);
  EXPECT_DOUBLE_EQ(*hil::runner::figure(r, kIdentity, 0.01, "stepper_rate_saturated_until_s"), 0.0);
  EXPECT_FALSE(hil::runner::figure(r, kIdentity, 0.01, "final_gimbal_5_deg").has_value());
  EXPECT_FALSE(hil::runner::figure(r, kIdentity, 0.01, "no_such_figure").has_value());
}

TEST(runnerFigures, UnknownFigureIsRefusedWithTheKnownNames) {
  const auto doc = hil::config::Document::parse(
      "expect:\n  figures:\n    - {figure: max_omega, paper: 1, tol: 0.1}\n", "x.yaml");
  hil::runner::loadPaperCheck(doc.root());
  const auto issues = doc.issues();
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "expect.figures[0].figure");
  EXPECT_NE(issues[0].expected.find("max_abs_omega_x_deg_s"), std::string::npos);
  EXPECT_NE(issues[0].found.find("max_omega"), std::string::npos);
}

TEST(runnerFigures, VerdictsFollowTheTolerance) {
  const auto doc = hil::config::Document::parse(
      "expect:\n  source: test\n  figures:\n"
      "    - {figure: max_wheel_deviation_pct, paper: 2.1, tol: 0.15}\n"
      "    - {figure: max_wheel_deviation_pct, paper: 2.1, tol: 0.05}\n"
      "    - {figure: final_gimbal_5_deg, paper: 0, tol: 1}\n",
      "x.yaml");
  const auto pc = hil::runner::loadPaperCheck(doc.root());
  doc.finish();
  const auto rows = hil::runner::check(pc, wheels(), kIdentity, 0.01);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_TRUE(rows[0].ok);
  EXPECT_FALSE(rows[1].ok);
  EXPECT_FALSE(rows[2].ok);  // a figure the run does not have never passes
  const std::string table = hil::runner::format_check(pc, rows);
  EXPECT_NE(table.find("MISSED"), std::string::npos);
  EXPECT_NE(table.find("1 of 3 figures within tolerance"), std::string::npos) << table;
}

TEST(runnerFigures, ShippedP1ScenarioPassesItsPaperCheck) {
  const auto sc = hil::runner::loadScenario(std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml");
  ASSERT_GE(sc.expect.figures.size(), 10u);
  const Record r = hil::runner::run_in_process(sc);
  Eigen::Vector4d target = sc.controller.targets.back().q_des;
  for (const auto& row : hil::runner::check(sc.expect, r, target, sc.run.dt_s))
    EXPECT_TRUE(row.ok) << row.e.figure << ": paper " << row.e.paper << ", run " << (row.value ? *row.value : NAN);
}

}  // namespace
