// A build without DDS (HIL_WITH_DDS=OFF) runs scenarios in process only.
#include "distributed.hpp"

#include "hil/cli/exit_codes.hpp"

namespace hil::tools {

bool distributed_available() { return false; }

DistributedResult run_distributed(const runner::Scenario&, const DistributedOptions&, runner::Record&,
                                  const runner::RowSink&) {
  DistributedResult r;
  r.code = cli::kUsage;
  r.reason = "this build has no DDS (HIL_WITH_DDS=OFF): use --in-process";
  return r;
}

}  // namespace hil::tools
