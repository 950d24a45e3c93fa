#include "hil/runner/scenario.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/backends.hpp"

namespace hil::runner {

Scenario loadScenario(const std::string& file) {
  const auto doc = hil::config::Document::load(file);
  Scenario s;
  s.file = file;
  s.run = loadRunConfig(doc.root());  // read once, passed to every loader
  s.dds = dds::loadDdsConfig(doc.root());
  s.plant = plant::loadPlantParams(doc.root(), s.run);
  s.controller = controller::loadControllerParams(doc.root(), s.run);
  s.gateway = gateway::loadGatewayParams(doc.root(), s.run);
  s.expect = loadPaperCheck(doc.root());
  s.health = loadHealthExpectation(doc.root());
  doc.finish();
  return s;
}

}  // namespace hil::runner
