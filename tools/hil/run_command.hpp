// `hil run SCENARIO`: the three services as separate processes (or --in-process),
// a recorder, the result table, timeseries.csv and summary.json.
#pragma once

namespace hil::tools {

int run_command(int argc, char** argv);

}  // namespace hil::tools
