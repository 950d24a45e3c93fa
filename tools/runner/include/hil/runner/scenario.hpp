// A whole run described by one scenario file: every process's parameters, read
// with the same loaders the processes use, so `hil run` refuses a bad file before
// it starts anything.
#pragma once

#include "hil/controller/gcmg_controller.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"
#include "hil/gateway/params.hpp"
#include "hil/plant/gcmg_plant.hpp"
#include "hil/runner/figures.hpp"
#include "hil/runner/health.hpp"

#include <string>

namespace hil::runner {

struct Scenario {
  std::string file;
  RunConfig run;
  dds::DdsConfig dds;
  plant::PlantParams plant;
  controller::ControllerParams controller;
  gateway::GatewayParams gateway;
  PaperCheck expect;  ///< the paper's figures this run should reproduce (may be empty)
  HealthExpectation health;  ///< expect.health: the episodes a fault-injection run must show
  /// Cross-process findings that do not refuse the file (a gateway that clamps what the
  /// controller may command), one line each, for hil run to print.
  std::vector<std::string> warnings;
};

/// Loads and checks a scenario; throws hil::config::ConfigError listing every problem.
Scenario loadScenario(const std::string& file);

}  // namespace hil::runner
