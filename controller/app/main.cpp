// hil-controller: attitude law and steering as a DDS process.
#include "controller_service.hpp"

#include "hil/controller/controller.hpp"

#include "hil/dds/app.hpp"
#include "hil/run/shutdown.hpp"

int main(int argc, char** argv) {
  hil::install_shutdown_handlers();
  const auto args = hil::app::parse(argc, argv, "controller");
  return hil::app::guarded("controller", [&] {
    const auto doc = hil::app::load(args.config);
    const auto run = hil::app::run_config(doc, args);
    const auto dds = hil::dds::loadDdsConfig(doc.root());
    const auto params = hil::controller::loadControllerParams(doc.root(), run);
    doc.ignore_sections({"spacecraft", "initial", "plant", "gateway", "expect"});
    hil::app::finish(doc);

    const auto controller = hil::controller::make_controller(params);
    hil::dds::Participant participant(dds, args.name);
    hil::controller::ControllerService service(participant, *controller, run, args.peers);
    return service.run();
  });
}
