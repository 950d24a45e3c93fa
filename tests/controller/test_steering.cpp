// Steering-law library: J u = b away from singularities for every law (P1 eq. 43, 53, 24-26;
// P2 eq. 60, 71), P2 eq. 65-66 = eq. 60, P2 eq. 80, avoidance parameters, no NaN at singularities.
#include "hil/controller/controller.hpp"
#include "hil/controller/gcmg_controller.hpp"
#include "hil/controller/steering.hpp"
#include "hil/controller/vscmg_controller.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

using hil::att::kDeg;
using namespace hil::controller;

namespace {

Eigen::VectorXd deg4(double a, double b, double c, double d) {
  return (Eigen::VectorXd(4) << a, b, c, d).finished() * kDeg;
}

const hil::core::GcmgCluster& cluster() {
  static const hil::core::GcmgCluster c{hil::core::ClusterParams{}};
  return c;
}

// Configurations away from singularities (sigma_min > 0.2 N m s checked below), gimbal-only and full R.
std::vector<Eigen::MatrixXd> regular_jacobians() {
  std::vector<Eigen::MatrixXd> out;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-3.0, 3.0);
  while (out.size() < 40) {
    const Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(4, [&] { return ang(rng); });
    const double th = ang(rng);
    const Eigen::Vector3d w(0.05 * ang(rng), 0.05 * ang(rng), 0.05 * ang(rng));
    const Eigen::MatrixXd R = cluster().full_jacobian(d, th, w);
    SteeringStatus st;
    moore_penrose_inverse(R.leftCols(4), &st);
    if (st.sigma_min < 0.2) continue;
    out.push_back(R.leftCols(4));
    out.push_back(R);
  }
  return out;
}

AvoidanceParams avoidance(Avoidance rule, double lambda0 = 0.1) {
  AvoidanceParams p;
  p.lambda0 = lambda0;
  p.rule = rule;
  p.h_ref = cluster().h_f();
  p.n_ref = 4;
  return p;
}

}  // namespace

TEST(Steering, EveryLawProducesTheRequestedTorqueAwayFromSingularities) {
  const Eigen::Vector3d b(0.3, -0.7, 0.45);
  for (const auto& J : regular_jacobians()) {
    const Eigen::Index n = J.cols();
    SteeringStatus st;
    EXPECT_LT((J * moore_penrose(J, b, &st) - b).norm(), 1e-9);
    EXPECT_FALSE(st.damped_inverse);
    const Eigen::VectorXd gamma = Eigen::VectorXd::Ones(n), e = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
    const Eigen::VectorXd u_nm = moore_penrose_null_motion(J, b, 0.7, gamma, e, &st);
    EXPECT_LT((J * u_nm - b).norm(), 1e-9);
    EXPECT_GT((u_nm - moore_penrose(J, b)).norm(), 1e-3);  // the null motion did move something
    const Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(n, 0.5, 20.0);
    const Eigen::MatrixXd Jw = weighted_inverse(J, w, &st);
    const Eigen::VectorXd u_w = Jw * b + null_motion(J, Jw, 1.0, gamma, e);
    EXPECT_LT((J * u_w - b).norm(), 1e-9);
    // SR and SDA reproduce the torque exactly only with alpha = 0 (P2 eq. 76-77).
    for (Avoidance r : {Avoidance::kDeterminant, Avoidance::kSigma}) {
      EXPECT_LT((J * singularity_robust(J, b, avoidance(r, 0.0), &st) - b).norm(), 1e-9);
      EXPECT_LT((J * singular_direction_avoidance(J, b, avoidance(r, 0.0), &st) - b).norm(), 1e-9);
    }
  }
}

TEST(Steering, SrInSvdFormIsP2Eq60) {
  const Eigen::Vector3d b(0.1, 0.2, -0.4);
  for (const auto& J : regular_jacobians()) {
    const AvoidanceParams p = avoidance(Avoidance::kDeterminant, 0.3);
    SteeringStatus st;
    const Eigen::VectorXd u = singularity_robust(J, b, p, &st);
    const double det = (J * J.transpose()).determinant();
    const double alpha = 0.3 * std::exp(-det);  // P2 eq. 61
    EXPECT_NEAR(st.damping, alpha, 1e-12);
    const Eigen::VectorXd u60 =
        J.transpose() * (J * J.transpose() + alpha * Eigen::Matrix3d::Identity()).ldlt().solve(b);
    EXPECT_LT((u - u60).norm(), 1e-10);
  }
}

TEST(Steering, SdaErrorNeverExceedsSrsP2Eq80) {
  // Near and at the P1 eq. 77 singularity and at random regular points.
  std::vector<Eigen::MatrixXd> js = regular_jacobians();
  for (double eps : {0.0, 1e-4, 1e-2, 0.1, 0.3})
    js.push_back(cluster().jacobian(deg4(-90 + 10 * eps, eps, 90 - eps, 2 * eps)));
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  for (const auto& J : js)
    for (int k = 0; k < 10; ++k) {
      const Eigen::Vector3d b(nd(rng), nd(rng), nd(rng));
      for (Avoidance r : {Avoidance::kDeterminant, Avoidance::kSigma}) {
        const auto p = avoidance(r, 0.5);
        const double e_sr = (b - J * singularity_robust(J, b, p)).norm();
        const double e_sda = (b - J * singular_direction_avoidance(J, b, p)).norm();
        EXPECT_LE(e_sda, e_sr * (1 + 1e-12) + 1e-15);
      }
    }
}

TEST(Steering, SdaLeavesTheNonSingularPlaneExactP2Eq77) {
  const Eigen::MatrixXd J = cluster().jacobian(deg4(-90, 0, 90, 0));  // singular along x
  const Eigen::Vector3d b(0.0, -0.5, 0.5);                             // orthogonal to it
  SteeringStatus st;
  const Eigen::VectorXd u = singular_direction_avoidance(J, b, avoidance(Avoidance::kSigma, 0.5), &st);
  EXPECT_LT((J * u - b).norm(), 1e-12);
  EXPECT_LT(std::abs(st.singular_direction.x()) - 1.0, 1e-12);
  EXPECT_NEAR(std::abs(st.singular_direction.x()), 1.0, 1e-12);
  const Eigen::VectorXd u_sr = singularity_robust(J, b, avoidance(Avoidance::kSigma, 0.5));
  EXPECT_GT((J * u_sr - b).norm(), 1e-2);  // SR distorts all directions (P2 eq. 76)
}

TEST(Steering, AvoidanceParameters) {
  AvoidanceParams p = avoidance(Avoidance::kSigma, 0.1);
  p.k_sigma = 10;
  // sigma33 in [0, 1]: 1 when S11 = S22 = S33 = sqrt(N/3) h (P2 eq. 84-86).
  EXPECT_DOUBLE_EQ(sigma33(0.0, p), 0.0);
  EXPECT_NEAR(sigma33(std::sqrt(4.0 / 3.0) * p.h_ref, p), 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(sigma33(10.0, p), 1.0);
  EXPECT_NEAR(avoidance_alpha(123.0, 0.0, p), 0.1, 1e-15);  // eq. 87 ignores det
  EXPECT_NEAR(avoidance_alpha(0.0, std::sqrt(4.0 / 3.0) * p.h_ref, p), 0.1 * std::exp(-10.0), 1e-15);
  p.rule = Avoidance::kDeterminant;
  p.mu = 2.0;
  EXPECT_NEAR(avoidance_alpha(0.5, 99.0, p), 0.1 * std::exp(-1.0), 1e-15);  // eq. 61 ignores S33
  // Size independence of eq. 87: scaling J by 10 (h by 10) scales the rates by 1/10.
  AvoidanceParams q = avoidance(Avoidance::kSigma, 0.5);
  const Eigen::MatrixXd J = cluster().jacobian(deg4(-80, 5, 85, -3));
  AvoidanceParams q10 = q;
  q10.h_ref *= 10;
  q10.lambda0 *= 100;  // alpha_0 carries (N m s)^2
  const Eigen::Vector3d b(0.2, 0.1, 0.3);
  EXPECT_LT((singular_direction_avoidance(10 * J, b, q10) * 10 - singular_direction_avoidance(J, b, q)).norm(), 1e-12);
}

TEST(Steering, StatusAtAnExactSingularityHasNoNan) {
  const std::vector<Eigen::MatrixXd> js = {
      cluster().jacobian(deg4(-90, 0, 90, 0)),                   // rank 2
      cluster().full_jacobian(deg4(-90, 0, 90, 0), 0.0, Eigen::Vector3d::Zero()),
      (Eigen::MatrixXd(3, 4) << 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0).finished(),  // rank 1
      Eigen::MatrixXd::Zero(3, 4)};                             // rank 0
  const Eigen::Vector3d b(1.0, -0.5, 0.5);
  for (const auto& J : js) {
    const Eigen::Index n = J.cols();
    std::vector<std::pair<Eigen::VectorXd, SteeringStatus>> out;
    SteeringStatus st;
    out.emplace_back(moore_penrose(J, b, &st), st);
    EXPECT_TRUE(st.damped_inverse);
    out.emplace_back(moore_penrose_null_motion(J, b, 1.0, Eigen::VectorXd::Ones(n), Eigen::VectorXd::Ones(n), &st), st);
    const Eigen::MatrixXd Jw = weighted_inverse(J, Eigen::VectorXd::Ones(n), &st);
    out.emplace_back(Jw * b, st);
    for (Avoidance r : {Avoidance::kDeterminant, Avoidance::kSigma}) {
      out.emplace_back(singularity_robust(J, b, avoidance(r), &st), st);
      out.emplace_back(singular_direction_avoidance(J, b, avoidance(r), &st), st);
      EXPECT_GT(st.damping, 0.0);
    }
    for (const auto& [u, s] : out) {
      EXPECT_TRUE(u.allFinite());
      EXPECT_EQ(u.size(), n);
      EXPECT_FALSE(s.invalid);
      EXPECT_TRUE(std::isfinite(s.manipulability) && std::isfinite(s.sigma_min) && std::isfinite(s.sigma_max) &&
                  std::isfinite(s.damping) && s.singular_direction.allFinite());
      EXPECT_LT(s.sigma_min, 1e-12);
      EXPECT_NEAR(s.singular_direction.norm(), 1.0, 1e-12);
    }
  }
  // Non-finite input: zeros and invalid, no throw.
  Eigen::MatrixXd bad = js[0];
  bad(1, 1) = std::nan("");
  SteeringStatus st;
  EXPECT_EQ(moore_penrose(bad, b, &st), Eigen::VectorXd::Zero(4));
  EXPECT_TRUE(st.invalid);
  EXPECT_EQ(singular_direction_avoidance(js[0], Eigen::Vector3d(1, NAN, 0), avoidance(Avoidance::kSigma), &st),
            Eigen::VectorXd::Zero(4));
  EXPECT_TRUE(st.invalid);
}

TEST(Steering, SaturationAndStepperLimits) {
  Eigen::VectorXd r = (Eigen::VectorXd(4) << 2.0, -4.0, 1.0, 0.5).finished();
  EXPECT_TRUE(saturate_common(r, 1.0));  // P1 eq. 87
  EXPECT_EQ(r, (Eigen::VectorXd(4) << 0.5, -1.0, 0.25, 0.125).finished());
  EXPECT_FALSE(saturate_common(r, 1.0));
  auto s = limit_stepper(3.0, 0.0, 0.01, 1.0, -1.0, 1.0);
  EXPECT_DOUBLE_EQ(s.rate, 1.0);
  EXPECT_TRUE(s.rate_saturated);
  s = limit_stepper(0.5, 0.999, 0.01, 1.0, -1.0, 1.0);
  EXPECT_TRUE(s.angle_limited);
  EXPECT_NEAR(0.999 + s.rate * 0.01, 1.0, 1e-15);
  s = limit_stepper(-0.5, -1.0, 0.01, 1.0, -1.0, 1.0);
  EXPECT_DOUBLE_EQ(s.rate, 0.0);
  EXPECT_TRUE(s.angle_limited);
}

namespace {

hil::PlantStateData moving_state() {
  hil::PlantStateData s;
  s.step = 5;
  s.t_s = 0.05;
  s.q_BN = hil::att::from_axis_angle(Eigen::Vector3d(1, 0.2, -0.1), -3 * kDeg);
  s.omega_B = Eigen::Vector3d(0.02, -0.01, 0.015);
  s.gimbal_angle = deg4(20, -35, 50, 10);
  s.stepper_angle = 0.3;
  s.wheel_speed = Eigen::VectorXd::Constant(4, 1040.0);
  return s;
}

ControllerParams wide(Steering law) {
  ControllerParams p;
  p.steering = law;
  p.gimbal_rate_max = p.stepper_rate_max = 1e3;
  p.stepper_angle_min = -100;
  p.stepper_angle_max = 100;
  p.avoidance.lambda0 = 0.0;  // exact torque
  hil::AttitudeTargetData t;
  t.q_des = quat_from_euler321(Eigen::Vector3d(-5, 2, 1) * kDeg);
  p.targets = {t};
  return p;
}

}  // namespace

TEST(Steering, ControllersOfEveryLawSolveRUEqualsB) {
  const auto s = moving_state();
  for (Steering law : {Steering::kMoorePenrose, Steering::kGcmgNullMotion, Steering::kSingularityRobust,
                       Steering::kSda}) {
    auto ctrl = make_controller(wide(law));
    ASSERT_NE(dynamic_cast<GcmgController*>(ctrl.get()), nullptr);
    hil::ControllerStatusData st;
    const auto cmd = ctrl->compute(s, &st);
    const auto& c = dynamic_cast<GcmgController&>(*ctrl);
    const Eigen::MatrixXd R = c.cluster().full_jacobian(s.gimbal_angle, s.stepper_angle, s.omega_B);
    Eigen::VectorXd u(5);
    u << cmd.gimbal_rate_cmd, cmd.stepper_rate_cmd;
    // First call: theta_z_ddot history is zero.
    const Eigen::Vector3d b = st.torque_cmd_B - s.omega_B.cross(c.cluster().momentum_B(s.gimbal_angle, s.stepper_angle));
    EXPECT_LT((R * u - b).norm(), 1e-9) << steering_name(law);
    EXPECT_GT(st.sigma_min, 0.2);
  }
  // VSCMG weighted pseudo-inverse with null motion (P1 eq. 24-26): R p_dot = b.
  ControllerParams p = wide(Steering::kVscmgWeighted);
  p.vscmg.g_cmg = 1.0;
  auto ctrl = make_controller(p);
  auto* v = dynamic_cast<VscmgController*>(ctrl.get());
  ASSERT_NE(v, nullptr);
  hil::ControllerStatusData st;
  const auto cmd = ctrl->compute(s, &st);
  const Eigen::Matrix3d Rz = hil::core::Rz(s.stepper_angle);
  Eigen::MatrixXd R(3, 8);
  R << Rz * vscmg_c0(v->cluster(), s.gimbal_angle),
      Rz * vscmg_c1(v->cluster(), s.gimbal_angle, s.wheel_speed, Rz.transpose() * s.omega_B);
  Eigen::VectorXd pdot(8);
  pdot << (cmd.wheel_speed_cmd - s.wheel_speed) / p.dt_s, cmd.gimbal_rate_cmd;
  const Eigen::Vector3d h = Rz * v->cluster().spin_axes(s.gimbal_angle) * (p.cluster.wheel_inertia * s.wheel_speed);
  EXPECT_LT((R * pdot - (st.torque_cmd_B - s.omega_B.cross(h))).norm(), 1e-9);
  // The null motion pulls the wheels towards Omega_des = 1047.2 rad/s (P1 eq. 26-28).
  EXPECT_GT((cmd.wheel_speed_cmd - s.wheel_speed).sum(), 0.0);
  EXPECT_NEAR(st.manipulability_A, hil::core::manipulability(R.rightCols(4)), 1e-12);
}

TEST(Steering, VscmgControllerAtTheSingularityAndWithBadState) {
  ControllerParams p = wide(Steering::kVscmgWeighted);
  VscmgController c(p);
  hil::PlantStateData s = moving_state();
  s.gimbal_angle = deg4(-90, 0, 90, 0);
  s.stepper_angle = 0;
  s.omega_B.setZero();
  hil::ControllerStatusData st;
  auto cmd = c.compute(s, &st);
  EXPECT_TRUE(cmd.gimbal_rate_cmd.allFinite() && cmd.wheel_speed_cmd.allFinite());
  EXPECT_NEAR(st.manipulability_A, 0.0, 1e-9);  // C1 is singular; the wheels (C0) are not
  EXPECT_GT(st.sigma_min, 0.0);
  s.wheel_speed = Eigen::VectorXd::Zero(2);
  cmd = c.compute(s, &st);
  EXPECT_TRUE(st.invalid_state);
  EXPECT_EQ(cmd.gimbal_rate_cmd, Eigen::VectorXd::Zero(4));
}

TEST(Steering, FactoryRefusesMismatchedControllers) {
  EXPECT_THROW(GcmgController{wide(Steering::kVscmgWeighted)}, std::invalid_argument);
  EXPECT_THROW(VscmgController{wide(Steering::kSda)}, std::invalid_argument);
  ControllerParams p = wide(Steering::kVscmgWeighted);
  p.vscmg.w_cmg = -1;
  try {
    make_controller(p);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected number in [1e-12, 1e+15], got -1 (controller.vscmg.w_cmg)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Steering, YamlKeysOfTheLaws) {
  const auto doc = hil::config::Document::parse(
      "run: {dt_s: 0.01, duration_s: 1}\ncluster: {type: gcmg}\n"
      "controller:\n  steering: sda\n"
      "  avoidance: {lambda0: 0.5, mu: 2.0, rule: eq87, k_sigma: 12}\n"
      "  vscmg: {zeta: 1.0e-3, w_rw0: 5.0e5, w_cmg: 11, rho: 2, g_rw: 0, g_cmg: 1,\n"
      "          omega_des_rad_s: [1000, 1001, 1002, 1003], compensate_omega_x_h: false}\n");
  const auto p = loadControllerParams(doc.root(), hil::loadRunConfig(doc.root()));
  EXPECT_NO_THROW(doc.finish());
  EXPECT_EQ(p.steering, Steering::kSda);
  EXPECT_DOUBLE_EQ(p.avoidance.lambda0, 0.5);
  EXPECT_DOUBLE_EQ(p.avoidance.mu, 2.0);
  EXPECT_EQ(p.avoidance.rule, Avoidance::kSigma);
  EXPECT_DOUBLE_EQ(p.avoidance.k_sigma, 12);
  EXPECT_NEAR(p.avoidance.h_ref, 9.5e-4 * 1047.2, 1e-12);
  EXPECT_EQ(p.avoidance.n_ref, 4);
  EXPECT_DOUBLE_EQ(p.vscmg.zeta, 1e-3);
  EXPECT_DOUBLE_EQ(p.vscmg.w_rw0, 5e5);
  EXPECT_DOUBLE_EQ(p.vscmg.w_cmg, 11);
  EXPECT_DOUBLE_EQ(p.vscmg.rho, 2);
  EXPECT_DOUBLE_EQ(p.vscmg.g_rw, 0);
  EXPECT_DOUBLE_EQ(p.vscmg.g_cmg, 1);
  EXPECT_EQ(p.vscmg.omega_des, (Eigen::VectorXd(4) << 1000, 1001, 1002, 1003).finished());
  EXPECT_FALSE(p.vscmg.compensate_omega_x_h);
  EXPECT_TRUE(ControllerParams{}.vscmg.compensate_omega_x_h);
  for (const char* law : {"moore_penrose", "gcmg_null_motion", "vscmg_weighted", "singularity_robust", "sda"}) {
    const auto d = hil::config::Document::parse(std::string("cluster: {type: gcmg}\ncontroller: {steering: ") + law + "}\n");
    EXPECT_STREQ(steering_name(loadControllerParams(d.root(), hil::RunConfig{}).steering), law);
  }
  const auto bad = hil::config::Document::parse(
      "cluster: {type: gcmg}\ncontroller:\n  avoidance: {rule: eq62, lambda0: -1}\n  vscmg: {omega_des_rad_s: [1, 2]}\n");
  loadControllerParams(bad.root(), hil::RunConfig{});
  std::set<std::string> keys;
  for (const auto& i : bad.issues()) keys.insert(i.key);
  EXPECT_TRUE(keys.count("controller.avoidance.rule"));
  EXPECT_TRUE(keys.count("controller.avoidance.lambda0"));
  EXPECT_TRUE(keys.count("controller.vscmg.omega_des_rad_s"));
}

TEST(Steering, WithoutAStepperTheGimbalsAloneProduceTheTorque) {
  const auto s = moving_state();
  for (Steering law : {Steering::kMoorePenrose, Steering::kGcmgNullMotion, Steering::kSda}) {
    ControllerParams p = wide(law);
    p.cluster.type = hil::core::ClusterType::kSgcmg;
    p.gamma = Eigen::VectorXd::Ones(5);
    p.gimbal_target = deg4(10, 10, 10, 10);
    GcmgController c(p);
    hil::ControllerStatusData st;
    const auto cmd = c.compute(s, &st);
    EXPECT_EQ(cmd.stepper_rate_cmd, 0.0);
    const Eigen::MatrixXd A = c.cluster().jacobian_B(s.gimbal_angle, s.stepper_angle);
    const Eigen::Vector3d b = st.torque_cmd_B - s.omega_B.cross(c.cluster().momentum_B(s.gimbal_angle, s.stepper_angle));
    EXPECT_LT((A * cmd.gimbal_rate_cmd - b).norm(), 1e-9) << steering_name(law);
    EXPECT_NEAR(st.manipulability_R, st.manipulability_A, 1e-15);
  }
}
