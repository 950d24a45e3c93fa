// Rigid-body inertia matrices: the one check and the one declaration, shared by the
// plant (its truth model) and the controller (its model of the same spacecraft).
#pragma once

#include "hil/config/params.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>

namespace hil::core {

/// Why `J` cannot be a rigid body's inertia (not finite, not symmetric, singular, not
/// positive definite, principal moments violating J3 <= J1 + J2), or "" if it can.
std::string inertia_problem(const Eigen::Matrix3d& J);

/// Declares spacecraft.inertia_kgm2 (inside the `spacecraft` section): 3 (diagonal) or
/// 9 (row-major) numbers in kg m^2. The plant and the controller read the same key.
void visit_spacecraft_inertia(config::Visitor& v, Eigen::Matrix3d& J);

/// The issue of `J` at `key` when it is not a rigid body's inertia (inertia_problem()).
std::optional<config::Issue> inertia_issue(const Eigen::Matrix3d& J, const std::string& key);

}  // namespace hil::core
