// Wording shared by the YAML reader (config.cpp) and the declared-parameter visitors
// (params.cpp), so a file and a struct built in code are refused in the same words.
#pragma once

#include "hil/config/config.hpp"

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace hil::config::detail {

constexpr std::size_t kUnbounded = std::numeric_limits<std::size_t>::max();

/// A number with up to 12 significant digits, locale-independent ("1e-06", "50").
std::string fmt(double v);
/// "3 numbers", "1 number".
std::string plural(std::size_t n, const std::string& noun);
/// "3 numbers", "3 to 9 numbers", "at most 4 mappings", "a sequence of numbers".
std::string size_desc(std::size_t lo, std::size_t hi, const std::string& noun);
/// "number in [0, 10] s", "number > 0 s", "number (s)", "integer in [1, 8]".
std::string range_desc(const std::string& noun, Range r, const std::string& unit);
/// "one of a | b | c".
std::string choice_desc(const std::vector<std::string>& allowed);

}  // namespace hil::config::detail
