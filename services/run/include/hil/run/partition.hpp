// What a partition name may be. A partition keeps one bench's samples apart from another's
// on the same domain; DDS treats '*', '?' and '[...]' in a partition as wildcards that match
// other benches' partitions, so those are refused.
#pragma once

#include <string>

namespace hil::dds {

/// "" when `name` is a usable partition (1 to 64 of [A-Za-z0-9_.-]), else what is wrong.
std::string partition_problem(const std::string& name);

}  // namespace hil::dds
