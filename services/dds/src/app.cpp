#include "hil/dds/app.hpp"

#include "hil/cli/program.hpp"

#include <iostream>
#include <sstream>

namespace hil::app {

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

std::optional<int> parse(int argc, const char* const* argv, const std::string& default_name, Args& a) {
  hil::cli::Program p("hil-" + default_name, "hil-" + default_name + ": the " + default_name +
                                                  " of a run as a DDS process, configured by a scenario-shaped YAML file");
  auto& app = p.app();
  a.name = default_name;
  a.peers = {"plant", "controller", "gateway"};
  app.add_option("--config", a.config, "scenario or per-process YAML file")->required()->type_name("FILE");
  app.add_option("--name", a.name, "process name on the heartbeat topic")->capture_default_str()->type_name("NAME");
  app.add_option_function<std::string>(
         "--peers", [&a](const std::string& v) { a.peers = split(v); },
         "processes of the run, matched before the first step (default plant,controller,gateway)")
      ->type_name("LIST");
  app.add_option("--partition", a.partition, "overrides dds.partition (hil run gives each run its own)")
      ->check(hil::cli::partition_name())
      ->type_name("NAME");
  app.add_option("--clock", a.clock, "overrides run.clock")
      ->check(hil::cli::one_of({"lockstep", "realtime"}))
      ->type_name("lockstep|realtime");
  app.footer("environment: HIL_DOMAIN_ID overrides dds.domain_id\n\n" + hil::cli::exit_code_table());
  return p.parse(argc, argv);
}

std::optional<hil::config::Document> load(const std::string& file) {
  try {
    return hil::config::Document::load(file);
  } catch (const hil::config::ConfigError& e) {
    std::cerr << e.what() << std::endl;
    return std::nullopt;
  }
}

RunConfig run_config(const hil::config::Document& doc, const Args& args) {
  RunConfig r = loadRunConfig(doc.root());
  if (!args.clock.empty()) r.clock = args.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  return r;
}

dds::DdsConfig dds_config(const hil::config::Document& doc, const Args& args) {
  dds::DdsConfig d = dds::loadDdsConfig(doc.root());
  if (!args.partition.empty()) d.partition = args.partition;
  // One file serves the three processes of a run: each is the identity of its own name
  // unless the file names one. Checked now, before any sample flows.
  if (d.security.given && d.security.identity.empty()) d.security.identity = args.name;
  config::record(doc.root(), dds::security_issues(d.security, d.security.identity));
  return d;
}

bool finish(const hil::config::Document& doc) {
  try {
    doc.finish();
    return true;
  } catch (const hil::config::ConfigError& e) {
    std::cerr << e.what() << std::endl;
    return false;
  }
}

}  // namespace hil::app
