// hil-plant's DDS wiring: publishes PlantState, integrates on the ActuatorState it
// receives. In lockstep the plant is the clock; in realtime it runs at dt on the
// wall clock holding the latest actuator state.
#pragma once

#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"
#include "hil/run/run_config.hpp"
#include "hil/plant/plant.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hil::plant {

class PlantService {
 public:
  PlantService(dds::Participant& p, Plant& plant, const RunConfig& run,
               std::vector<std::string> peers);
  ~PlantService();
  /// Runs to the end of the scenario. 0 done, 2 a peer failed or fell silent, 130 signal.
  int run();

  struct Endpoints;

 private:
  int run_lockstep(dds::Service& svc);
  int run_realtime(dds::Service& svc);

  dds::Participant& p_;
  Plant& plant_;
  RunConfig run_;
  std::vector<std::string> peers_;
  std::unique_ptr<Endpoints> ep_;
};

}  // namespace hil::plant
