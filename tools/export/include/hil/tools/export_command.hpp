// `hil export run.db --csv DIR --mcap FILE` and `hil info run.db`: a recording to one CSV
// per topic and to MCAP (JSON Schema + JSON messages, read by Foxglove and PlotJuggler);
// what a recording holds. No DDS: they read the SQLite file only.
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers `hil export` and `hil info` on the hil command line.
void add_export_commands(cli::Program& hil);

}  // namespace hil::tools
