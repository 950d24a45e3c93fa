// A build without DDS (HIL_WITH_DDS=OFF) runs scenarios in process only.
#include "discovery_server_command.hpp"
#include "distributed.hpp"
#include "security_command.hpp"

#include <cstdio>

#include "hil/cli/exit_codes.hpp"

namespace hil::tools {

bool distributed_available() { return false; }

std::string check_peers(const DistributedOptions&) { return ""; }

DistributedResult run_distributed(const runner::Scenario&, const DistributedOptions&, runner::Record&,
                                  const runner::RowSink&) {
  DistributedResult r;
  r.code = cli::kUsage;
  r.reason = "this build has no DDS (HIL_WITH_DDS=OFF): use --in-process";
  return r;
}

void add_discovery_server_command(cli::Program& hil) {
  hil.command("discovery-server", "a Fast DDS discovery server (needs a build with DDS)", [] {
    std::fprintf(stderr, "hil discovery-server: this build has no DDS (HIL_WITH_DDS=OFF)\n");
    return cli::kUsage;
  });
}

void add_security_command(cli::Program& hil) {
  hil.command("security", "the lab's DDS-Security keystore (needs a build with DDS)", [] {
    std::fprintf(stderr, "hil security: this build has no DDS (HIL_WITH_DDS=OFF)\n");
    return cli::kUsage;
  });
}

}  // namespace hil::tools
