// hil: the operator's command line for the GCMG testbed. Each subcommand registers
// itself (its options and what it runs) from its own file; adding one is a file and a line here.
#include "discovery_server_command.hpp"
#include "run_command.hpp"
#include "security_command.hpp"

#include "hil/tools/analyze_command.hpp"
#include "hil/tools/bus_commands.hpp"
#include "hil/tools/export_command.hpp"
#include "hil/tools/review_commands.hpp"

int main(int argc, char** argv) {
  hil::cli::Program hil("hil", "hil: the operator's command line for the GCMG testbed");
  hil::tools::add_run_command(hil);
  hil::tools::add_analyze_command(hil);
  hil::tools::add_bus_commands(hil);  // topics, echo, hz, status, target, estop, record, play (DDS)
  hil::tools::add_export_commands(hil);  // export, info (no DDS)
  hil::tools::add_review_commands(hil);  // compare, plot, report (no DDS)
  hil::tools::add_discovery_server_command(hil);
  hil::tools::add_security_command(hil);  // DDS-Security keystore (DDS)
  hil::cli::leave(hil.run(argc, argv));
}
