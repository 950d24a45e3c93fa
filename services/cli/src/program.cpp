#include "hil/cli/program.hpp"

#include "hil/run/partition.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

namespace hil::cli {

namespace {

// Every app and subcommand ends its --help with the exit codes.
void setup(CLI::App& app) { app.footer(exit_code_table(TableStyle::kText)); }

// "hil run" when the error is in `hil run`'s arguments: the deepest chosen subcommand.
std::string chosen_path(const CLI::App& app) {
  std::string path = app.get_name();
  const CLI::App* at = &app;
  for (;;) {
    const auto subs = at->get_subcommands();
    if (subs.empty()) return path;
    at = subs.front();
    path += " " + at->get_name();
  }
}

// One line: CLI11's messages are one sentence, but a list of extras may hold newlines.
std::string one_line(std::string s) {
  for (auto& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace

Program::Program(const std::string& name, const std::string& description) : app_(description, name) {
  app_.set_help_flag("-h,--help", "print this help and exit");  // subcommands inherit it
  setup(app_);
  app_.set_version_flag("--version", version_line(name), "print the version and the git commit, then exit");
}

CLI::App& Program::command(const std::string& name, const std::string& description, std::function<int()> action) {
  CLI::App* sub = app_.add_subcommand(name, description);
  setup(*sub);
  commands_.emplace_back(sub, std::move(action));
  app_.require_subcommand(1);
  return *sub;
}

std::optional<int> Program::parse(int argc, const char* const* argv) {
  try {
    app_.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::CallForHelp&) {
    std::cout << app_.help();
    return kDone;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app_.help("", CLI::AppFormatMode::All);
    return kDone;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << std::endl;
    return kDone;
  } catch (const CLI::ParseError& e) {
    // An unknown argument is named first: it is why a required one seems missing
    // (`--conifg x` reports --conifg, not "--config is required").
    auto extras = app_.remaining(true);
    std::reverse(extras.begin(), extras.end());  // ExtrasError lists them last first
    const std::string reason = extras.empty() ? e.what() : CLI::ExtrasError(extras).what();
    const std::string who = chosen_path(app_);
    std::cerr << who << ": " << one_line(reason) << " (" << who << " --help for usage)" << std::endl;
    return kUsage;
  }
}

int Program::run(int argc, const char* const* argv) {
  if (const auto exit = parse(argc, argv)) return *exit;
  for (const auto& [sub, action] : commands_)
    if (sub->parsed()) return guarded(chosen_path(app_), action);
  // require_subcommand makes this unreachable; a program without commands has nothing to run.
  std::cerr << app_.get_name() << ": nothing to run" << std::endl;
  return kUsage;
}

int guarded(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << std::endl;
    return kConfigRefused;
  }
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
          return "expected a finite number, found '" + s + "'";
        return {};
      },
      "");
}

CLI::Validator integer_in(long min, long max) {
  return CLI::Validator(
      [min, max](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || v < min || v > max)
          return "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "], found '" + s +
                 "'";
        return {};
      },
      "");
}

CLI::Validator one_of(std::vector<std::string> allowed) {
  return CLI::Validator(
      [allowed](std::string& s) -> std::string {
        for (const auto& a : allowed)
          if (s == a) return {};
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
        return "expected one of " + list + ", found '" + s + "'";
      },
      "");
}

CLI::Validator partition_name() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const std::string why = hil::dds::partition_problem(s);
        return why.empty() ? std::string() : "expected " + why;
      },
      "");
}

void leave(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);
}

}  // namespace hil::cli
