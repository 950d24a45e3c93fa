// The bus tools of `hil` (need DDS): topics, echo, hz, status, target, estop, record and
// play. Each joins the bus as its own participant: a monitor (topics, echo, hz, status;
// never part of a run's start handshake), an operator (target, estop), a recorder
// (record) or the role whose samples it plays (play). A build without DDS has none of them.
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers every bus command on the hil command line.
void add_bus_commands(cli::Program& hil);

}  // namespace hil::tools
