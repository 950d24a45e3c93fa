// Singularity analysis against P1 eq. 77-81 and the controllability ranks of P1 eq. 85.
#include "hil/controller/analysis.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <vector>

using hil::att::kDeg;
using hil::controller::analyze_configuration;
using hil::controller::SingularityType;

namespace {

Eigen::VectorXd deg4(double a, double b, double c, double d) {
  return (Eigen::VectorXd(4) << a, b, c, d).finished() * kDeg;
}

hil::core::GcmgCluster p1_cluster() { return hil::core::GcmgCluster(hil::core::ClusterParams{}); }

}  // namespace

TEST(Analysis, P1Eq77To81AtTheEllipticSingularity) {
  const auto c = p1_cluster();
  const auto a = analyze_configuration(c, deg4(-90, 0, 90, 0), 0.0);
  // P1 eq. 77 (unit momentum).
  Eigen::Matrix<double, 3, 4> A77;
  A77 << 0, 0, 0, 0, 1, -0.5774, 1, 0.5774, 0, 0.8164, 0, 0.8164;
  EXPECT_LT((a.jacobian_unit - A77).cwiseAbs().maxCoeff(), 1e-3) << a.jacobian_unit;
  EXPECT_EQ(a.rank, 2);
  // P1 eq. 78: the same null space (the basis is arbitrary): equal projectors.
  Eigen::Matrix<double, 4, 2> Z78;
  Z78 << -0.7071, -0.3536, 0.0, -0.6124, 0.7071, -0.3536, -0.0, 0.6124;
  ASSERT_EQ(a.Z.cols(), 2);
  EXPECT_LT((a.Z * a.Z.transpose() - Z78 * Z78.transpose()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((a.jacobian_unit * a.Z).norm(), 1e-12);
  // P1 eq. 79-80.
  EXPECT_LT((a.u - Eigen::Vector3d(1, 0, 0)).norm(), 1e-9);
  EXPECT_LT((a.e - (Eigen::Vector4d() << 0.5774, -1, 0.5774, 1).finished()).cwiseAbs().maxCoeff(), 1e-3);
  // P1 eq. 81: V = diag(0.5774, 0.1444) in P1's basis; its eigenvalues in any orthonormal basis.
  const Eigen::Matrix2d V81 = Z78.transpose() * a.e.asDiagonal() * Z78;
  EXPECT_NEAR(V81(0, 0), 0.5774, 1e-3);
  EXPECT_NEAR(V81(1, 1), 0.1444, 1e-3);
  EXPECT_NEAR(V81(0, 1), 0.0, 1e-3);
  ASSERT_EQ(a.V_eigenvalues.size(), 2);
  EXPECT_NEAR(a.V_eigenvalues[0], 0.1444, 1e-3);
  EXPECT_NEAR(a.V_eigenvalues[1], 0.5774, 1e-3);
  EXPECT_GT(a.V.determinant(), 0.0);  // sign-definite
  EXPECT_EQ(a.type, SingularityType::kElliptic);
  EXPECT_FALSE(a.degenerate);
  EXPECT_STREQ(hil::controller::singularity_type_name(a.type), "elliptic");
  // "1.15 Nms" = 2 h_f cos(beta) along the singular direction (docs/design.md#erratum-js).
  EXPECT_NEAR(a.h.x(), 2 * c.h_f() * std::cos(54.73 * kDeg), 1e-12);
}

TEST(Analysis, ControllabilityRankSixAtZeroAndFourAtTheSingularity) {
  const auto c = p1_cluster();
  const auto zero = analyze_configuration(c, deg4(0, 0, 0, 0), 0.0);
  EXPECT_EQ(zero.controllability_rank, 6);
  EXPECT_EQ(zero.type, SingularityType::kNone);
  EXPECT_EQ(zero.rank, 3);
  const auto sing = analyze_configuration(c, deg4(-90, 0, 90, 0), 0.0);
  EXPECT_EQ(sing.controllability_rank, 4);
  // The stepper column D = dRz/dtheta h points along y here: it does not restore x either.
  EXPECT_EQ(sing.controllability_rank_stepper, 4);
  // The rank does not depend on the (invertible) inertia.
  const Eigen::Matrix3d J = Eigen::Vector3d(86.2, 85.1, 113.6).asDiagonal();
  EXPECT_EQ(analyze_configuration(c, deg4(-90, 0, 90, 0), 0.0, J).controllability_rank, 4);
  EXPECT_EQ(analyze_configuration(c, deg4(0, 0, 0, 0), 0.0, J).controllability_rank, 6);
}

TEST(Analysis, ManipulabilityIsP1Eq25AndMatchesTheInitialValue) {
  const auto c = p1_cluster();
  const auto a = analyze_configuration(c, deg4(-70, 0, 75, 0), 0.0);
  const Eigen::MatrixXd A = c.jacobian(deg4(-70, 0, 75, 0));
  EXPECT_NEAR(a.manipulability, std::sqrt((A * A.transpose()).determinant()), 1e-12);
  EXPECT_NEAR(a.manipulability, 0.446, 0.0005);  // P1 section 5 (docs/design.md#erratum-js: J_s = 9.5e-4)
  EXPECT_NEAR(a.singular_values.prod(), a.manipulability, 1e-12);
}

TEST(Analysis, TheClusterAngleRotatesTheSingularDirection) {
  const auto c = p1_cluster();
  const auto a = analyze_configuration(c, deg4(-90, 0, 90, 0), 30 * kDeg);
  EXPECT_EQ(a.type, SingularityType::kElliptic);
  const Eigen::Vector3d expect(std::cos(30 * kDeg), std::sin(30 * kDeg), 0);
  EXPECT_LT((a.u - expect).norm(), 1e-9);
}

TEST(Analysis, HyperbolicAndNegativeDefiniteSingularities) {
  // Singular along x (every transverse axis normal to x), spin axes along +-x with other signs.
  const auto c = p1_cluster();
  struct Case {
    Eigen::VectorXd delta;
    SingularityType type;
  };
  const std::vector<Case> cases = {
      {deg4(90, 0, 90, 0), SingularityType::kHyperbolic},    // e = (-0.577, -1, 0.577, 1): V indefinite
      {deg4(90, -180, 90, 0), SingularityType::kHyperbolic},
      {deg4(90, 0, -90, 0), SingularityType::kElliptic},     // the mirror of P1 eq. 77: V negative definite
  };
  for (const auto& k : cases) {
    const auto a = analyze_configuration(c, k.delta, 0.0);
    ASSERT_EQ(a.rank, 2);
    EXPECT_LT((a.u - Eigen::Vector3d(1, 0, 0)).norm(), 1e-9);
    EXPECT_EQ(a.type, k.type) << a.V_eigenvalues.transpose();
    const bool definite = a.V_eigenvalues.minCoeff() * a.V_eigenvalues.maxCoeff() > 0;
    EXPECT_EQ(definite, k.type == SingularityType::kElliptic);
  }
  const auto h = analyze_configuration(c, deg4(90, 0, 90, 0), 0.0);
  EXPECT_NEAR(h.V_eigenvalues[0], -h.V_eigenvalues[1], 1e-9);
}

TEST(Analysis, BadInputGivesAnEmptyResultNotAThrow) {
  const auto c = p1_cluster();
  const auto a = analyze_configuration(c, Eigen::VectorXd::Zero(3), 0.0);
  EXPECT_EQ(a.rank, 0);
  Eigen::VectorXd d = deg4(1, 2, 3, 4);
  d[1] = std::nan("");
  EXPECT_EQ(analyze_configuration(c, d, 0.0).rank, 0);
}
