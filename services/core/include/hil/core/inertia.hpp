// Rigid-body inertia matrices: the one check and the one reader, shared by the plant
// (its truth model) and the controller (its model of the same spacecraft).
#pragma once

#include "hil/config/config.hpp"

#include <Eigen/Core>

#include <string>

namespace hil::core {

/// Why `J` cannot be a rigid body's inertia (not finite, not symmetric, singular, not
/// positive definite, principal moments violating J3 <= J1 + J2), or "" if it can.
std::string inertia_problem(const Eigen::Matrix3d& J);

/// Reads `node.key` as 3 (diagonal) or 9 (row-major) numbers in kg m^2 and checks it
/// with inertia_problem(); problems are recorded on the document with the key and the
/// numbers, and `def` is returned then.
Eigen::Matrix3d loadInertia(const hil::config::Node& node, const std::string& key,
                            const Eigen::Matrix3d& def = Eigen::Matrix3d::Identity());

}  // namespace hil::core
