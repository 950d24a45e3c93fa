// hil-controller: attitude law and steering as a DDS process.
#include "controller_service.hpp"

#include "hil/controller/controller.hpp"

#include "hil/cli/program.hpp"
#include "hil/dds/app.hpp"
#include "hil/run/shutdown.hpp"

int main(int argc, char** argv) {
  hil::app::Args args;
  // --help, --version and a bad argument end here.
  if (const auto exit = hil::app::parse(argc, argv, "controller", args)) return *exit;
  hil::install_shutdown_handlers();
  hil::cli::leave(hil::cli::guarded("hil-controller", [&] {
    const auto doc = hil::app::load(args.config);
    if (!doc) return hil::cli::kConfigRefused;
    const auto run = hil::app::run_config(*doc, args);
    const auto dds = hil::app::dds_config(*doc, args);
    const auto params = hil::controller::loadControllerParams(doc->root(), run);
    doc->ignore_sections({"spacecraft", "initial", "plant", "gateway", "expect"});
    if (!hil::app::finish(*doc)) return hil::cli::kConfigRefused;

    const auto controller = hil::controller::make_controller(params);
    hil::dds::Participant participant(dds, {args.name, hil::dds::Role::kController}, run);
    hil::controller::ControllerService service(participant, *controller, run, args.peers);
    return service.run();
  }));
}
