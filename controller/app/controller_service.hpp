// hil-controller's DDS wiring: answers each PlantState with an ActuatorCommand and
// a ControllerStatus; takes AttitudeTarget commands from operators at any time.
#pragma once

#include "hil/controller/controller.hpp"
#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"
#include "hil/run/run_config.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hil::controller {

class ControllerService {
 public:
  ControllerService(dds::Participant& p, Controller& ctrl, const RunConfig& run,
                    std::vector<std::string> peers);
  ~ControllerService();
  /// 0 run finished, 2 the plant failed or fell silent, 130 signal.
  int run();

  struct Endpoints;
  class Inputs;

 private:
  int run_realtime(Inputs& in, dds::Service& svc);

  dds::Participant& p_;
  Controller& ctrl_;
  RunConfig run_;
  std::vector<std::string> peers_;
};

}  // namespace hil::controller
