// P2 examples 1 and 2 (Ford & Hall 2000, Tables 1-3, Figures 3-5) through the shipped
// scenarios and the real cores (ClusterPlant full_order, GcmgController with the
// acceleration loop, the sim gateway), wired in-process exactly as `hil run --in-process`.
// P2 prints no numbers; its claims are inequalities between laws, checked run against run.
#include "hil/runner/in_process.hpp"
#include "hil/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

using hil::controller::Avoidance;
using hil::controller::Steering;
using hil::runner::Record;

namespace {

hil::runner::Scenario load(const char* name) {
  ::unsetenv("HIL_DOMAIN_ID");
  return hil::runner::loadScenario(std::string(HIL_SCENARIO_DIR) + "/" + name);
}

Eigen::Vector3d error(const hil::runner::Row& r) { return r.status.torque_request_B - r.status.torque_produced_B; }
double inplane(const hil::runner::Row& r) {
  const Eigen::Vector3d e = error(r), u = r.status.singular_direction_B;
  return (e - u * u.dot(e)).norm();
}

double total_variation(const Record& r) {
  double tv = 0.0;
  for (std::size_t i = 1; i < r.rows.size(); ++i)
    tv += (r.rows[i].status.torque_produced_B - r.rows[i - 1].status.torque_produced_B).norm();
  return tv;
}

double final_angle_deg(const Record& r, const Eigen::Vector4d& qf) {
  const Eigen::Vector4d q = r.rows.back().state.q_BN;
  return 2.0 * std::acos(std::min(1.0, std::abs(qf.dot(q)))) * 180.0 / M_PI;
}

}  // namespace

TEST(P2Example1Scenario, SdaNeverExceedsTheReferenceSrErrorAtAnyStep) {
  // P2 eq. 80 for the same D and L_r, live in the controller: SDA is commanded, SR is
  // solved beside it on the same request and only its error is reported.
  const auto s = load("p2_example1.yaml");
  ASSERT_EQ(s.controller.steering, Steering::kSda);
  ASSERT_TRUE(s.controller.has_reference);
  const Record r = hil::runner::run_in_process(s);
  ASSERT_EQ(r.rows.size(), 2001u);
  double worst = 0.0;
  for (const auto& row : r.rows) {
    ASSERT_TRUE(row.has_status && row.status.has_reference) << "t = " << row.state.t_s;
    ASSERT_LE(row.status.command_error_Nm, row.status.reference_error_Nm * (1 + 1e-9) + 1e-12)
        << "t = " << row.state.t_s;
    if (row.status.reference_error_Nm > 1e-9)
      worst = std::max(worst, row.status.command_error_Nm / row.status.reference_error_Nm);
  }
  std::cout << "P2 example 1 (scenario): worst commanded-error ratio SDA/SR " << worst << "\n";
  EXPECT_LT(worst, 1.0);
}

TEST(P2Example1Scenario, SdaProducesLessTorqueErrorThanSrAndAlmostNoneInThePlane) {
  auto s = load("p2_example1.yaml");
  const Record sda = hil::runner::run_in_process(s);
  s.controller.steering = Steering::kSingularityRobust;
  s.controller.reference_steering = Steering::kSda;
  const Record sr = hil::runner::run_in_process(s);
  ASSERT_EQ(sda.rows.size(), sr.rows.size());
  // P2 Fig. 3, bottom row: the norm of L_r - L_p. During the passage past the singularity
  // (first second) SDA's stays below SR's; later both sit at the gimbal-rate lag.
  double max_sr = 0.0, max_sda = 0.0, worst_plane = 0.0;
  for (std::size_t i = 0; i < sda.rows.size() && sda.rows[i].state.t_s <= 1.0 + 1e-9; ++i) {
    const double e_sda = error(sda.rows[i]).norm(), e_sr = error(sr.rows[i]).norm();
    max_sr = std::max(max_sr, e_sr);
    max_sda = std::max(max_sda, e_sda);
    EXPECT_LE(e_sda, e_sr + 1e-12) << "t = " << sda.rows[i].state.t_s;
    // P2 Fig. 3, middle row: "the SDA law produces zero error in the plane orthogonal to
    // the singular direction"; early, while the gimbals are near the singular state.
    if (i > 0 && sda.rows[i].state.t_s <= 0.1 + 1e-9) {
      ASSERT_GT(inplane(sr.rows[i]), 1e-3) << "t = " << sr.rows[i].state.t_s;
      worst_plane = std::max(worst_plane, inplane(sda.rows[i]) / inplane(sr.rows[i]));
    }
  }
  std::cout << "P2 example 1 (scenario): max |L_r - L_p| over 1 s: SR " << max_sr << " N m, SDA " << max_sda
            << " N m; worst in-plane SDA/SR over 0.1 s " << worst_plane << "\n";
  EXPECT_GT(max_sr, 0.01);  // SR's distortion is real (P2 eq. 76)
  EXPECT_LT(worst_plane, 0.01);
}

TEST(P2Example2Scenario, Eq87GivesASmootherProducedTorqueThanEq61AndTheSameAttitudeAt50s) {
  auto s = load("p2_example2.yaml");  // case 2: eq. 87, alpha_0 = 0.1
  ASSERT_EQ(s.controller.avoidance.rule, Avoidance::kSigma);
  const Eigen::Vector4d qf = s.controller.targets.back().q_des;
  const Record c2 = hil::runner::run_in_process(s);
  s.controller.avoidance.rule = Avoidance::kDeterminant;  // case 1: eq. 61
  const Record c1 = hil::runner::run_in_process(s);
  s.controller.avoidance.rule = Avoidance::kSigma;  // case 3: eq. 87, alpha_0 = 0.5
  s.controller.avoidance.lambda0 = 0.5;
  const Record c3 = hil::runner::run_in_process(s);
  const double tv1 = total_variation(c1), tv2 = total_variation(c2), tv3 = total_variation(c3);
  const double a1 = final_angle_deg(c1, qf), a2 = final_angle_deg(c2, qf), a3 = final_angle_deg(c3, qf);
  std::cout << "P2 example 2 (scenario): total variation of L_p, case 1 (eq. 61) " << tv1 << ", case 2 (eq. 87) "
            << tv2 << ", case 3 (eq. 87, alpha_0 0.5) " << tv3 << " N m; attitude error at 50 s " << a1 << ", "
            << a2 << ", " << a3 << " deg (120 deg at the start)\n";
  EXPECT_LT(tv2, tv1);  // P2 Fig. 4: "Note the improvement in smoothness"
  EXPECT_LT(tv3, tv1);
  // "nearly identical at the 50-s point", and well on the way from 120 deg.
  EXPECT_LT(std::abs(a1 - a2), 1.0);
  EXPECT_LT(std::max({a1, a2, a3}), 30.0);
  // The start is singular (sigma_min 0) and the law leaves it without NaN.
  EXPECT_LT(c2.rows.front().status.sigma_min, 1e-9);
  for (const Record* r : {&c1, &c2, &c3})
    for (const auto& row : r->rows) ASSERT_TRUE(row.state.q_BN.allFinite() && row.status.torque_produced_B.allFinite());
}

TEST(P2Scenarios, TorqueDrivenGimbalsFollowWhatRateServosWouldDo) {
  // The shipped scenarios send eq. 57's torques to the torque-driven full-order model.
  // The same runs with rate servos (eq. 56's rates, the kinematically driven model) must
  // follow the same path: eq. 57 realises the accelerations the loop asked for. The torque
  // is held over each step where the servo's rate jumps, so the two differ by a first-order
  // hold error: halving the step halves the difference.
  const auto difference = [](hil::runner::Scenario s, double dt, double* final_deg) {
    s.run.dt_s = s.plant.dt_s = s.controller.dt_s = dt;
    const Record tq = hil::runner::run_in_process(s);
    s.plant.gimbal_input = hil::plant::GimbalInput::kRate;
    s.controller.gimbal_command = hil::controller::GimbalCommand::kRate;
    s.gateway.gimbal_mode = hil::gateway::GimbalMode::kRate;
    const Record rt = hil::runner::run_in_process(s);
    EXPECT_EQ(tq.rows.size(), rt.rows.size());
    double dq = 0.0, dd = 0.0;
    for (std::size_t i = 0; i < tq.rows.size() && i < rt.rows.size(); ++i) {
      const Eigen::Vector4d a = tq.rows[i].state.q_BN, b = rt.rows[i].state.q_BN;
      dq = std::max(dq, 2.0 * std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / M_PI);
      dd = std::max(dd, (tq.rows[i].state.gimbal_angle - rt.rows[i].state.gimbal_angle).cwiseAbs().maxCoeff() * 180.0 / M_PI);
      EXPECT_EQ(tq.rows[i].status.gimbal_torque_cmd.size(), 4) << "t = " << tq.rows[i].state.t_s;
    }
    *final_deg = (tq.rows.back().state.gimbal_angle - rt.rows.back().state.gimbal_angle).cwiseAbs().maxCoeff() * 180.0 / M_PI;
    std::cout << s.run.name << " at dt " << dt << " s: torque- vs rate-driven gimbals, worst attitude difference " << dq
              << " deg, worst gimbal difference " << dd << " deg, final " << *final_deg << " deg\n";
    return dd;
  };
  for (const char* name : {"p2_example1.yaml", "p2_example2.yaml"}) {
    const auto s = load(name);
    ASSERT_EQ(s.plant.gimbal_input, hil::plant::GimbalInput::kTorque) << name;
    double f1 = 0, f2 = 0;
    const double d1 = difference(s, s.run.dt_s, &f1), d2 = difference(s, s.run.dt_s / 2, &f2);
    EXPECT_GT(d1 / d2, 1.6) << name;  // first order: ~2
    EXPECT_LT(d1 / d2, 2.6) << name;
    EXPECT_LT(f1, 0.1) << name;  // and where the manoeuvre ends
  }
}
