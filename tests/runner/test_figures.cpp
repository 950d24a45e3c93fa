// The paper check: named figures of a run, expectations from YAML, verdicts.
#include "hil/config/config.hpp"
#include "hil/core/attitude.hpp"
#include "hil/runner/figures.hpp"
#include "hil/runner/in_process.hpp"
#include "hil/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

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

// ------------------------------------------------------------------ steering figures (P2)

// Five status rows at t = 0.1 k. Request (1, 0, 0.5) throughout; the produced torque
// gives errors e_k (norm / in-plane / along u = z):
//   k0 (0, 0, 0)      0    / 0    / 0
//   k1 (0.3, 0, 0.4)  0.5  / 0.3  / 0.4
//   k2 (0, -0.2, 0)   0.2  / 0.2  / 0
//   k3 (0.6, 0, 0)    0.6  / 0.6  / 0
//   k4 (0, 0, -0.7)   0.7  / 0    / 0.7
// The reference law runs from k1 on; SDA exceeds it (P2 eq. 80) at k3 and k4.
Record steering() {
  const Eigen::Vector3d produced[5] = {{1, 0, 0.5}, {0.7, 0, 0.1}, {1, 0.2, 0.5}, {0.4, 0, 0.5}, {1, 0, 1.2}};
  const double sigma[5] = {0.5, 0.3, 0.1, 0.2, 0.4};
  const double damping[5] = {0.0, 0.01, 0.04, 0.02, 0.0};
  const double cmd_err[5] = {5.0, 0.5, 0.2 * (1 + 5e-10), 0.31, 2e-12};
  const double ref_err[5] = {0.0, 0.5, 0.2, 0.3, 0.0};
  Record r;
  for (int k = 0; k < 5; ++k) {
    Row row;
    row.state.step = static_cast<std::uint64_t>(k);
    row.state.t_s = 0.1 * k;  // 0.30000000000000004 at k = 3
    row.state.gimbal_angle = Eigen::VectorXd::Zero(4);
    row.has_status = true;
    row.status.torque_request_B = Eigen::Vector3d(1, 0, 0.5);
    row.status.torque_produced_B = produced[k];
    row.status.singular_direction_B = Eigen::Vector3d::UnitZ();
    row.status.sigma_min = sigma[k];
    row.status.damping = damping[k];
    row.status.command_error_Nm = cmd_err[k];
    row.status.has_reference = k >= 1;  // k0's large command error has nothing to compare with
    row.status.reference_error_Nm = ref_err[k];
    if (k == 2) row.status.gimbal_torque_cmd = Eigen::Vector4d(0.01, -0.05, 0.02, 0.0);
    if (k == 3) row.status.gimbal_torque_cmd = Eigen::Vector4d(0.03, 0.0, -0.04, 0.01);
    r.rows.push_back(row);
  }
  return r;
}

std::optional<double> fig(const Record& r, const std::string& name, hil::runner::Window w = {}) {
  return hil::runner::figure(r, kIdentity, 0.1, name, w);
}

hil::runner::Window window(double from_s, double to_s) {
  hil::runner::Window w;
  w.from_s = from_s;
  w.to_s = to_s;
  return w;
}

TEST(runnerFigures, TorqueErrorFiguresSplitAlongTheSingularDirection) {
  const Record r = steering();
  EXPECT_NEAR(*fig(r, "max_torque_error_Nm"), 0.7, 1e-12);
  EXPECT_NEAR(*fig(r, "max_torque_error_inplane_Nm"), 0.6, 1e-12);
  EXPECT_NEAR(*fig(r, "max_torque_error_singular_Nm"), 0.7, 1e-12);
  // A tilted u: e = (1, 0, 0), u = (0.6, 0.8, 0): along u 0.6, in the plane sqrt(1 - 0.36) = 0.8.
  Record one;
  one.rows.push_back(r.rows[0]);
  one.rows[0].status.torque_produced_B = Eigen::Vector3d(0, 0, 0.5);
  one.rows[0].status.singular_direction_B = Eigen::Vector3d(0.6, 0.8, 0);
  EXPECT_NEAR(*fig(one, "max_torque_error_Nm"), 1.0, 1e-12);
  EXPECT_NEAR(*fig(one, "max_torque_error_singular_Nm"), 0.6, 1e-12);
  EXPECT_NEAR(*fig(one, "max_torque_error_inplane_Nm"), 0.8, 1e-12);
  // The sign of u does not matter.
  one.rows[0].status.singular_direction_B *= -1;
  EXPECT_NEAR(*fig(one, "max_torque_error_singular_Nm"), 0.6, 1e-12);
  EXPECT_NEAR(*fig(one, "max_torque_error_inplane_Nm"), 0.8, 1e-12);
}

TEST(runnerFigures, TotalVariationSumsConsecutiveStatusRows) {
  Record r = steering();
  const double tv = 0.5 + std::sqrt(0.29) + std::sqrt(0.4) + std::sqrt(0.85);
  EXPECT_NEAR(*fig(r, "torque_total_variation_Nm"), tv, 1e-12);
  // A row without status is skipped: k1 -> k3 directly, |(-0.3, 0, 0.4)| = 0.5.
  r.rows[2].has_status = false;
  EXPECT_NEAR(*fig(r, "torque_total_variation_Nm"), 0.5 + 0.5 + std::sqrt(0.85), 1e-12);
  // One status row: no change at all.
  EXPECT_EQ(*fig(steering(), "torque_total_variation_Nm", window(0.4, 0.4)), 0.0);
}

TEST(runnerFigures, Eq80CountsOnlyRowsWithAReferenceBeyondRounding) {
  const Record r = steering();
  // k1 equal, k2 within the 1e-9 relative slack, k3 above, k4 2e-12 over a zero reference.
  EXPECT_EQ(*fig(r, "eq80_violations"), 2.0);
  // The ratio leaves out k4 (reference error 0): 0.31 / 0.3 at k3.
  EXPECT_NEAR(*fig(r, "max_command_error_ratio_to_reference"), 0.31 / 0.3, 1e-12);
  EXPECT_EQ(*fig(r, "eq80_violations", window(0.0, 0.2)), 0.0);
  EXPECT_NEAR(*fig(r, "max_command_error_ratio_to_reference", window(0.0, 0.2)), 1 + 5e-10, 1e-14);
  // Just under the absolute slack over a zero reference: not a violation.
  Record tiny = steering();
  tiny.rows[4].status.command_error_Nm = 0.9e-12;
  EXPECT_EQ(*fig(tiny, "eq80_violations"), 1.0);
}

TEST(runnerFigures, ReferenceFiguresAreNulloptWithoutAReference) {
  Record r = steering();
  // Only row 0 in the window: it has no reference law.
  EXPECT_FALSE(fig(r, "eq80_violations", window(0.0, 0.05)).has_value());
  EXPECT_FALSE(fig(r, "max_command_error_ratio_to_reference", window(0.0, 0.05)).has_value());
  // A row without status does not count, whatever its flag says.
  for (auto& row : r.rows) row.status.has_reference = false;
  r.rows[3].has_status = false;
  r.rows[3].status.has_reference = true;
  EXPECT_FALSE(fig(r, "eq80_violations").has_value());
  EXPECT_FALSE(fig(r, "max_command_error_ratio_to_reference").has_value());
  // A reference that is always exact: the count exists (and is 1, k0's 5 N m), the ratio does not.
  Record exact = steering();
  for (auto& row : exact.rows) {
    row.status.has_reference = true;
    row.status.reference_error_Nm = 0.0;
    row.status.command_error_Nm = 0.0;
  }
  exact.rows[0].status.command_error_Nm = 5.0;
  EXPECT_EQ(*fig(exact, "eq80_violations"), 1.0);
  EXPECT_FALSE(fig(exact, "max_command_error_ratio_to_reference").has_value());
}

TEST(runnerFigures, SigmaDampingAndGimbalTorqueExtremes) {
  const Record r = steering();
  EXPECT_EQ(*fig(r, "min_sigma_min"), 0.1);
  EXPECT_EQ(*fig(r, "max_damping"), 0.04);
  EXPECT_EQ(*fig(r, "max_gimbal_torque_Nm"), 0.05);  // |-0.05| of k2
  EXPECT_EQ(*fig(r, "min_sigma_min", window(0.3, 0.4)), 0.2);
  EXPECT_EQ(*fig(r, "max_damping", window(0.3, 0.4)), 0.02);
  EXPECT_EQ(*fig(r, "max_gimbal_torque_Nm", window(0.3, 0.4)), 0.04);
  // No gimbal-loop output in the window (k0, k1, k4) or in the run: no figure.
  EXPECT_FALSE(fig(r, "max_gimbal_torque_Nm", window(0.0, 0.1)).has_value());
  Record rate_steering = steering();
  for (auto& row : rate_steering.rows) row.status.gimbal_torque_cmd.resize(0);
  EXPECT_FALSE(fig(rate_steering, "max_gimbal_torque_Nm").has_value());
}

TEST(runnerFigures, StatusFiguresIgnoreRowsWithoutStatus) {
  Record r = steering();
  // Realtime: unanswered rows carry a default (zero) or stale status that must not count.
  r.rows[2].has_status = false;  // sigma 0.1, damping 0.04, gimbal torque 0.05
  r.rows[4].has_status = false;  // error 0.7 along u, eq. 80 violation
  EXPECT_NEAR(*fig(r, "max_torque_error_Nm"), 0.6, 1e-12);
  EXPECT_NEAR(*fig(r, "max_torque_error_singular_Nm"), 0.4, 1e-12);
  EXPECT_EQ(*fig(r, "min_sigma_min"), 0.2);
  EXPECT_EQ(*fig(r, "max_damping"), 0.02);
  EXPECT_EQ(*fig(r, "max_gimbal_torque_Nm"), 0.04);
  EXPECT_EQ(*fig(r, "eq80_violations"), 1.0);
  for (auto& row : r.rows) row.has_status = false;
  for (const char* name : {"max_torque_error_Nm", "max_torque_error_inplane_Nm", "max_torque_error_singular_Nm",
                           "torque_total_variation_Nm", "eq80_violations", "max_command_error_ratio_to_reference",
                           "min_sigma_min", "max_damping", "max_gimbal_torque_Nm"})
    EXPECT_FALSE(fig(r, name).has_value()) << name;
}

TEST(runnerFigures, WindowSelectsRowsByTimeWithRoundingSlack) {
  const Record r = steering();
  EXPECT_NEAR(*fig(r, "max_torque_error_Nm", window(0.1, 0.2)), 0.5, 1e-12);
  EXPECT_NEAR(*fig(r, "max_torque_error_inplane_Nm", window(0.1, 0.2)), 0.3, 1e-12);
  EXPECT_NEAR(*fig(r, "max_torque_error_singular_Nm", window(0.1, 0.2)), 0.4, 1e-12);
  // to_s 0.3 takes the row at 0.1 * 3 = 0.30000000000000004.
  EXPECT_NEAR(*fig(r, "max_torque_error_Nm", window(0.1, 0.3)), 0.6, 1e-12);
  // Open ends: from 0.35 on is k4 only; up to 0.05 is k0 only.
  hil::runner::Window from;
  from.from_s = 0.35;
  EXPECT_NEAR(*fig(r, "max_torque_error_Nm", from), 0.7, 1e-12);
  EXPECT_NEAR(*fig(r, "torque_total_variation_Nm", from), 0.0, 1e-12);
  hil::runner::Window to;
  to.to_s = 0.05;
  EXPECT_EQ(*fig(r, "max_torque_error_Nm", to), 0.0);
  // Summary figures follow the window too: the state figures of the rows inside it.
  EXPECT_EQ(*fig(wheels(), "min_manipulability_R", window(0.02, 0.02)), 0.9);
  EXPECT_DOUBLE_EQ(*fig(wheels(), "min_manipulability_R_t_s", window(0.0, 0.015)), 0.01);
  // A window with no row has no figure.
  EXPECT_FALSE(fig(r, "max_torque_error_Nm", window(5.0, 6.0)).has_value());
  EXPECT_FALSE(fig(r, "min_manipulability_R", window(0.15, 0.18)).has_value());
}

TEST(runnerFigures, WindowKeysAreReadAndShownInTheTable) {
  const auto doc = hil::config::Document::parse(
      "expect:\n  source: P2\n  figures:\n"
      "    - {figure: max_torque_error_Nm, paper: 0.5, tol: 0.01, from_s: 0.1, to_s: 0.2, note: \"Fig. 3\"}\n"
      "    - {figure: max_torque_error_Nm, paper: 0.5, tol: 0.01}\n"
      "    - {figure: max_torque_error_inplane_Nm, paper: 0, tol: 1e-9, from_s: 0.35}\n"
      "    - {figure: eq80_violations, paper: 0, tol: 0, to_s: 0.2}\n",
      "x.yaml");
  const auto pc = hil::runner::loadPaperCheck(doc.root());
  EXPECT_NO_THROW(doc.finish());
  ASSERT_EQ(pc.figures.size(), 4u);
  EXPECT_EQ(*pc.figures[0].window.from_s, 0.1);
  EXPECT_EQ(*pc.figures[0].window.to_s, 0.2);
  EXPECT_TRUE(pc.figures[1].window.whole_run());
  EXPECT_FALSE(pc.figures[2].window.to_s.has_value());
  EXPECT_FALSE(pc.figures[3].window.from_s.has_value());
  const auto rows = hil::runner::check(pc, steering(), kIdentity, 0.1);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_TRUE(rows[0].ok) << rows[0].value.value_or(NAN);   // 0.5 inside [0.1, 0.2] s
  EXPECT_FALSE(rows[1].ok) << rows[1].value.value_or(NAN);  // 0.7 over the whole run
  EXPECT_TRUE(rows[2].ok) << rows[2].value.value_or(NAN);   // k4's error lies along u
  EXPECT_TRUE(rows[3].ok) << rows[3].value.value_or(NAN);   // no violation up to 0.2 s
  const std::string table = hil::runner::format_check(pc, rows);
  EXPECT_NE(table.find("max_torque_error_Nm [0.1, 0.2] s"), std::string::npos) << table;
  EXPECT_NE(table.find("max_torque_error_inplane_Nm [0.35, end] s"), std::string::npos) << table;
  EXPECT_NE(table.find("eq80_violations [start, 0.2] s"), std::string::npos) << table;
  EXPECT_NE(table.find("3 of 4 figures within tolerance"), std::string::npos) << table;
  // The paper column stays aligned under its header although the figure column widened.
  std::istringstream lines(table);
  std::string line, header;
  std::getline(lines, line);  // "Paper check (P2):"
  std::getline(lines, header);
  const std::size_t paper_end = header.find("paper") + 5;
  ASSERT_GT(paper_end, 2u + 32 + 1 + 10) << table;  // wider than the default 32
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(std::getline(lines, line));
    ASSERT_GT(line.size(), paper_end) << line;
    EXPECT_NE(line[paper_end - 1], ' ') << "\n" << table;
    EXPECT_EQ(line[paper_end], ' ') << "\n" << table;
  }
}

TEST(runnerFigures, WindowStartAfterItsEndIsRefusedAtLoad) {
  const auto doc = hil::config::Document::parse(
      "expect:\n  figures:\n"
      "    - {figure: max_torque_error_Nm, paper: 0, tol: 1, from_s: 0.1, to_s: 0.1}\n"
      "    - {figure: max_torque_error_Nm, paper: 0, tol: 1, from_s: 2.5, to_s: 0.25}\n",
      "x.yaml");
  hil::runner::loadPaperCheck(doc.root());
  const auto issues = doc.issues();
  ASSERT_EQ(issues.size(), 1u);  // an empty-length window [0.1, 0.1] is fine
  EXPECT_EQ(issues[0].key, "expect.figures[1].from_s");
  EXPECT_NE(issues[0].expected.find("to_s"), std::string::npos) << issues[0].expected;
  EXPECT_NE(issues[0].expected.find("0.25"), std::string::npos) << issues[0].expected;
  EXPECT_NE(issues[0].found.find("2.5"), std::string::npos) << issues[0].found;
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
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
