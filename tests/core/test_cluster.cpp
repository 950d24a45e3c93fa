// GCMG cluster geometry against P1 eq. 30, 36-39, 75, 77-81.
#include "hil/core/cluster.hpp"

#include "hil/config/config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <iostream>
#include <random>

using hil::att::kDeg;
using hil::core::ClusterParams;
using hil::core::GcmgCluster;

namespace {

Eigen::VectorXd deg4(double a, double b, double c, double d) {
  return (Eigen::VectorXd(4) << a, b, c, d).finished() * kDeg;
}

Eigen::VectorXd random_delta(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.2, 3.2);
  return (Eigen::VectorXd(4) << u(rng), u(rng), u(rng), u(rng)).finished();
}

}  // namespace

TEST(Cluster, DefaultsAreP1TableOneWithJsErratum) {
  const ClusterParams p;
  EXPECT_EQ(p.count, 4);
  EXPECT_DOUBLE_EQ(p.skew_angle, 54.73 * kDeg);
  EXPECT_DOUBLE_EQ(p.wheel_inertia, 9.5e-4);
  EXPECT_DOUBLE_EQ(p.wheel_speed, 1047.2);
  EXPECT_DOUBLE_EQ(p.stepper_inertia, 38e-4);
  EXPECT_NEAR(p.wheel_momentum(), 0.99484, 1e-5);
}

TEST(Cluster, AxesAreThePyramid) {
  const GcmgCluster c{ClusterParams{}};
  const double b = c.params().skew_angle;
  for (int i = 0; i < 4; ++i) {
    const double phi = i * 90.0 * kDeg;
    EXPECT_LT((c.gimbal_axes().col(i) -
               Eigen::Vector3d(std::sin(b) * std::cos(phi), std::sin(b) * std::sin(phi), std::cos(b)))
                  .norm(), 1e-15);
    EXPECT_LT((c.spin_axes0().col(i) - Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0)).norm(), 1e-15);
  }
  // Spin axes stay unit and orthogonal to their gimbal axes at any angle.
  std::mt19937 rng(7);
  const Eigen::Matrix3Xd s = c.spin_axes(random_delta(rng));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(s.col(i).norm(), 1.0, 1e-15);
    EXPECT_NEAR(s.col(i).dot(c.gimbal_axes().col(i)), 0.0, 1e-15);
  }
}

TEST(Cluster, MomentumIsP1Eq30TermByTerm) {
  const GcmgCluster c{ClusterParams{}};
  const double hf = c.h_f(), cb = std::cos(c.params().skew_angle), sb = std::sin(c.params().skew_angle);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd d = random_delta(rng);
    const Eigen::Vector4d s = d.array().sin(), co = d.array().cos();
    const Eigen::Vector3d eq30(
        -cb * s[0] * hf - co[1] * hf + cb * s[2] * hf + co[3] * hf,
        co[0] * hf - cb * s[1] * hf - co[2] * hf + cb * s[3] * hf,
        sb * s[0] * hf + sb * s[1] * hf + sb * s[2] * hf + sb * s[3] * hf);
    EXPECT_LT((c.momentum(d) - eq30).norm(), 1e-14) << "trial " << trial;
  }
}

TEST(Cluster, JacobianIsP1Eq75TermByTermAndTheDerivativeOfH) {
  const GcmgCluster c{ClusterParams{}};
  const double hf = c.h_f(), cb = std::cos(c.params().skew_angle), sb = std::sin(c.params().skew_angle);
  std::mt19937 rng(12);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd d = random_delta(rng);
    const Eigen::Vector4d s = d.array().sin(), co = d.array().cos();
    Eigen::Matrix<double, 3, 4> eq75;
    eq75 << -cb * co[0], s[1], cb * co[2], -s[3],
            -s[0], -cb * co[1], s[2], cb * co[3],
            sb * co[0], sb * co[1], sb * co[2], sb * co[3];
    EXPECT_LT((c.jacobian(d) - hf * eq75).norm(), 1e-14) << "trial " << trial;
    for (int i = 0; i < 4; ++i) {  // A_i = dh/ddelta_i = h_f g_i x s_i
      Eigen::VectorXd dp = d, dm = d;
      dp[i] += 1e-6;
      dm[i] -= 1e-6;
      EXPECT_LT((c.jacobian(d).col(i) - (c.momentum(dp) - c.momentum(dm)) / 2e-6).norm(), 1e-8);
      const Eigen::Vector3d gxs =
          Eigen::Vector3d(c.gimbal_axes().col(i)).cross(Eigen::Vector3d(c.spin_axes(d).col(i)));
      EXPECT_LT((c.jacobian(d).col(i) - hf * gxs).norm(), 1e-14);
    }
  }
}

TEST(Cluster, RotatedJacobianIsP1Eq36AndDIsEq37) {
  const GcmgCluster c{ClusterParams{}};
  const double hf = c.h_f(), cb = std::cos(c.params().skew_angle), sb = std::sin(c.params().skew_angle);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-3.2, 3.2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd d = random_delta(rng);
    const double th = u(rng), st = std::sin(th), ct = std::cos(th);
    const Eigen::Vector4d s = d.array().sin(), co = d.array().cos();
    Eigen::Matrix<double, 3, 4> eq36;
    eq36 << s[0] * st - cb * co[0] * ct, s[1] * ct + cb * co[1] * st, cb * co[2] * ct - s[2] * st,
        -s[3] * ct - cb * co[3] * st,
        -s[0] * ct - cb * co[0] * st, s[1] * st - cb * co[1] * ct, s[2] * ct + cb * co[2] * st,
        cb * co[3] * ct - s[3] * st,
        co[0] * sb, co[1] * sb, co[2] * sb, co[3] * sb;
    EXPECT_LT((c.jacobian_B(d, th) - hf * eq36).norm(), 1e-14);
    // P1 eq. 37 (x and y rows as printed, regrouped).
    const Eigen::Vector3d eq37(
        co[1] * st - co[3] * st - co[0] * ct + co[2] * ct + cb * s[1] * ct - cb * s[3] * ct +
            cb * s[0] * st - cb * s[2] * st,
        co[2] * st - co[0] * st - co[1] * ct + co[3] * ct - cb * s[0] * ct + cb * s[2] * ct +
            cb * s[1] * st - cb * s[3] * st,
        0.0);
    EXPECT_LT((c.stepper_column(d, th) - hf * eq37).norm(), 1e-14);
    // D = d(Rz h)/dtheta_z.
    const Eigen::Vector3d fd = (c.momentum_B(d, th + 1e-6) - c.momentum_B(d, th - 1e-6)) / 2e-6;
    EXPECT_LT((c.stepper_column(d, th) - fd).norm(), 1e-8);
  }
}

TEST(Cluster, FullJacobianIsP1Eq38WithMOfEq39) {
  const GcmgCluster c{ClusterParams{}};
  const Eigen::VectorXd d = deg4(-70, 10, 75, -20);
  const double th = 0.3;
  const Eigen::Vector3d w(0.1, -0.2, 0.05);
  const Eigen::MatrixXd R = c.full_jacobian(d, th, w);
  ASSERT_EQ(R.rows(), 3);
  ASSERT_EQ(R.cols(), 5);
  EXPECT_LT((R.leftCols(4) - c.jacobian_B(d, th)).norm(), 1e-15);
  const Eigen::Vector3d M = 38e-4 * Eigen::Vector3d(w.y(), -w.x(), 0.0);
  EXPECT_LT((R.col(4) - c.stepper_column(d, th) - M).norm(), 1e-15);
  EXPECT_LT((c.stepper_gyro_column(w) - w.cross(Eigen::Vector3d(0, 0, 38e-4))).norm(), 1e-18);
  // h_GCMG of P1 eq. 32.
  EXPECT_LT((c.h_cluster_B(d, th, 0.7) - c.momentum_B(d, th) - Eigen::Vector3d(0, 0, 38e-4 * 0.7)).norm(),
            1e-15);
}

TEST(Cluster, EllipticSingularityOfP1Eq77To81) {
  ClusterParams p;
  p.wheel_inertia = 1.0;  // P1 eq. 77-81 are printed for unit flywheel momentum
  p.wheel_speed = 1.0;
  const GcmgCluster c(p);
  const Eigen::VectorXd d = deg4(-90, 0, 90, 0);
  Eigen::Matrix<double, 3, 4> eq77;
  eq77 << 0, 0, 0, 0, 1, -0.5774, 1, 0.5774, 0, 0.8164, 0, 0.8164;
  const Eigen::Matrix3Xd A = c.jacobian(d);
  EXPECT_LT((A - eq77).cwiseAbs().maxCoeff(), 1e-3) << A;
  Eigen::Matrix<double, 4, 2> Z;  // P1 eq. 78
  Z << -0.7071, -0.3536, 0.0, -0.6124, 0.7071, -0.3536, -0.0, 0.6124;
  EXPECT_LT((A * Z).cwiseAbs().maxCoeff(), 1e-3);
  const Eigen::Vector3d u(1, 0, 0);  // P1 eq. 79
  EXPECT_LT((A.transpose() * u).norm(), 1e-12);
  Eigen::Vector4d e;  // P1 eq. 80: e_N = u^T h_N
  const Eigen::Matrix3Xd s = c.spin_axes(d);
  for (int i = 0; i < 4; ++i) e[i] = u.dot(c.h_f() * s.col(i));
  EXPECT_LT((e - Eigen::Vector4d(0.5774, -1, 0.5774, 1)).cwiseAbs().maxCoeff(), 1e-3) << e.transpose();
  const Eigen::Matrix2d V = Z.transpose() * e.asDiagonal() * Z;  // P1 eq. 81
  EXPECT_NEAR(V(0, 0), 0.5774, 1e-3);
  EXPECT_NEAR(V(1, 1), 0.1444, 1e-3);
  EXPECT_NEAR(V(0, 1), 0.0, 1e-3);
  EXPECT_GT(V.determinant(), 0.0);  // sign-definite: elliptic
  EXPECT_NEAR(hil::core::manipulability(A), 0.0, 1e-12);
}

TEST(Cluster, P1FiguresFollowFromJsErratum) {
  // docs/design.md#erratum-js: m(0) = 0.446 at delta_ini and "1.15 Nms" = 2 h_f cos(beta) need J_s = 9.5e-4.
  const GcmgCluster c{ClusterParams{}};
  EXPECT_NEAR(hil::core::manipulability(c.jacobian(deg4(-70, 0, 75, 0))), 0.446, 1e-3);
  EXPECT_NEAR(c.momentum(deg4(-90, 0, 90, 0)).x(), 1.15, 2e-3);
  // The rotation by the stepper does not change the gimbal-only manipulability.
  const Eigen::VectorXd d = deg4(10, -40, 100, 30);
  EXPECT_NEAR(hil::core::manipulability(c.jacobian_B(d, 1.1)), hil::core::manipulability(c.jacobian(d)),
              1e-12);
}

TEST(Cluster, GeneralisesToNGimbals) {
  ClusterParams p;
  p.count = 6;
  const GcmgCluster c(p);
  EXPECT_EQ(c.jacobian(Eigen::VectorXd::Zero(6)).cols(), 6);
  // phi_i = 360 i / N: at delta = 0 the spin axes cancel.
  EXPECT_LT(c.momentum(Eigen::VectorXd::Zero(6)).norm(), 1e-14);
  EXPECT_LT((c.gimbal_axes().col(1).head<2>().normalized() -
             Eigen::Vector2d(std::cos(60 * kDeg), std::sin(60 * kDeg))).norm(), 1e-15);
}

TEST(Cluster, RefusesBadParamsWithTheNumber) {
  ClusterParams p;
  p.count = 2;
  try {
    GcmgCluster c(p);
    FAIL() << "count 2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got 2"), std::string::npos) << e.what();
  }
  p = ClusterParams{};
  p.wheel_inertia = -1e-4;
  try {
    GcmgCluster c(p);
    FAIL() << "negative J_s accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wheel_inertia"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-0.0001"), std::string::npos) << e.what();
  }
  p = ClusterParams{};
  p.skew_angle = 95 * kDeg;
  EXPECT_THROW(GcmgCluster{p}, std::invalid_argument);
}

TEST(ClusterConfig, ReadsTheClusterSection) {
  const auto doc = hil::config::Document::parse(
      "cluster:\n  type: gcmg\n  count: 4\n  skew_angle_deg: 60\n  wheel_inertia_kgm2: 1.0e-3\n"
      "  wheel_speed_rad_s: 500\n  stepper_inertia_kgm2: 0.01\n", "c.yaml");
  const ClusterParams p = hil::core::loadClusterParams(doc.root());
  EXPECT_TRUE(doc.issues().empty());
  EXPECT_DOUBLE_EQ(p.skew_angle, 60 * kDeg);
  EXPECT_DOUBLE_EQ(p.wheel_inertia, 1e-3);
  EXPECT_DOUBLE_EQ(p.wheel_speed, 500);
  EXPECT_DOUBLE_EQ(p.stepper_inertia, 0.01);
}

TEST(ClusterConfig, RefusesCountsOutsideThreeToSixteenAndBadTypesNamingTheKey) {
  const auto doc = hil::config::Document::parse(
      "cluster:\n  type: dgcmg\n  count: 2\n  wheel_inertia_kgm2: -1\n", "c.yaml");
  hil::core::loadClusterParams(doc.root());
  bool count = false, type = false, js = false;
  for (const auto& i : doc.issues()) {
    if (i.key == "cluster.count" && i.found.find('2') != std::string::npos &&
        i.expected.find("[3, 16]") != std::string::npos) count = true;
    if (i.key == "cluster.type" && i.found.find("dgcmg") != std::string::npos) type = true;
    if (i.key == "cluster.wheel_inertia_kgm2" && i.found.find("-1") != std::string::npos) js = true;
  }
  EXPECT_TRUE(count && type && js);
  for (const auto& i : doc.issues()) std::cout << i.str() << "\n";
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  const auto big = hil::config::Document::parse("cluster: {count: 17}\n", "c.yaml");
  hil::core::loadClusterParams(big.root());
  ASSERT_FALSE(big.issues().empty());
  EXPECT_EQ(big.issues().front().key, "cluster.count");
  EXPECT_NE(big.issues().front().found.find("17"), std::string::npos);
}

// --- N CMGs with any axes, roof arrays, VSCMG Jacobians (P1 eq. 12-15).

namespace {

ClusterParams custom_three() {
  ClusterParams p;
  p.type = hil::core::ClusterType::kSgcmg;
  p.count = 3;
  p.geometry = hil::core::Geometry::kCustom;
  p.gimbal_axes_C = Eigen::Matrix3d::Identity();
  p.spin_axes0_C.resize(3, 3);
  p.spin_axes0_C << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // columns: y, z, x
  return p;
}

std::string refusal(const ClusterParams& p) {
  try {
    GcmgCluster c(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(Cluster, CustomAxesAreUsedAsGiven) {
  const GcmgCluster c(custom_three());
  EXPECT_EQ(c.gimbal_axes(), Eigen::Matrix3d::Identity());
  // s_i(delta) turns about g_i: CMG 1 (g = x, s0 = y) at 90 deg spins along z.
  Eigen::VectorXd d = Eigen::VectorXd::Zero(3);
  d[0] = 90 * kDeg;
  EXPECT_LT((c.spin_axes(d).col(0) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((c.momentum(Eigen::VectorXd::Zero(3)) - c.h_f() * Eigen::Vector3d(1, 1, 1)).norm(), 1e-15);
}

TEST(Cluster, RoofArrayHasTwoFacesWithSharedGimbalAxes) {
  ClusterParams p;
  p.geometry = hil::core::Geometry::kRoof;
  p.skew_angle = 30 * kDeg;
  const GcmgCluster c(p);
  const Eigen::Matrix3Xd& g = c.gimbal_axes();
  EXPECT_LT((g.col(0) - g.col(2)).norm(), 1e-15);  // face 0: CMGs 1 and 3
  EXPECT_LT((g.col(1) - g.col(3)).norm(), 1e-15);  // face 1: CMGs 2 and 4
  EXPECT_LT((g.col(0) - Eigen::Vector3d(std::sin(30 * kDeg), 0, std::cos(30 * kDeg))).norm(), 1e-15);
  EXPECT_LT((g.col(1) - Eigen::Vector3d(-std::sin(30 * kDeg), 0, std::cos(30 * kDeg))).norm(), 1e-15);
  // Spin axes of a face start opposite: zero momentum at delta = 0, and they stay _|_ g.
  EXPECT_LT(c.momentum(Eigen::VectorXd::Zero(4)).norm(), 1e-15);
  std::mt19937 rng(3);
  const Eigen::Matrix3Xd s = c.spin_axes(random_delta(rng));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.col(i).dot(g.col(i)), 0.0, 1e-15);
  // Torque directions of a face lie in the plane _|_ its gimbal axis; two faces span 3-D
  // unless both faces' pairs stay opposite (equal angles: rank 2, the roof's known singularity).
  EXPECT_GT(hil::core::manipulability(c.jacobian(deg4(20, -30, 70, 10))), 0.01);
  EXPECT_NEAR(hil::core::manipulability(c.jacobian(Eigen::VectorXd::Constant(4, 0.3))), 0.0, 1e-12);
}

TEST(Cluster, PyramidOfTheSpineIsUnchangedBitForBit) {
  // The generated pyramid must stay the spine's: the lockstep/in-process identity and the
  // P1 figures depend on it. Same expressions as before, compared exactly.
  const GcmgCluster c{ClusterParams{}};
  const double b = 54.73 * kDeg, sb = std::sin(b), cb = std::cos(b);
  for (int i = 0; i < 4; ++i) {
    const double phi = 2.0 * (180.0 * kDeg) * i / 4, cp = std::cos(phi), sp = std::sin(phi);
    EXPECT_EQ(Eigen::Vector3d(c.gimbal_axes().col(i)), Eigen::Vector3d(sb * cp, sb * sp, cb));
    EXPECT_EQ(Eigen::Vector3d(c.spin_axes0().col(i)), Eigen::Vector3d(-sp, cp, 0.0));
  }
}

TEST(Cluster, VscmgJacobiansAreP1Eq12To15AndDerivativesOfH) {
  ClusterParams p;
  p.type = hil::core::ClusterType::kVscmg;
  p.transverse_inertia = 9.5e-5;
  p.gimbal_inertia = 9.5e-5;
  const GcmgCluster c(p);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd d = random_delta(rng);
    Eigen::VectorXd Om(4);
    for (int i = 0; i < 4; ++i) Om[i] = 1047.2 * (1.0 + 0.1 * u(rng));
    const Eigen::Vector3d w(u(rng), u(rng), u(rng));
    const double th = u(rng);
    // C0 = dh/dOmega (P1 eq. 13): h is linear in Omega.
    const Eigen::Matrix3Xd C0 = c.C0(d, th);
    for (int i = 0; i < 4; ++i) {
      Eigen::VectorXd Op = Om;
      Op[i] += 1.0;
      EXPECT_LT((C0.col(i) - hil::core::Rz(th) * (c.momentum(d, Op) - c.momentum(d, Om))).norm(), 1e-12);
    }
    // C1 (P1 eq. 14): at omega = 0 it is dh/ddelta; with omega it adds J_s omega_s along g x s.
    const Eigen::Matrix3Xd C1 = c.C1(d, Om, w, th), C1_0 = c.C1(d, Om, Eigen::Vector3d::Zero(), th);
    for (int i = 0; i < 4; ++i) {
      Eigen::VectorXd dp = d, dm = d;
      dp[i] += 1e-6;
      dm[i] -= 1e-6;
      const Eigen::Vector3d fd = hil::core::Rz(th) * (c.momentum(dp, Om) - c.momentum(dm, Om)) / 2e-6;
      EXPECT_LT((C1_0.col(i) - fd).norm(), 1e-7);
      const Eigen::Vector3d s = hil::core::Rz(th) * c.spin_axes(d).col(i);
      const Eigen::Vector3d t = hil::core::Rz(th) * c.torque_axes(d).col(i);
      EXPECT_LT((C1.col(i) - C1_0.col(i) - t * 9.5e-4 * s.dot(w)).norm(), 1e-15);
      EXPECT_LT((c.C2(d, w, th).col(i) - t * 9.5e-5 * s.dot(w)).norm(), 1e-15);  // P1 eq. 15
      EXPECT_LT((c.B(th).col(i) - hil::core::Rz(th) * c.gimbal_axes().col(i) * 9.5e-5).norm(), 1e-18);
    }
    // At nominal speed the variable-speed momentum is the constant-speed one.
    EXPECT_LT((c.momentum(d, Eigen::VectorXd::Constant(4, 1047.2)) - c.momentum(d)).norm(), 1e-14);
  }
  // P1: m = sqrt(det(C1 C1^T)) = 0.446 at delta_ini, at rest (Figure 5h, t = 0).
  EXPECT_NEAR(hil::core::manipulability(c.C1(deg4(-70, 0, 75, 0), Eigen::VectorXd::Constant(4, 1047.2),
                                             Eigen::Vector3d::Zero())), 0.446, 1e-3);
}

TEST(Cluster, RefusesAxesThatAreNotUnitOrNotOrthogonalWithTheNumbers) {
  ClusterParams p = custom_three();
  p.gimbal_axes_C(0, 1) = 1.1;
  std::string w = refusal(p);
  EXPECT_NE(w.find("gimbal 2"), std::string::npos) << w;
  EXPECT_NE(w.find("unit vector"), std::string::npos) << w;
  EXPECT_NE(w.find("1.1"), std::string::npos) << w;
  p = custom_three();
  p.spin_axes0_C.col(0) = Eigen::Vector3d(1, 0, 0);  // along its gimbal axis
  w = refusal(p);
  EXPECT_NE(w.find("orthogonal"), std::string::npos) << w;
  EXPECT_NE(w.find("g . s0 = 1"), std::string::npos) << w;
  p = custom_three();
  p.spin_axes0_C.resize(3, 2);
  EXPECT_NE(refusal(p).find("needs 3"), std::string::npos) << refusal(p);
  p = custom_three();
  p.gimbal_inertia = -1e-5;
  EXPECT_NE(refusal(p).find("gimbal_inertia"), std::string::npos) << refusal(p);
  p = custom_three();
  p.count = 17;
  EXPECT_NE(refusal(p).find("got 17"), std::string::npos) << refusal(p);
  EXPECT_EQ(refusal(custom_three()), "accepted");
}

TEST(ClusterConfig, ReadsGivenAxesAndRefusesBadOnesWithKeyAndNumbers) {
  const auto good = hil::config::Document::parse(
      "cluster:\n  type: vscmg\n  count: 3\n  transverse_inertia_kgm2: 9.5e-5\n  gimbal_inertia_kgm2: 9.5e-5\n"
      "  gimbals:\n    - {gimbal_axis: [1, 0, 0], spin_axis0: [0, 1, 0]}\n"
      "    - {gimbal_axis: [0, 1, 0], spin_axis0: [0, 0, 1]}\n"
      "    - {gimbal_axis: [0.577350, 0.577350, 0.577350], spin_axis0: [0.707107, -0.707107, 0]}\n",
      "g.yaml");
  const ClusterParams p = hil::core::loadClusterParams(good.root());
  for (const auto& i : good.issues()) ADD_FAILURE() << i.str();
  EXPECT_EQ(p.type, hil::core::ClusterType::kVscmg);
  EXPECT_EQ(p.geometry, hil::core::Geometry::kCustom);
  EXPECT_DOUBLE_EQ(p.gimbal_inertia, 9.5e-5);
  EXPECT_NEAR(p.gimbal_axes_C.col(2).norm(), 1.0, 1e-15);  // typed to 6 digits, made exact
  EXPECT_NO_THROW(GcmgCluster{p});

  const auto bad = hil::config::Document::parse(
      "cluster:\n  count: 3\n  gimbals:\n    - {gimbal_axis: [1, 0, 0], spin_axis0: [0, 1, 0]}\n"
      "    - {gimbal_axis: [0, 2, 0], spin_axis0: [0, 0, 1]}\n"
      "    - {gimbal_axis: [0, 0, 1], spin_axis0: [0, 0.6, 0.8]}\n",
      "b.yaml");
  hil::core::loadClusterParams(bad.root());
  bool unit = false, ortho = false;
  for (const auto& i : bad.issues()) {
    std::cout << i.str() << "\n";
    if (i.key == "cluster.gimbals[1].gimbal_axis" && i.found.find("norm 2") != std::string::npos) unit = true;
    if (i.key == "cluster.gimbals[2].spin_axis0" && i.found.find("0.8") != std::string::npos) ortho = true;
  }
  EXPECT_TRUE(unit && ortho);
  EXPECT_THROW(bad.finish(), hil::config::ConfigError);
}

TEST(ClusterConfig, RoofAndTypesAreRead) {
  const auto doc = hil::config::Document::parse(
      "cluster: {type: sgcmg, count: 6, geometry: roof, skew_angle_deg: 40}\n", "r.yaml");
  const ClusterParams p = hil::core::loadClusterParams(doc.root());
  EXPECT_TRUE(doc.issues().empty());
  EXPECT_EQ(p.type, hil::core::ClusterType::kSgcmg);
  EXPECT_FALSE(p.has_stepper());
  EXPECT_EQ(p.geometry, hil::core::Geometry::kRoof);
  const GcmgCluster c(p);
  EXPECT_LT(c.momentum(Eigen::VectorXd::Zero(6)).norm(), 1e-14);  // three per face, evenly spread
}
