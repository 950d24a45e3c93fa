// hil-plant: the spacecraft plant (any model of hil::plant::make_plant) as a DDS process.
#include "plant_service.hpp"

#include "hil/cli/program.hpp"
#include "hil/dds/app.hpp"
#include "hil/run/shutdown.hpp"

int main(int argc, char** argv) {
  hil::app::Args args;
  // --help, --version and a bad argument end here.
  if (const auto exit = hil::app::parse(argc, argv, "plant", args)) return *exit;
  hil::install_shutdown_handlers();
  hil::cli::leave(hil::cli::guarded("hil-plant", [&] {
    const auto doc = hil::app::load(args.config);
    if (!doc) return hil::cli::kConfigRefused;
    const auto run = hil::app::run_config(*doc, args);
    const auto dds = hil::app::dds_config(*doc, args);
    const auto params = hil::plant::loadPlantParams(doc->root(), run);
    doc->ignore_sections({"controller", "gateway", "expect"});
    if (!hil::app::finish(*doc)) return hil::cli::kConfigRefused;

    const auto plant = hil::plant::make_plant(params);
    hil::dds::Participant participant(dds, {args.name, hil::dds::Role::kPlant}, run);
    hil::plant::PlantService service(participant, *plant, run, args.peers);
    return service.run();
  }));
}
