#include "hil/tools/bus_commands.hpp"

#include "commands.hpp"

namespace hil::tools {

void add_bus_commands(cli::Program& hil) {
  bus::add_topics_command(hil);
  bus::add_echo_command(hil);
  bus::add_hz_command(hil);
  bus::add_status_command(hil);
  bus::add_operator_commands(hil);
  bus::add_record_command(hil);
  bus::add_play_command(hil);
}

}  // namespace hil::tools
