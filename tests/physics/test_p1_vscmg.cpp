// P1 VSCMG case (section 5, Figures 5-6, Table 4) through the plant library: -90 deg roll
// at t = 2 s, dt = 0.01 s, 20 s, four VSCMGs in the pyramid, J_s = 9.5e-4 (erratum),
// J_t = J_g = 9.5e-5 (Table 1), ideal actuator, the controller's VSCMG steering
// (P1 eq. 23-29, Table 2; hil::controller::VscmgController).
//   paper_replication: P1's wheel bookkeeping (docs/design.md#erratum-vscmg-wheels) reproduces its figures;
//   physical:          the momentum-conserving plant completes the manoeuvre.
#include "hil/config/config.hpp"
#include "hil/controller/controller.hpp"
#include "hil/core/attitude.hpp"
#include "hil/plant/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <utility>

using hil::att::kDeg;

namespace {

constexpr double kRad = 1.0 / kDeg;

hil::plant::PlantParams p1_vscmg(hil::plant::WheelModel wheels, hil::plant::Fidelity fidelity) {
  hil::plant::PlantParams p;  // P1 Table 1 defaults: J = I, delta_ini, dt, 20 s
  p.cluster.type = hil::core::ClusterType::kVscmg;
  p.cluster.wheel_inertia = 9.5e-4;  // docs/design.md#erratum-js (Table 1 prints 9.5e-5)
  p.cluster.transverse_inertia = 9.5e-5;
  p.cluster.gimbal_inertia = 9.5e-5;
  p.vscmg_wheel_model = wheels;
  p.fidelity = fidelity;
  return p;
}

struct Figures {
  Eigen::VectorXd gimbal_final_deg;
  double m0 = 0, m_min = 1e9, t_m_min = 0, m_final = 0;
  double max_wheel_dev_pct = 0, t_max_wheel_dev = 0;
  double max_wx_deg_s = 0, roll_err_20_deg = 0, pitch_min_deg = 0, yaw_max_deg = 0;
  double momentum_drift = 0;
};

Figures run(const hil::plant::PlantParams& pp, bool compensate_omega_x_h = true) {
  const auto plant = hil::plant::make_plant(pp);
  hil::controller::ControllerParams cp;  // P1 Tables 1-2 defaults
  cp.cluster = pp.cluster;
  cp.steering = hil::controller::Steering::kVscmgWeighted;
  cp.dt_s = pp.dt_s;
  cp.vscmg.compensate_omega_x_h = compensate_omega_x_h;
  hil::AttitudeTargetData t;
  t.t_from_s = 2.0;
  t.q_des = hil::controller::quat_from_euler321(Eigen::Vector3d(-90.0 * kDeg, 0.0, 0.0));
  cp.targets = {t};
  const auto ctrl = hil::controller::make_controller(cp);
  Figures f;
  const Eigen::Vector3d H0 = plant->inertial_momentum();
  const double Om_des = pp.cluster.wheel_speed;
  for (int k = 0; k <= 2000; ++k) {
    const hil::PlantStateData s = plant->state();
    hil::ControllerStatusData st;
    const hil::ActuatorCommandData u = ctrl->compute(s, &st);
    const double m = st.manipulability_A;  // sqrt(det(C1 C1^T)), P1 eq. 25
    if (k == 0) f.m0 = m;
    if (m < f.m_min) f.m_min = m, f.t_m_min = s.t_s;
    f.m_final = m;
    const double dev = (s.wheel_speed.array() - Om_des).abs().maxCoeff() / Om_des * 100.0;
    if (dev > f.max_wheel_dev_pct) f.max_wheel_dev_pct = dev, f.t_max_wheel_dev = s.t_s;
    const Eigen::Vector3d e = hil::att::euler321(s.q_BN) * kRad;
    f.max_wx_deg_s = std::max(f.max_wx_deg_s, std::abs(s.omega_B.x()) * kRad);
    f.pitch_min_deg = std::min(f.pitch_min_deg, e[1]);
    f.yaw_max_deg = std::max(f.yaw_max_deg, e[2]);
    f.roll_err_20_deg = e[0] + 90.0;
    f.gimbal_final_deg = s.gimbal_angle * kRad;
    f.momentum_drift = std::max(f.momentum_drift, (plant->inertial_momentum() - H0).norm() / H0.norm());
    if (k == 2000) break;
    // Ideal actuator: rates and wheel speeds achieved, angles integrated exactly.
    hil::ActuatorStateData a;
    a.step = s.step;
    a.t_s = s.t_s;
    a.gimbal_rate = u.gimbal_rate_cmd;
    a.gimbal_angle = s.gimbal_angle + pp.dt_s * u.gimbal_rate_cmd;
    a.wheel_speed = u.wheel_speed_cmd;  // Omega + Omega_dot dt
    std::string why;
    EXPECT_TRUE(plant->step(a, &why)) << why;
  }
  return f;
}

void print(const char* name, const Figures& f) {
  std::cout << name << ": gimbals at 20 s [" << f.gimbal_final_deg.transpose() << "] deg, m(0) " << f.m0
            << ", min m " << f.m_min << " at " << f.t_m_min << " s, m(20 s) " << f.m_final
            << "\n  max wheel deviation " << f.max_wheel_dev_pct << " % at " << f.t_max_wheel_dev
            << " s, max|wx| " << f.max_wx_deg_s << " deg/s, roll error at 20 s " << f.roll_err_20_deg
            << " deg, pitch min " << f.pitch_min_deg << " deg, yaw max " << f.yaw_max_deg
            << " deg, momentum drift " << f.momentum_drift << "\n";
}

}  // namespace

TEST(P1Vscmg, PaperReplicationReproducesFigures5And6) {
  using hil::plant::Fidelity;
  using hil::plant::WheelModel;
  // b = T_c as P1 eq. 11/19 print it (the scenario's compensate_omega_x_h: false).
  const Figures f = run(p1_vscmg(WheelModel::kPaperReplication, Fidelity::kFullOrder), false);
  print("vscmg paper_replication", f);
  EXPECT_NEAR(f.pitch_min_deg, -0.18, 0.05);        // Figure 5b: "-0.18 deg and 0.9 deg"
  EXPECT_NEAR(f.yaw_max_deg, 0.9, 0.05);
  EXPECT_NEAR(f.gimbal_final_deg[0], -74.3, 0.3);   // Figure 5e
  EXPECT_NEAR(f.gimbal_final_deg[2], 71.1, 0.3);    // Figure 5e
  EXPECT_NEAR(f.m0, 0.446, 0.005);                  // Figure 5h, t = 0
  EXPECT_NEAR(f.m_min, 0.149, 0.005);               // Figure 5h
  EXPECT_NEAR(f.t_m_min, 2.9, 0.1);                 // "near 2.9 s"
  EXPECT_NEAR(f.m_final, 0.47, 0.005);              // Figure 5h, steady state
  EXPECT_NEAR(f.max_wheel_dev_pct, 0.31, 0.01);     // Figure 6: 0.31 % at t = 2 s
  EXPECT_NEAR(f.t_max_wheel_dev, 2.0, 0.05);
  // Not momentum-conserving, by construction (docs/design.md#erratum-vscmg-wheels).
  EXPECT_GT(f.momentum_drift, 1e-3);
  // Cancelling omega x h (the default) keeps the eigenaxis roll: no pitch/yaw error to speak of.
  const Figures c = run(p1_vscmg(WheelModel::kPaperReplication, Fidelity::kFullOrder), true);
  EXPECT_GT(c.pitch_min_deg, -0.01);
  EXPECT_LT(c.yaw_max_deg, 0.01);
}

TEST(P1Vscmg, PhysicalWheelsCompleteTheManoeuvreAndConserveMomentum) {
  using hil::plant::Fidelity;
  using hil::plant::WheelModel;
  for (const Fidelity fid : {Fidelity::kFullOrder, Fidelity::kReduced}) {
    const Figures f = run(p1_vscmg(WheelModel::kPhysical, fid));
    print(fid == Fidelity::kFullOrder ? "vscmg physical full_order" : "vscmg physical reduced", f);
    EXPECT_LT(std::abs(f.roll_err_20_deg), 1.0);
    EXPECT_LT(f.momentum_drift, 1e-10);
    // The wheels really carried momentum: far more than P1's 0.31 % (docs/design.md#erratum-vscmg-wheels).
    EXPECT_GT(f.max_wheel_dev_pct, 1.0);
  }
}

TEST(P1Vscmg, ScenarioFilesAreTheSameRuns) {
  using hil::plant::Fidelity;
  using hil::plant::WheelModel;
  for (const auto& [file, wheels] : {std::pair{"vscmg_roll90_paper.yaml", WheelModel::kPaperReplication},
                                     std::pair{"vscmg_roll90_physical.yaml", WheelModel::kPhysical}}) {
    const auto doc = hil::config::Document::load(std::string(HIL_SCENARIO_DIR) + "/" + file);
    const auto rc = hil::loadRunConfig(doc.root());  // read once, passed to every loader
    const auto pp = hil::plant::loadPlantParams(doc.root(), rc);
    const auto cp = hil::controller::loadControllerParams(doc.root(), rc);
    doc.ignore_sections({"dds", "gateway", "expect"});
    const auto run = doc.root().child("run");
    for (const char* k : {"name", "clock", "step_timeout_s", "start_timeout_s"}) run.ignore(k);
    for (const auto& i : doc.issues()) ADD_FAILURE() << file << ": " << i.str();
    const auto code = p1_vscmg(wheels, Fidelity::kFullOrder);
    EXPECT_EQ(pp.vscmg_wheel_model, wheels) << file;
    EXPECT_EQ(pp.fidelity, code.fidelity) << file;
    EXPECT_EQ(pp.cluster.type, code.cluster.type) << file;
    EXPECT_DOUBLE_EQ(pp.cluster.wheel_inertia, code.cluster.wheel_inertia) << file;
    EXPECT_DOUBLE_EQ(pp.cluster.transverse_inertia, code.cluster.transverse_inertia) << file;
    EXPECT_DOUBLE_EQ(pp.cluster.gimbal_inertia, code.cluster.gimbal_inertia) << file;
    EXPECT_LT((pp.initial.gimbal_angle - code.initial.gimbal_angle).norm(), 1e-15) << file;
    EXPECT_EQ(cp.steering, hil::controller::Steering::kVscmgWeighted) << file;
    EXPECT_EQ(cp.vscmg.compensate_omega_x_h, wheels != WheelModel::kPaperReplication) << file;
    EXPECT_EQ(pp.inertia_B, code.inertia_B) << file;
  }
}
