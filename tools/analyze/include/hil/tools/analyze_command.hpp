// `hil analyze SCENARIO.yaml [--gimbal-deg a,b,c,d] [--theta-z-deg t] [--json]`: singularity
// analysis of the scenario's cluster at one configuration (default: its initial one).
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers `hil analyze` on the hil command line. Exit codes: cli::kDone,
/// cli::kConfigRefused (a bad scenario), cli::kUsage (a bad command line).
void add_analyze_command(cli::Program& hil);

}  // namespace hil::tools
