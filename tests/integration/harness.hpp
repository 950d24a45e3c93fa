// Shared helpers of the multi-process tests: run the real executables as separate
// processes on a test-private DDS domain, with their output captured in files.
#pragma once

#include "hil/runner/process.hpp"

#include "../support/test_domain.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <chrono>
#include <regex>
#include <signal.h>
#include <sys/wait.h>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace hil::test {

inline std::string bin(const std::string& exe) { return std::string(HIL_BIN_DIR) + "/" + exe; }
inline std::string source(const std::string& rel) { return std::string(HIL_SOURCE_DIR) + "/" + rel; }

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A fresh directory under the system temp dir, removed with the object.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "hil-test-XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

/// A scenario (P1's unless `base`) with text replacements applied (each `from` must occur once).
inline std::string write_scenario(const TempDir& dir, const std::string& name,
                                  const std::vector<std::pair<std::string, std::string>>& edits,
                                  const std::string& base = source("scenarios/gcmg_roll90.yaml")) {
  std::string text = read_file(base);
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "scenario has no '" << from << "'";
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string file = dir / name;
  std::ofstream(file) << text;
  return file;
}

struct Result {
  int code = -1;
  std::string out, err;
  bool timed_out = false;
};

namespace detail {
inline std::vector<pid_t>& started_by_test() {
  static std::vector<pid_t> pids;
  return pids;
}
// A test that fails an ASSERT returns before it stops its processes. They would go on
// running on the test's DDS domain, which the allocator hands to a later test, and fail
// that one ("another controller is on domain 100"). So every process a test started
// and left running ends with the test: SIGTERM (a hil run ends its own processes), then
// SIGKILL. waitpid tells a running child (0) from one the test already reaped (-1),
// so no other process is ever signalled.
struct EndLeftoverProcesses : ::testing::EmptyTestEventListener {
  void OnTestEnd(const ::testing::TestInfo&) override {
    std::vector<pid_t> running;
    for (pid_t p : started_by_test())
      if (::waitpid(p, nullptr, WNOHANG) == 0) running.push_back(p);
    started_by_test().clear();
    for (pid_t p : running) ::kill(p, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    for (pid_t p : running) {
      while (::waitpid(p, nullptr, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() > deadline) {
          ::kill(p, SIGKILL);
          ::waitpid(p, nullptr, 0);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
};
inline const bool end_leftover_processes = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new EndLeftoverProcesses);
  return true;
}();
}  // namespace detail

/// Starts a process with output in files under `dir`; one still running when the test
/// ends is ended then (detail::EndLeftoverProcesses).
inline runner::Child start(const TempDir& dir, const std::vector<std::string>& argv, const std::string& tag) {
  runner::Child c = runner::spawn(argv, tag, dir / (tag + ".out"), dir / (tag + ".err"));
  if (c.pid > 0) detail::started_by_test().push_back(c.pid);
  return c;
}

/// Waits for a started process (killing it after `timeout_s`).
inline Result wait(const TempDir& dir, runner::Child& c, const std::string& tag, double timeout_s) {
  Result r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!runner::poll(c)) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::vector<runner::Child> v{c};
      runner::terminate_all(v, 1.0);
      c = v[0];
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  r.code = c.status;
  r.out = read_file(dir / (tag + ".out"));
  r.err = read_file(dir / (tag + ".err"));
  return r;
}

/// hil-plant, hil-controller and hil-gateway, each from `file`, on `domain` (HIL_DOMAIN_ID
/// set for them only); output in pl, ct and gw (.out, .err) under `dir`.
inline std::vector<runner::Child> start_bench(const TempDir& dir, const std::string& file, const TestDomain& domain) {
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  std::vector<runner::Child> procs = {start(dir, {bin("hil-plant"), "--config", file}, "pl"),
                                      start(dir, {bin("hil-controller"), "--config", file}, "ct"),
                                      start(dir, {bin("hil-gateway"), "--config", file}, "gw")};
  ::unsetenv("HIL_DOMAIN_ID");
  return procs;
}

/// Runs a command to completion.
inline Result run(const TempDir& dir, const std::vector<std::string>& argv, double timeout_s,
                  const std::string& tag = "cmd") {
  auto c = start(dir, argv, tag);
  return wait(dir, c, tag, timeout_s);
}

/// The pids `hil run`'s stderr names ("started hil-plant (pid 12) ...").
inline std::vector<pid_t> started_pids(const std::string& err) {
  std::vector<pid_t> pids;
  const std::regex re("\\(pid ([0-9]+)\\)");
  for (std::sregex_iterator it(err.begin(), err.end(), re), end; it != end; ++it)
    pids.push_back(static_cast<pid_t>(std::stol((*it)[1])));
  return pids;
}

inline bool alive(pid_t pid) { return ::kill(pid, 0) == 0 || errno != ESRCH; }

/// The children `hil run` started (plant, controller, gateway, in that order), once its
/// stderr (`TAG.err`) names them; empty after 10 s.
inline std::vector<pid_t> wait_for_children(const TempDir& dir, const std::string& tag) {
  for (int i = 0; i < 1000; ++i) {
    auto pids = started_pids(read_file(dir / (tag + ".err")));
    if (pids.size() >= 3) return {pids.begin(), pids.begin() + 3};
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return {};
}

/// summary.json is JSON, which yaml-cpp reads as YAML.
inline YAML::Node summary(const std::string& out_dir) { return YAML::LoadFile(out_dir + "/summary.json"); }

inline double num(const YAML::Node& n, const std::string& key) { return n[key].as<double>(); }
/// Data rows of a CSV file (lines after the header).
inline std::size_t csv_rows(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) ++n;
  return n ? n - 1 : 0;
}
inline double num(const YAML::Node& n, const std::string& key, int i) { return n[key][i].as<double>(); }
/// A CSV file (timeseries.csv) by column name, each cell as written: an empty cell stays
/// empty, and so do the cells a short row leaves out (every column has a cell per row).
inline std::map<std::string, std::vector<std::string>> csv_text_columns(const std::string& path) {
  std::map<std::string, std::vector<std::string>> out;
  std::istringstream in(read_file(path));
  std::string line, cell;
  std::vector<std::string> names;
  std::getline(in, line);
  for (std::stringstream ss(line); std::getline(ss, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    for (const auto& name : names) out[name].push_back(std::getline(ss, cell, ',') ? cell : std::string());
  }
  return out;
}
/// The cells of one column of a CSV file, as written (none when there is no such column).
inline std::vector<std::string> csv_cells(const std::string& path, const std::string& column) {
  auto columns = csv_text_columns(path);
  const auto it = columns.find(column);
  return it == columns.end() ? std::vector<std::string>() : std::move(it->second);
}

}  // namespace hil::test
