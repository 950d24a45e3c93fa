#include "hil/core/inertia.hpp"

#include "hil/core/format.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hil::core {

std::string inertia_problem(const Eigen::Matrix3d& J) {
  if (!J.allFinite()) return "must be finite, got " + vec(J);
  const double scale = J.cwiseAbs().maxCoeff();
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(scale, 1e-300))
    return "must be symmetric, got " + vec(J) + " (row-major)";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J);
  const Eigen::Vector3d m = es.eigenvalues();  // ascending
  if (std::abs(m[0]) <= 1e-12 * std::max(scale, 1e-300))
    return "is singular (det " + num(J.determinant()) + "), principal moments " + vec(m) + " kg m^2";
  if (!(m[0] > 0.0)) return "must be positive definite, principal moments " + vec(m) + " kg m^2";
  // A rigid body's principal moments obey the triangle inequality.
  if (m[2] > (m[0] + m[1]) * (1.0 + 1e-9))
    return "principal moments " + vec(m) + " kg m^2 violate the triangle inequality J3 <= J1 + J2";
  return "";
}

Eigen::Matrix3d loadInertia(const hil::config::Node& node, const std::string& key, const Eigen::Matrix3d& def) {
  const std::vector<double> j = node.numbers(key, {def(0, 0), def(1, 1), def(2, 2)}, 3, 9, {-1e9, 1e9}, "kg m^2");
  Eigen::Matrix3d J = def;
  if (j.size() == 3) {
    J = Eigen::Vector3d(j[0], j[1], j[2]).asDiagonal();
  } else if (j.size() == 9) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) J(r, c) = j[3 * r + c];
  } else {
    node.fail(key, "3 (diagonal) or 9 (row-major) numbers", std::to_string(j.size()) + " numbers");
    return def;
  }
  const std::string jp = inertia_problem(J);
  if (!jp.empty()) {
    node.fail(key, "a symmetric positive definite inertia (rigid body)", vec(J) + " " + jp);
    return def;  // constructible; the document carries the refusal
  }
  return J;
}

}  // namespace hil::core
