// hil-gateway's DDS wiring: validates each ActuatorCommand in the gateway core and
// publishes what the drives achieved; hands emergency stops to the core and puts
// SAFE causes and rejection counts on the health topic. The core owns safety; this
// only moves samples.
#pragma once

#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"
#include "hil/run/run_config.hpp"
#include "hil/gateway/gateway.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hil::gateway {

class GatewayService {
 public:
  GatewayService(dds::Participant& p, Gateway& gw, const RunConfig& run, std::vector<std::string> peers);
  ~GatewayService();
  /// 0 run finished, 2 the plant failed or fell silent, 130 signal.
  int run();

  struct Endpoints;
  class Io;

 private:
  int run_realtime(Io& io, dds::Service& svc);

  dds::Participant& p_;
  Gateway& gw_;
  RunConfig run_;
  std::vector<std::string> peers_;
};

}  // namespace hil::gateway
