// The three cores wired directly, without DDS, in the same lockstep order as the
// distributed run: state k -> controller -> gateway -> plant integrates to k+1.
#pragma once

#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

namespace hil::runner {

Record run_in_process(const Scenario& s);

}  // namespace hil::runner
