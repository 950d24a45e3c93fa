// The three cores wired directly, without DDS, in the same lockstep order as the
// distributed run: state k -> controller -> gateway -> plant integrates to k+1.
#pragma once

#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

namespace hil::runner {

/// Throws std::runtime_error naming the step and the reason when the plant refuses an
/// actuator state (it would otherwise stand still while the run goes on).
Record run_in_process(const Scenario& s);

}  // namespace hil::runner
