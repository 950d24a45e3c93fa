// `hil analyze SCENARIO.yaml [--gimbal-deg a,b,c,d] [--theta-z-deg t] [--json]`: singularity
// analysis of the scenario's cluster at one configuration (default: its initial one).
#pragma once

namespace hil::tools {

/// argv[0] is the first argument after "analyze". 0 done, 1 bad scenario, 2 bad usage.
int analyze_command(int argc, char** argv);

}  // namespace hil::tools
