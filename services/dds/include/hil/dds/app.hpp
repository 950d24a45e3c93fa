// What every hil service shares: command line and configuration loading with a
// readable refusal.
#pragma once

#include "hil/config/config.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hil::app {

struct Args {
  std::string config;               ///< --config FILE (scenario or per-process file)
  std::string name;                 ///< --name NAME (process name on the heartbeat topic)
  std::vector<std::string> peers;   ///< --peers a,b,c: processes taking part in the run
  std::string clock;                ///< --clock lockstep|realtime: overrides run.clock
  std::string partition;            ///< --partition NAME: overrides dds.partition (hil run gives each run its own)
};

/// Parses `--config FILE [--name NAME] [--peers plant,controller,gateway] [--clock MODE]`
/// (and --help, --version) of the service `hil-<default_name>` into `args`.
/// nullopt: go on. Otherwise the exit code to return at once: hil::cli::kDone after
/// --help or --version, hil::cli::kUsage after a bad argument (the reason on stderr).
std::optional<int> parse(int argc, const char* const* argv, const std::string& default_name, Args& args);

/// Loads a configuration file; on refusal prints every issue and returns nullopt
/// (exit hil::cli::kConfigRefused).
std::optional<hil::config::Document> load(const std::string& file);
/// The `run` section with the command line's --clock applied.
RunConfig run_config(const hil::config::Document& doc, const Args& args);
/// The `dds` section with the command line's --partition applied; with dds.security the
/// identity defaults to --name and its keystore files are checked (issues on the document).
dds::DdsConfig dds_config(const hil::config::Document& doc, const Args& args);
/// Finishes a document (unknown keys); on refusal prints every issue and returns false
/// (exit hil::cli::kConfigRefused).
bool finish(const hil::config::Document& doc);

}  // namespace hil::app
