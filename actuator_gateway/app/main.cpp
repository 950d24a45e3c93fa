// hil-gateway: the actuator gateway (command checks, watchdog, drives) as a DDS process.
#include "gateway_service.hpp"

#include "hil/cli/program.hpp"
#include "hil/dds/app.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/run/shutdown.hpp"

int main(int argc, char** argv) {
  hil::app::Args args;
  // --help, --version and a bad argument end here.
  if (const auto exit = hil::app::parse(argc, argv, "gateway", args)) return *exit;
  hil::install_shutdown_handlers();
  hil::cli::leave(hil::cli::guarded("hil-gateway", [&] {
    const auto doc = hil::app::load(args.config);
    if (!doc) return hil::cli::kConfigRefused;
    const auto run = hil::app::run_config(*doc, args);
    const auto dds = hil::app::dds_config(*doc, args);
    // run carries --clock: lockstep drives move with each command, realtime ones on their own clock.
    const auto params = hil::gateway::loadGatewayParams(doc->root(), run);
    // The plant and controller check the cluster section; the gateway reads only its size.
    doc->ignore_sections({"cluster", "spacecraft", "plant", "controller", "expect"});
    if (!hil::app::finish(*doc)) return hil::cli::kConfigRefused;

    auto gateway = hil::gateway::make_gateway(params);
    hil::dds::Participant participant(dds, {args.name, hil::dds::Role::kGateway}, run);
    hil::gateway::GatewayService service(participant, gateway, run, args.peers);
    return service.run();
  }));
}
