#include "hil/runner/scenario.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/backends.hpp"

#include <sstream>

namespace hil::runner {

namespace {

std::string deg_s(double rad_s) {
  std::ostringstream os;
  os << rad_s * 180.0 / 3.14159265358979323846 << " deg/s";
  return os.str();
}

// One file holds every process's section, so what one process accepts can be checked
// against what another sends: the controller's gimbal rates are bounded by
// controller.gimbal_rate_max_deg_s (P1 eq. 87) and its stepper rate by
// stepper_rate_max_deg_s; a gateway with lower drive limits would reject (or clamp) its
// commands at run time. Rejecting gateways refuse the file; clamping ones warn.
void check_across(Scenario& s, const config::Node& root) {
  const auto& g = s.gateway;
  const auto& c = s.controller;
  const bool reject = g.over_limit == gateway::OverLimitPolicy::kReject;
  auto finding = [&](const std::string& key, double limit, const std::string& ckey, double wanted) {
    const std::string expected = "at least " + ckey + " = " + deg_s(wanted) + " (the controller commands up to it)";
    if (reject)
      root.fail(key, expected, deg_s(limit));
    else
      s.warnings.push_back(s.file + ": " + key + " " + deg_s(limit) + " is below " + ckey + " " + deg_s(wanted) +
                           ": the gateway will clamp the controller's commands (over_limit: clamp)");
  };
  if (g.gimbal_mode == gateway::GimbalMode::kRate && g.count == c.cluster.count) {
    for (int i = 0; i < g.count; ++i) {
      const double limit = g.drive(i).rate_max;
      if (limit >= c.gimbal_rate_max * (1.0 - 1e-12)) continue;
      const std::string key =
          g.gimbal_drives.empty() ? "gateway.gimbal.rate_max_deg_s" : "gateway.gimbal_drives[" + std::to_string(i) + "].rate_max_deg_s";
      finding(key, limit, "controller.gimbal_rate_max_deg_s", c.gimbal_rate_max);
      if (g.gimbal_drives.empty()) break;  // one key for every drive: named once
    }
  }
  if (c.cluster.has_stepper() && g.stepper.rate_max < c.stepper_rate_max * (1.0 - 1e-12))
    finding("gateway.stepper.rate_max_deg_s", g.stepper.rate_max, "controller.stepper_rate_max_deg_s", c.stepper_rate_max);
}

}  // namespace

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
  if (doc.issues().empty()) check_across(s, doc.root());
  doc.finish();
  return s;
}

}  // namespace hil::runner
