// A build without DDS (HIL_WITH_DDS=OFF) runs scenarios in process only.
#include "distributed.hpp"

#include "hil/cli/exit_codes.hpp"

namespace hil::tools {

bool distributed_available() { return false; }

int run_distributed(const runner::Scenario&, const DistributedOptions&, runner::Record&) { return cli::kUsage; }

}  // namespace hil::tools
