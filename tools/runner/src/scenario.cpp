#include "hil/runner/scenario.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/backends.hpp"

namespace hil::runner {

Scenario loadScenario(const std::string& file) {
  const auto doc = hil::config::Document::load(file);
  Scenario s;
  s.file = file;
  s.run = loadRunConfig(doc.root());
  s.dds = dds::loadDdsConfig(doc.root());
  s.plant = plant::loadPlantParams(doc.root());
  s.controller = controller::loadControllerParams(doc.root());
  s.gateway = gateway::loadGatewayParams(doc.root());
  s.expect = loadPaperCheck(doc.root());
  doc.finish();
  return s;
}

}  // namespace hil::runner
