#include "hil/params/catalog.hpp"

#include "hil/controller/params.hpp"
#include "hil/core/cluster.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/plant/plant.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"
#include "hil/runner/figures.hpp"

#include <set>

namespace hil::params {

namespace {

template <class P>
std::vector<config::Row> rows(void (*visit)(config::Visitor&, P&), const P& p) {
  return config::describe(visit, p);
}

// The gateway's tables: its section, then one per backend (gateway.sim, gateway.modbus).
std::vector<std::string> gateway_sections() {
  std::vector<std::string> out = {"gateway"};
  for (const auto& name : gateway::backends().names()) out.push_back("gateway." + name);
  return out;
}

bool under(const std::string& path, const std::string& section) {
  return path.compare(0, section.size() + 1, section + ".") == 0;
}

}  // namespace

const std::vector<DeclarationSet>& declaration_sets() {
  static const std::vector<DeclarationSet> sets = {
      {"run", {"run"}, [] { return rows(hil::visit, RunConfig{}); },
       [](const config::Node& root) { return rows(hil::visit, loadRunConfig(root)); }},
      {"dds", {"dds"}, [] { return rows(dds::visit, dds::DdsConfig{}); },
       [](const config::Node& root) { return rows(dds::visit, dds::loadDdsConfig(root)); }},
      {"cluster", {"cluster"}, [] { return rows(core::visit, core::ClusterParams{}); },
       [](const config::Node& root) { return rows(core::visit, core::loadClusterParams(root)); }},
      {"plant", {"spacecraft", "initial", "plant"}, [] { return rows(plant::visit, plant::PlantParams{}); },
       [](const config::Node& root) {
         return rows(plant::visit, plant::loadPlantParams(root, loadRunConfig(root)));
       }},
      {"controller", {"controller"}, [] { return rows(controller::visit, controller::ControllerParams{}); },
       [](const config::Node& root) {
         return rows(controller::visit, controller::loadControllerParams(root, loadRunConfig(root)));
       }},
      {"expect", {"expect"}, [] { return rows(runner::visit, runner::PaperCheck{}); },
       [](const config::Node& root) { return rows(runner::visit, runner::loadPaperCheck(root)); }},
      {"gateway", gateway_sections(), [] { return rows(gateway::visit, gateway::GatewayParams{}); },
       [](const config::Node& root) {
         return rows(gateway::visit, gateway::loadGatewayParams(root, loadRunConfig(root)));
       }},
  };
  return sets;
}

std::vector<std::string> table_sections() {
  std::vector<std::string> out;
  for (const auto& s : declaration_sets()) out.insert(out.end(), s.sections.begin(), s.sections.end());
  return out;
}

std::string readme_block(const std::string& section) {
  std::vector<config::Row> all;
  std::set<std::string> seen;  // a key two structs declare (spacecraft.inertia_kgm2) is listed once
  // A section with tables of its own inside (gateway.sim in gateway) leaves their keys to them.
  std::vector<std::string> inner;
  for (const auto& t : table_sections())
    if (under(t, section)) inner.push_back(t);
  for (const auto& s : declaration_sets())
    for (const auto& r : s.defaults()) {
      bool elsewhere = false;
      for (const auto& t : inner) elsewhere = elsewhere || under(r.path, t);
      if (!elsewhere && seen.insert(r.path).second) all.push_back(r);
    }
  return "<!-- keys:" + section + " -->\n" + config::markdown_table(all, section) + "<!-- /keys:" + section + " -->";
}

std::string update_readme(const std::string& text, std::vector<std::string>& problems) {
  std::string out = text;
  const std::size_t before = problems.size();
  std::size_t from = 0;
  for (const auto& section : table_sections()) {
    const std::string open = "<!-- keys:" + section + " -->", close = "<!-- /keys:" + section + " -->";
    const std::size_t a = out.find(open, from);
    const std::size_t b = a == std::string::npos ? a : out.find(close, a);
    if (a == std::string::npos || b == std::string::npos) {
      problems.push_back("no " + open + " ... " + close + " block (after the previous section's)");
      continue;
    }
    const std::string block = readme_block(section);
    out.replace(a, b + close.size() - a, block);
    from = a + block.size();
  }
  return problems.size() == before ? out : text;
}

}  // namespace hil::params
