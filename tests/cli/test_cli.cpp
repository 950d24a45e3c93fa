// Every executable's command line, run as a process: --help and --version exit 0, a bad
// command line exits kUsage (64, never 2, which means "a process failed") with one line
// on stderr naming what was wrong, `--opt=value` is the same as `--opt value`. And the
// exit-code table of the README is the one in hil/cli/exit_codes.hpp.
#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/runner/process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using hil::cli::kUsage;

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Result {
  int code = -1;
  std::string out, err;
};

/// Runs a command to completion (killed after 20 s), stdout and stderr captured.
Result run(const std::vector<std::string>& argv) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path();
  const std::string tag = "hil-test-cli-" + std::to_string(::getpid()) + "-" + std::to_string(++n);
  const fs::path out = dir / (tag + ".out"), err = dir / (tag + ".err");
  auto c = hil::runner::spawn(argv, tag, out.string(), err.string());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!hil::runner::poll(c)) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::vector<hil::runner::Child> v{c};
      hil::runner::terminate_all(v, 1.0);
      c = v[0];
      ADD_FAILURE() << argv[0] << " did not end within 20 s";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Result r{c.status, read_file(out), read_file(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

bool built(const std::string& exe) {
  std::stringstream ss(HIL_CLI_EXECUTABLES);
  std::string item;
  while (std::getline(ss, item, ','))
    if (item == exe) return true;
  return false;
}

/// One command line under test.
struct Command {
  std::string name;                 ///< as it names itself on stderr: "hil-plant", "hil run"
  std::string exe;                  ///< the executable in HIL_BIN_DIR
  std::vector<std::string> sub;     ///< subcommand words after the executable
  std::vector<std::string> valid;   ///< arguments that make the line valid (a missing file: it stops at loading)
  std::string value_opt;            ///< an option that takes a value ("" none)
  std::string number_opt;           ///< an option that takes a number ("" none)
  std::vector<std::string> equals;  ///< a valid line in --opt=value form, refused at loading (exit 1)
};

void PrintTo(const Command& c, std::ostream* os) { *os << c.name; }

const std::string kMissing = "/nonexistent/hil-test-cli.yaml";

const std::vector<Command>& commands() {
  static const std::vector<Command> c = {
      {"hil-plant", "hil-plant", {}, {"--config", kMissing}, "--clock", "", {"--config=" + kMissing, "--clock=realtime"}},
      {"hil-controller", "hil-controller", {}, {"--config", kMissing}, "--name", "", {"--config=" + kMissing, "--name=c2"}},
      {"hil-gateway", "hil-gateway", {}, {"--config", kMissing}, "--peers", "", {"--config=" + kMissing, "--peers=plant,gateway"}},
      {"hil run", "hil", {"run"}, {kMissing}, "--out", "--domain", {kMissing, "--domain=7", "--clock=lockstep"}},
      {"hil analyze", "hil", {"analyze"}, {kMissing}, "--theta-z-deg", "--theta-z-deg", {kMissing, "--theta-z-deg=1.5"}},
      {"hil-drive-sim", "hil-drive-sim", {}, {"--config", kMissing}, "--log", "--port", {"--config=" + kMissing, "--port=15999"}},
      // hil-bench's only argument is optional: a valid line would run the benchmark.
      {"hil-bench", "hil-bench", {}, {}, "", "", {}},
      {"hil-bench-modbus", "hil-bench-modbus", {}, {}, "--bin", "--cycles", {}},
  };
  return c;
}

class CommandLine : public ::testing::TestWithParam<Command> {
 protected:
  void SetUp() override {
    if (!built(GetParam().exe)) GTEST_SKIP() << GetParam().exe << " is not built in this configuration";
  }
  /// The executable, the subcommand, then `args`.
  static Result call(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {std::string(HIL_BIN_DIR) + "/" + GetParam().exe};
    argv.insert(argv.end(), GetParam().sub.begin(), GetParam().sub.end());
    argv.insert(argv.end(), args.begin(), args.end());
    return run(argv);
  }
  static std::vector<std::string> valid_and(std::vector<std::string> more) {
    std::vector<std::string> v = GetParam().valid;
    v.insert(v.end(), more.begin(), more.end());
    return v;
  }
};

/// A usage error: exit 64, nothing on stdout, one line "NAME: reason (NAME --help ...)"
/// on stderr that holds every string of `names`.
void expect_usage_error(const Result& r, const std::string& name, const std::vector<std::string>& names) {
  EXPECT_EQ(r.code, kUsage) << r.err;
  EXPECT_EQ(r.out, "");
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  EXPECT_EQ(r.err.rfind(name + ": ", 0), 0u) << r.err;
  for (const auto& s : names) EXPECT_NE(r.err.find(s), std::string::npos) << "'" << s << "' not in: " << r.err;
}

TEST_P(CommandLine, HelpPrintsUsageAndTheExitCodes) {
  const auto r = call({"--help"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("Usage: " + GetParam().name), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(hil::cli::exit_code_table()), std::string::npos) << r.out;
  // hil-bench --help prints help instead of running the benchmark.
  EXPECT_EQ(r.out.find("ns/call"), std::string::npos) << r.out;
  EXPECT_EQ(call({"-h"}).out, r.out);
}

TEST_P(CommandLine, UnknownOptionIsAUsageError) {
  expect_usage_error(call(valid_and({"--bogus"})), GetParam().name, {"--bogus"});
  // Named first, even when a required argument is missing because of it.
  expect_usage_error(call({"--bogus"}), GetParam().name, {"--bogus"});
}

TEST_P(CommandLine, MissingValueIsAUsageError) {
  if (GetParam().value_opt.empty()) GTEST_SKIP() << "no option with a value";
  expect_usage_error(call(valid_and({GetParam().value_opt})), GetParam().name, {GetParam().value_opt});
}

TEST_P(CommandLine, MissingRequiredArgumentIsAUsageError) {
  if (GetParam().valid.empty()) GTEST_SKIP() << "nothing required";
  expect_usage_error(call({}), GetParam().name, {"required"});
}

TEST_P(CommandLine, BadNumberIsAUsageErrorNotZero) {
  const auto& c = GetParam();
  if (c.number_opt.empty()) {
    // No number to give: --domain is not an option of it, and says so.
    expect_usage_error(call(valid_and({"--domain", "abc"})), c.name, {"--domain"});
    return;
  }
  for (const std::string bad : {"abc", "7x", "1e999", ""})
    expect_usage_error(call(valid_and({c.number_opt, bad})), c.name, {c.number_opt, "'" + bad + "'"});
  // The same in --opt=value form: the value after '=' is the one refused.
  expect_usage_error(call(valid_and({c.number_opt + "=abc"})), c.name, {c.number_opt, "'abc'"});
}

TEST_P(CommandLine, EqualsFormIsParsedLikeTheSpacedForm) {
  if (GetParam().equals.empty()) GTEST_SKIP() << "no option with a value";
  // Parsing succeeds and the process stops at loading the (missing) file: configuration refused.
  const auto r = call(GetParam().equals);
  EXPECT_EQ(r.code, hil::cli::kConfigRefused) << r.err;
  EXPECT_NE(r.err.find(kMissing), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Executables, CommandLine, ::testing::ValuesIn(commands()),
                         [](const ::testing::TestParamInfo<Command>& i) {
                           std::string n = i.param.name;
                           for (auto& ch : n)
                             if (ch == ' ' || ch == '-') ch = '_';
                           return n;
                         });

/// --version of each executable (subcommands have none of their own).
TEST(Version, NamesTheProgramTheVersionAndTheCommit) {
  for (const std::string exe : {"hil", "hil-plant", "hil-controller", "hil-gateway", "hil-drive-sim", "hil-bench"}) {
    if (!built(exe)) continue;
    const auto r = run({std::string(HIL_BIN_DIR) + "/" + exe, "--version"});
    EXPECT_EQ(r.code, 0) << exe << ": " << r.err;
    EXPECT_EQ(r.err, "");
    // The same build, the same commit as this test.
    EXPECT_EQ(r.out, hil::cli::version_line(exe) + "\n");
  }
  const std::string v = hil::cli::version();
  // "0.1.0 (git 39d224f)", "(git 39d224f-dirty)" or "(git unknown)" outside git.
  EXPECT_TRUE(v.find(" (git ") != std::string::npos && v.back() == ')') << v;
  const std::string commit = v.substr(v.find("(git ") + 5, v.size() - v.find("(git ") - 6);
  const bool hex = commit.size() >= 7 && commit.find_first_not_of("0123456789abcdef") >= 7;
  EXPECT_TRUE(commit == "unknown" || hex) << v;
}

TEST(Hil, ASubcommandIsRequiredAndAnUnknownOneIsNamed) {
  const std::string hil = std::string(HIL_BIN_DIR) + "/hil";
  expect_usage_error(run({hil}), "hil", {"subcommand"});
  expect_usage_error(run({hil, "simulate"}), "hil", {"simulate"});
  const auto help = run({hil, "--help"});
  EXPECT_NE(help.out.find("run"), std::string::npos);
  EXPECT_NE(help.out.find("analyze"), std::string::npos);
}

TEST(Hil, AnalyzeTakesNegativeAnglesInEqualsForm) {
  const auto r = run({std::string(HIL_BIN_DIR) + "/hil", "analyze", std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml",
                      "--gimbal-deg=-90,0,90,0", "--theta-z-deg", "-5", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["gimbal_deg"], nlohmann::json::parse("[-90, 0, 90, 0]"));
  EXPECT_EQ(j["theta_z_deg"].get<double>(), -5.0);
  // A wrong count is the user's command line, not the scenario.
  const auto wrong = run({std::string(HIL_BIN_DIR) + "/hil", "analyze",
                          std::string(HIL_SOURCE_DIR) + "/scenarios/gcmg_roll90.yaml", "--gimbal-deg", "1,2,3"});
  EXPECT_EQ(wrong.code, kUsage) << wrong.err;
  EXPECT_NE(wrong.err.find("needs 4 angles"), std::string::npos) << wrong.err;
}

TEST(ExitCodes, AreDistinctAndIncreasingAndUsageIsNotAFailure) {
  std::set<int> seen;
  int last = -1;
  for (const auto& e : hil::cli::kExitCodes) {
    EXPECT_GT(e.code, last) << e.meaning;
    EXPECT_TRUE(seen.insert(e.code).second) << e.code;
    EXPECT_GE(e.code, 0);
    EXPECT_LE(e.code, 255);
    last = e.code;
  }
  EXPECT_EQ(seen.size(), 9u);
  EXPECT_NE(hil::cli::kUsage, hil::cli::kProcessFailed);
  EXPECT_EQ(hil::cli::kDone, 0);
  EXPECT_EQ(hil::cli::kUsage, 64);         // sysexits.h EX_USAGE
  EXPECT_EQ(hil::cli::kInterrupted, 130);  // what a shell reports for SIGINT
}

TEST(ExitCodes, TheReadmeTableIsTheHeadersTable) {
  const std::string readme = read_file(std::string(HIL_SOURCE_DIR) + "/README.md");
  const std::string table = hil::cli::exit_code_table(hil::cli::TableStyle::kMarkdown);
  EXPECT_NE(readme.find(table), std::string::npos)
      << "README.md lacks the exit-code table of services/cli/include/hil/cli/exit_codes.hpp; paste:\n"
      << table;
}

}  // namespace
