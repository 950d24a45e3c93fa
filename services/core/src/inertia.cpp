#include "hil/core/inertia.hpp"

#include "hil/core/format.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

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

void visit_spacecraft_inertia(config::Visitor& v, Eigen::Matrix3d& J) {
  v.inertia("inertia_kgm2", J, {-1e9, 1e9}, "kg m^2",
            "spacecraft inertia J in B without the CMGs' own inertias: the plant's truth, the controller's model "
            "(torque_law lyapunov, gimbal_loop acceleration)");
}

std::optional<config::Issue> inertia_issue(const Eigen::Matrix3d& J, const std::string& key) {
  const std::string jp = inertia_problem(J);
  if (jp.empty()) return std::nullopt;
  return config::Issue{"", key, "a symmetric positive definite inertia (rigid body)", vec(J) + " " + jp};
}

}  // namespace hil::core
