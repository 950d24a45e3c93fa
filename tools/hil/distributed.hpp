// `hil run` across processes: starts hil-plant, hil-controller and hil-gateway, records
// what they publish and returns the record. Needs DDS; a build without it refuses.
#pragma once

#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

#include <string>

namespace hil::tools {

struct DistributedOptions {
  std::string bin_dir;         ///< where hil-plant, hil-controller, hil-gateway are
  int domain = -1;             ///< DDS domain (-1: the scenario's)
  std::string clock;           ///< overrides run.clock of every process ("" = the scenario's)
  bool reverse_start = false;  ///< start gateway, controller, plant in that order
};

/// True when this build can run processes over DDS.
bool distributed_available();

/// Runs the scenario through the three processes; fills `rec`. Returns the exit code
/// (cli::kDone, cli::kProcessFailed, cli::kInterrupted).
int run_distributed(const runner::Scenario& sc, const DistributedOptions& o, runner::Record& rec);

}  // namespace hil::tools
