// P1 GCMG reproduction (Papakonstantinou et al. 2021, section 5, Figures 7 and 8) with an
// ideal actuator, in process: -90 deg roll at t = 2 s, dt = 0.01 s, 20 s, J_s = 9.5e-4.
#include "ideal_loop.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

using hil::att::kDeg;
using hil::physics_test::Sample;

namespace {

constexpr double kRad = 1.0 / kDeg;

struct Figures {
  double max_wx_deg_s = 0, max_wy_deg_s = 0;
  double roll_err_20_deg = 0;        // roll - (-90) at 20 s
  double worst_roll_err_after_18 = 0;  // |roll error| over [18.1, 20] s
  double pitch_min_deg = 0, yaw_max_deg = 0;
  Eigen::VectorXd gimbal_final_deg;
  double mR_min = 1e9, t_mR_min = 0, mA_min = 1e9, t_mA_min = 0, mA_final = 0;
  double stepper_sat_first = -1, stepper_sat_last = -1, gimbal_sat_last = -1;
  double theta_final_deg = 0;
  double momentum_drift = 0;  // relative, inertial frame
};

Figures figures(const std::vector<Sample>& tr, const Eigen::Matrix3d& J) {
  Figures f;
  const auto H = [&](const hil::PlantStateData& s) {
    return Eigen::Vector3d(hil::att::body_to_inertial(s.q_BN) * (J * s.omega_B + s.h_cluster_B));
  };
  const Eigen::Vector3d H0 = H(tr.front().state);
  for (const auto& x : tr) {
    const auto& s = x.state;
    const Eigen::Vector3d e = hil::att::euler321(s.q_BN) * kRad;
    f.max_wx_deg_s = std::max(f.max_wx_deg_s, std::abs(s.omega_B.x()) * kRad);
    f.max_wy_deg_s = std::max(f.max_wy_deg_s, std::abs(s.omega_B.y()) * kRad);
    f.pitch_min_deg = std::min(f.pitch_min_deg, e[1]);
    f.yaw_max_deg = std::max(f.yaw_max_deg, e[2]);
    if (s.t_s > 18.1 - 1e-9) f.worst_roll_err_after_18 = std::max(f.worst_roll_err_after_18, std::abs(e[0] + 90));
    if (s.t_s > 2.0 - 1e-9) {
      if (x.status.manipulability_R < f.mR_min) f.mR_min = x.status.manipulability_R, f.t_mR_min = s.t_s;
      if (x.status.manipulability_A < f.mA_min) f.mA_min = x.status.manipulability_A, f.t_mA_min = s.t_s;
    }
    if (x.status.stepper_rate_saturated) {
      if (f.stepper_sat_first < 0) f.stepper_sat_first = s.t_s;
      f.stepper_sat_last = s.t_s;
    }
    if (x.status.gimbal_rate_saturated) f.gimbal_sat_last = s.t_s;
    f.momentum_drift = std::max(f.momentum_drift, (H(s) - H0).norm() / H0.norm());
  }
  const auto& last = tr.back();
  f.roll_err_20_deg = hil::att::euler321(last.state.q_BN)[0] * kRad + 90;
  f.gimbal_final_deg = last.state.gimbal_angle * kRad;
  f.mA_final = last.status.manipulability_A;
  f.theta_final_deg = last.state.stepper_angle * kRad;
  return f;
}

void print(const char* name, const Figures& f) {
  std::cout << name << ": max|wx| " << f.max_wx_deg_s << " deg/s, max|wy| " << f.max_wy_deg_s
            << " deg/s, roll error at 20 s " << f.roll_err_20_deg << " deg, pitch min " << f.pitch_min_deg
            << " deg, yaw max " << f.yaw_max_deg << " deg\n  gimbals at 20 s ["
            << f.gimbal_final_deg.transpose() << "] deg, min m_R " << f.mR_min << " at " << f.t_mR_min
            << " s, min m_A " << f.mA_min << " at " << f.t_mA_min << " s, m_A(20 s) " << f.mA_final
            << "\n  stepper rate saturated " << f.stepper_sat_first << ".." << f.stepper_sat_last
            << " s, gimbal rates scaled until " << f.gimbal_sat_last << " s, theta_z(20 s) "
            << f.theta_final_deg << " deg, momentum drift " << f.momentum_drift << "\n";
}

std::vector<Sample> run_p1(hil::plant::Integrator integ) {
  auto pp = hil::physics_test::p1_plant_params();
  pp.integrator = integ;
  return hil::physics_test::run_ideal(pp, hil::physics_test::p1_controller_params(), 2000);
}

const Eigen::Vector4d kGimbalsP1(2.3, 4.9, 128.5, -54.0);  // P1 Figure 7e, deg

}  // namespace

TEST(P1Gcmg, Rk4ReproducesFigures7And8) {
  const auto tr = run_p1(hil::plant::Integrator::kRk4);
  ASSERT_EQ(tr.size(), 2001u);
  const Figures f = figures(tr, Eigen::Matrix3d::Identity());
  print("rk4", f);
  EXPECT_NEAR(f.max_wx_deg_s, 18.7, 0.2);          // Figure 7c
  EXPECT_NEAR(f.max_wy_deg_s, 4.4, 0.1);           // Figure 7c, -y
  EXPECT_NEAR(f.roll_err_20_deg, 0.55, 0.05);      // Figure 7a
  EXPECT_LT(f.worst_roll_err_after_18, 1.0);       // steady from ~18 s
  EXPECT_NEAR(f.pitch_min_deg, -1.0, 0.1);         // Figure 7b
  EXPECT_NEAR(f.yaw_max_deg, 0.53, 0.03);          // Figure 7b
  EXPECT_LT((f.gimbal_final_deg - Eigen::VectorXd(kGimbalsP1)).cwiseAbs().maxCoeff(), 0.6);  // Figure 7e
  EXPECT_NEAR(f.gimbal_sat_last, 2.37, 0.03);      // Figure 7f: gimbal 3 saturated 2 - 2.37 s
  EXPECT_NEAR(f.mR_min, 0.466, 0.005);             // Figure 7h
  EXPECT_NEAR(f.t_mR_min, 2.15, 0.02);
  EXPECT_NEAR(f.mA_min, 0.166, 0.005);
  EXPECT_NEAR(f.t_mA_min, 2.4, 0.03);
  EXPECT_NEAR(f.mA_final, 1.22, 0.005);
  EXPECT_NEAR(f.stepper_sat_first, 2.0, 1e-9);     // Figure 8b: saturated 2 - 2.5 s
  EXPECT_NEAR(f.stepper_sat_last, 2.5, 0.03);
  EXPECT_NEAR(f.theta_final_deg, -90.0, 0.1);      // Figure 8a
  EXPECT_LT(f.momentum_drift, 1e-10);              // RK4 with the stepper impulses
  // Before t = 2 s nothing moves (docs/design.md#erratum-error-quaternion: all commands zero before the target).
  EXPECT_EQ(tr[199].state.omega_B, Eigen::Vector3d::Zero());
  EXPECT_EQ(tr[199].command.gimbal_rate_cmd.norm(), 0.0);
}

TEST(P1Gcmg, EulerExpIsThePaperSchemeAndAgrees) {
  const Figures f = figures(run_p1(hil::plant::Integrator::kEulerExp), Eigen::Matrix3d::Identity());
  const Figures r = figures(run_p1(hil::plant::Integrator::kRk4), Eigen::Matrix3d::Identity());
  print("euler_exp", f);
  // The spine's tolerances.
  EXPECT_NEAR(f.max_wx_deg_s, 18.7, 0.3);
  EXPECT_LT(f.worst_roll_err_after_18, 1.0);
  EXPECT_NEAR(f.roll_err_20_deg, 0.55, 0.05);
  EXPECT_LT((f.gimbal_final_deg - Eigen::VectorXd(kGimbalsP1)).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_NEAR(f.theta_final_deg, -90.0, 0.2);
  EXPECT_NEAR(f.mR_min, 0.466, 0.005);
  EXPECT_NEAR(f.t_mR_min, 2.15, 0.02);
  // docs/design.md#erratum-integration: both schemes agree within about 0.25 deg; Euler does not conserve momentum.
  EXPECT_LT((f.gimbal_final_deg - r.gimbal_final_deg).cwiseAbs().maxCoeff(), 0.3);
  EXPECT_GT(f.momentum_drift, 1e3 * r.momentum_drift);
}

TEST(P1Gcmg, ScenarioFileIsTheSameRun) {
  const auto doc = hil::config::Document::load(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  const auto pp = hil::plant::loadPlantParams(doc.root());
  const auto cp = hil::controller::loadControllerParams(doc.root());
  doc.ignore_sections({"dds", "gateway", "expect"});
  const auto run = doc.root().child("run");
  for (const char* k : {"name", "clock", "step_timeout_s", "start_timeout_s"}) run.ignore(k);
  for (const auto& i : doc.issues()) ADD_FAILURE() << i.str();
  const auto a = hil::physics_test::run_ideal(pp, cp, 400);
  const auto b = hil::physics_test::run_ideal(hil::physics_test::p1_plant_params(),
                                              hil::physics_test::p1_controller_params(), 400);
  EXPECT_LT((a.back().state.q_BN - b.back().state.q_BN).norm(), 1e-14);
  EXPECT_LT((a.back().state.gimbal_angle - b.back().state.gimbal_angle).norm(), 1e-12);
}

TEST(P1Gcmg, MoorePenroseWithoutStepperNullMotionStaysNearTheSingularity) {
  // P1's point: without the stepper's null motion the cluster does not leave the
  // elliptic singularity region as fast (m_R stays lower over 2.16 - 3 s).
  auto cp = hil::physics_test::p1_controller_params();
  cp.steering = hil::controller::Steering::kMoorePenrose;
  const auto mp = hil::physics_test::run_ideal(hil::physics_test::p1_plant_params(), cp, 300);
  const auto nm = hil::physics_test::run_ideal(hil::physics_test::p1_plant_params(),
                                               hil::physics_test::p1_controller_params(), 300);
  double mp_min = 1e9, nm_min = 1e9;
  for (int k = 216; k <= 300; ++k) {
    mp_min = std::min(mp_min, mp[k].status.manipulability_R);
    nm_min = std::min(nm_min, nm[k].status.manipulability_R);
  }
  EXPECT_GT(nm_min, mp_min);
}
