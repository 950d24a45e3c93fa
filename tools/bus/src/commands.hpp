// Each bus command registers itself from its own file.
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools::bus {

void add_topics_command(cli::Program& hil);
void add_echo_command(cli::Program& hil);
void add_hz_command(cli::Program& hil);
void add_status_command(cli::Program& hil);
void add_operator_commands(cli::Program& hil);  // target, estop
void add_record_command(cli::Program& hil);
void add_play_command(cli::Program& hil);

}  // namespace hil::tools::bus
