// `hil run SCENARIO`: the three services as separate processes (or --in-process),
// a recorder, the result table, timeseries.csv and summary.json.
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers `hil run` on the hil command line.
void add_run_command(cli::Program& hil);

}  // namespace hil::tools
