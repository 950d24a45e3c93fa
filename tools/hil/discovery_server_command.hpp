// `hil discovery-server`: a Fast DDS discovery server for runs whose dds.discovery is
// `server` (docs/fastdds.md#discovery-server).
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers `hil discovery-server` on the hil command line (a build without DDS refuses it).
void add_discovery_server_command(cli::Program& hil);

}  // namespace hil::tools
