// Numbers as text for refusal messages ("expected 4 gimbal axes, got 3 (...)").
#pragma once

#include <Eigen/Core>

#include <string>

namespace hil::core {

/// A number with up to 10 significant digits.
std::string num(double v);
/// "[a, b, c]" of every coefficient (column-major for matrices).
std::string vec(const Eigen::MatrixXd& v);

}  // namespace hil::core
