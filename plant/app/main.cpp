// hil-plant: the spacecraft plant (any model of hil::plant::make_plant) as a DDS process.
#include "plant_service.hpp"

#include "hil/dds/app.hpp"
#include "hil/run/shutdown.hpp"

int main(int argc, char** argv) {
  hil::install_shutdown_handlers();
  const auto args = hil::app::parse(argc, argv, "plant");
  return hil::app::guarded("plant", [&] {
    const auto doc = hil::app::load(args.config);
    const auto run = hil::app::run_config(doc, args);
    const auto dds = hil::dds::loadDdsConfig(doc.root());
    const auto params = hil::plant::loadPlantParams(doc.root(), run);
    doc.ignore_sections({"controller", "gateway", "expect"});
    hil::app::finish(doc);

    const auto plant = hil::plant::make_plant(params);
    hil::dds::Participant participant(dds, args.name);
    hil::plant::PlantService service(participant, *plant, run, args.peers);
    return service.run();
  });
}
