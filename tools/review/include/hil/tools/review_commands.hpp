// `hil compare A B`, `hil plot RUN -o DIR` and `hil report RUN -o report.html`: a run
// folder or a recording compared with another, drawn, and written up. No DDS.
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers `hil compare`, `hil plot` and `hil report` on the hil command line.
void add_review_commands(cli::Program& hil);

}  // namespace hil::tools
