#include "hil/controller/analysis.hpp"

#include "hil/core/attitude.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hil::controller {

namespace {

int numerical_rank(const Eigen::VectorXd& sv, double tol) {
  int r = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv[i] > tol * sv[0] && sv[i] > 0.0) ++r;
  return r;
}

}  // namespace

const char* singularity_type_name(SingularityType t) {
  switch (t) {
    case SingularityType::kNone: return "none";
    case SingularityType::kElliptic: return "elliptic";
    case SingularityType::kHyperbolic: return "hyperbolic";
  }
  return "?";
}

int controllability_rank(const Eigen::MatrixXd& jac, const Eigen::Vector3d& h, const Eigen::Matrix3d& J,
                         double tol) {
  if (jac.rows() != 3 || jac.cols() < 1 || !jac.allFinite() || !h.allFinite() || !J.allFinite()) return 0;
  const Eigen::Matrix3d Ji = J.inverse();
  if (!Ji.allFinite()) return 0;
  const Eigen::Index m = jac.cols();
  // P1 eq. 82 linearised at omega = 0: omega_dot = J^-1 (-jac u - omega x h) = J^-1 (h x omega - jac u).
  Eigen::Matrix<double, 6, 6> Al = Eigen::Matrix<double, 6, 6>::Zero();
  Al.topLeftCorner<3, 3>() = Ji * att::skew(h);
  Al.bottomLeftCorner<3, 3>() = 0.5 * Eigen::Matrix3d::Identity();  // q_v_dot = omega / 2 (P1 eq. 57 at q_v = 0)
  Eigen::MatrixXd Bl = Eigen::MatrixXd::Zero(6, m);
  Bl.topRows(3) = -Ji * jac;
  Eigen::MatrixXd C(6, 6 * m);  // P1 eq. 85
  Eigen::MatrixXd blk = Bl;
  for (int k = 0; k < 6; ++k) {
    C.middleCols(k * m, m) = blk;
    blk = Al * blk;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(C);
  return numerical_rank(svd.singularValues(), tol);
}

ConfigurationAnalysis analyze_configuration(const core::GcmgCluster& c, const Eigen::VectorXd& delta,
                                            double theta_z, const Eigen::Matrix3d& J, double tol) {
  ConfigurationAnalysis a;
  const int n = c.count();
  a.h_f = c.h_f();
  if (delta.size() != n || !delta.allFinite() || !std::isfinite(theta_z)) return a;
  a.delta = delta;
  a.theta_z = theta_z;
  a.jacobian = c.jacobian_B(delta, theta_z);
  a.jacobian_unit = a.jacobian / a.h_f;
  a.h = c.momentum_B(delta, theta_z);
  a.stepper_column = c.stepper_column(delta, theta_z);
  a.manipulability = core::manipulability(a.jacobian);

  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a.jacobian_unit, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  for (Eigen::Index i = 0; i < 3; ++i) a.singular_values[i] = i < sv.size() ? sv[i] * a.h_f : 0.0;
  a.U = svd.matrixU();
  a.rank = numerical_rank(sv, tol);

  Eigen::MatrixXd R(3, n + 1);
  R << a.jacobian, a.stepper_column;  // P1 eq. 38 at omega = 0 (M = 0)
  a.manipulability_R = core::manipulability(R);
  a.rank_R = numerical_rank(Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues(), tol);

  a.controllability_rank = controllability_rank(a.jacobian, a.h, J, tol);
  a.controllability_rank_stepper = controllability_rank(R, a.h, J, tol);

  // The smallest singular direction, with a sign fixed for reading (largest component > 0).
  a.u = a.U.col(2);
  Eigen::Index imax = 0;
  a.u.cwiseAbs().maxCoeff(&imax);
  if (a.u[imax] < 0.0) a.u = -a.u;
  const Eigen::Matrix3Xd s = core::Rz(theta_z) * c.spin_axes(delta);  // unit h_i, body frame
  a.e = s.transpose() * a.u;                                        // P1 eq. 80
  if (a.rank == 3) return a;

  // Z: right singular vectors beyond the rank span null(A) (P1 eq. 74, 78).
  a.Z = svd.matrixV().rightCols(n - a.rank);
  const Eigen::MatrixXd V0 = a.Z.transpose() * a.e.asDiagonal() * a.Z;  // P1 eq. 76, 81
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(V0);
  a.V_eigenvalues = eig.eigenvalues();
  // The basis of null(A) is arbitrary; V's eigenvectors (largest |eigenvalue| first) make V
  // diagonal, which is the form P1 eq. 81 prints. Definiteness does not depend on the basis.
  const Eigen::Index k = a.Z.cols();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < k; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) {
    return std::abs(a.V_eigenvalues[x]) > std::abs(a.V_eigenvalues[y]);
  });
  Eigen::MatrixXd Q(k, k);
  for (Eigen::Index i = 0; i < k; ++i) Q.col(i) = eig.eigenvectors().col(order[static_cast<std::size_t>(i)]);
  a.Z = a.Z * Q;
  for (Eigen::Index i = 0; i < k; ++i) {  // sign for reading: largest component > 0
    Eigen::Index j = 0;
    a.Z.col(i).cwiseAbs().maxCoeff(&j);
    if (a.Z(j, i) < 0.0) a.Z.col(i) = -a.Z.col(i);
  }
  a.V = a.Z.transpose() * a.e.asDiagonal() * a.Z;
  const double big = a.V_eigenvalues.cwiseAbs().maxCoeff();
  const double lo = a.V_eigenvalues.minCoeff(), hi = a.V_eigenvalues.maxCoeff();
  const double zero = tol * std::max(big, 1.0);
  a.degenerate = (a.V_eigenvalues.cwiseAbs().array() <= zero).any();
  const bool definite = (lo > zero) || (hi < -zero);
  a.type = definite ? SingularityType::kElliptic : SingularityType::kHyperbolic;
  return a;
}

}  // namespace hil::controller
