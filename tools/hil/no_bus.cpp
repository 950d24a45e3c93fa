// A build without DDS (HIL_WITH_DDS=OFF) has no bus commands: they are absent from `hil`.
#include "hil/tools/bus_commands.hpp"

namespace hil::tools {

void add_bus_commands(cli::Program&) {}

}  // namespace hil::tools
