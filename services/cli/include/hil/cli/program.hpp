// What every hil executable shares on its command line: CLI11 set up the same way
// (--help, --version, the exit-code table under the help), one error style for a bad
// argument (one line on stderr, exit kUsage), subcommands that each register themselves,
// and a guard that turns an escaping exception into a one-line reason.
//
//   int main(int argc, char** argv) {
//     hil::cli::Program p("hil-drive-sim", "emulated CiA 402 drives over Modbus");
//     std::string config;
//     p.app().add_option("--config", config, "scenario file")->required();
//     if (const auto exit = p.parse(argc, argv)) return *exit;  // --help, --version, bad argument
//     ...
//   }
#pragma once

#include "hil/cli/exit_codes.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hil::cli {

/// "0.1.0 (git 39d224f)": the CMake project version and the git commit of the build
/// ("unknown" when built outside git; "-dirty" when the tree had uncommitted changes).
std::string version();
/// "hil-plant 0.1.0 (git 39d224f)", what --version prints.
std::string version_line(const std::string& program);

/// One executable's command line.
class Program {
 public:
  /// `name` is the executable's name ("hil-plant"), `description` one line of what it is.
  Program(const std::string& name, const std::string& description);
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  /// The CLI11 app, to add options and flags to.
  CLI::App& app() { return app_; }

  /// A subcommand (`hil run`): its options go on the returned app; `action` runs when
  /// it is chosen and returns the exit code. With subcommands, one must be chosen.
  CLI::App& command(const std::string& name, const std::string& description, std::function<int()> action);

  /// Parses argv. nullopt: go on. Otherwise the code to exit with at once: kDone after
  /// --help (printed to stdout) or --version, kUsage after a bad argument (one line
  /// "NAME: reason (NAME --help)" on stderr).
  std::optional<int> parse(int argc, const char* const* argv);

  /// parse(), then the chosen subcommand's action, guarded (see guarded()).
  int run(int argc, const char* const* argv);

 private:
  CLI::App app_;
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands_;
};

/// Runs a process body; an exception escaping it (a core refusing its parameters, DDS
/// refusing to start) is printed as "PROGRAM: what" and exits kConfigRefused instead
/// of aborting.
int guarded(const std::string& program, const std::function<int()>& body);

/// Ends the process with `code` once its work is done and its DDS participants are
/// deleted (their last samples acknowledged, their leaving announced): stdout and stderr
/// are flushed and static destructors are skipped, because Fast DDS 2.9's factory
/// destructor sleeps 100 ms at every exit (docs/fastdds.md#exit).
[[noreturn]] void leave(int code);

// Checks for option values, worded as configuration refusals are ("--domain: expected
// an integer in [0, 232], found 'abc'"). They add nothing to the option's type name in
// --help: say the range in the option's description.
/// A finite number ("nan", "inf" and "1e999" refused).
CLI::Validator finite_number();
/// A whole number in [min, max] ("abc", "1.5" and "7x" refused).
CLI::Validator integer_in(long min, long max);
/// One of `allowed` ("expected one of lockstep | realtime, found 'rt'").
CLI::Validator one_of(std::vector<std::string> allowed);
/// A DDS partition name without wildcards (hil/run/partition.hpp).
CLI::Validator partition_name();

}  // namespace hil::cli
