#include "run_command.hpp"

#include "distributed.hpp"

#include "hil/cli/program.hpp"
#include "hil/config/config.hpp"
#include "hil/run/shutdown.hpp"
#include "hil/runner/in_process.hpp"
#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <algorithm>
#include <map>
#include <thread>

namespace hil::tools {

namespace fs = std::filesystem;
using namespace std::chrono;

namespace {

struct Options {
  std::string scenario;
  std::string out_dir;
  std::string bin_dir;
  bool in_process = false;
  bool reverse_start = false;
  bool no_check = false;  // skip the scenario's paper check
  int domain = -1;
  std::string clock;  // overrides run.clock for every process
};

std::string self_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

int run(Options o);

}  // namespace

void add_run_command(cli::Program& hil) {
  auto o = std::make_shared<Options>();
  auto& cmd = hil.command("run", "run a scenario through plant, controller and gateway", [o] { return run(*o); });
  cmd.add_option("scenario", o->scenario, "the scenario file")->required()->type_name("SCENARIO.yaml");
  cmd.add_option("--out", o->out_dir, "write DIR/timeseries.csv and DIR/summary.json")->type_name("DIR");
  cmd.add_flag("--in-process", o->in_process, "run the three cores wired directly, without DDS");
  cmd.add_option("--domain", o->domain, "DDS domain for this run, 0..232 (default: dds.domain_id of the scenario)")
      ->check(cli::integer_in(0, 232))
      ->type_name("N");
  cmd.add_option("--bin", o->bin_dir, "where hil-plant, hil-controller, hil-gateway are (default: beside hil)")
      ->type_name("DIR");
  cmd.add_option("--clock", o->clock, "overrides run.clock of the scenario")
      ->check(cli::one_of({"lockstep", "realtime"}))
      ->type_name("lockstep|realtime");
  cmd.add_flag("--reverse-start", o->reverse_start, "start gateway, controller, plant in that order (start order is free)");
  cmd.add_flag("--no-check", o->no_check, "do not compare with the scenario's expected paper figures");
}

namespace {

int run(Options o) {
  if (o.bin_dir.empty()) o.bin_dir = self_dir();

  runner::Scenario sc;
  try {
    sc = runner::loadScenario(o.scenario);
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << std::endl;
    return cli::kConfigRefused;
  } catch (const std::exception& e) {
    std::cerr << "hil run: " << o.scenario << ": " << e.what() << std::endl;
    return cli::kConfigRefused;
  }
  if (!o.clock.empty()) sc.run.clock = o.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  install_shutdown_handlers();
  const std::string mode = o.in_process ? "in-process"
                           : sc.run.clock == ClockMode::kLockstep ? "lockstep, 3 processes"
                                                                  : "realtime, 3 processes";
  runner::Record rec;
  const auto t0 = steady_clock::now();
  try {
    if (o.in_process) {
      rec = runner::run_in_process(sc);
    } else {
      if (!distributed_available()) {
        std::fprintf(stderr, "hil run: this build has no DDS (HIL_WITH_DDS=OFF): use --in-process\n");
        return cli::kUsage;
      }
      const int rc = run_distributed(sc, {o.bin_dir, o.domain, o.clock, o.reverse_start}, rec);
      if (rc != 0) return rc;
    }
  } catch (const std::exception& e) {
    std::cerr << "hil run: " << e.what() << std::endl;
    return cli::kConfigRefused;
  }
  const double wall = duration<double>(steady_clock::now() - t0).count();

  Eigen::Vector4d target(1, 0, 0, 0);
  double t_latest = -1;
  for (const auto& t : sc.controller.targets)
    if (t.t_from_s >= t_latest) {
      t_latest = t.t_from_s;
      target = t.q_des;
    }
  const runner::Summary sum = runner::summarize(rec, target, sc.run.dt_s);
  std::cout << runner::format_table(sum, sc.run.name, mode);
  std::printf("  %-34s%.2f s\n", "wall time", wall);
  if (!o.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.out_dir, ec);
    if (ec) {
      std::fprintf(stderr, "hil run: cannot create %s: %s\n", o.out_dir.c_str(), ec.message().c_str());
      return cli::kOutputIncomplete;
    }
    std::ofstream csv(fs::path(o.out_dir) / "timeseries.csv");
    runner::write_csv(csv, rec);
    std::ofstream js(fs::path(o.out_dir) / "summary.json");
    runner::write_summary_json(js, sum, sc.run.name, mode);
    if (!csv || !js) {
      std::fprintf(stderr, "hil run: cannot write to %s\n", o.out_dir.c_str());
      return cli::kOutputIncomplete;
    }
    std::printf("  %-34s%s/timeseries.csv, %s/summary.json\n", "written", o.out_dir.c_str(), o.out_dir.c_str());
  }
  if (!sc.expect.figures.empty() && !o.no_check) {
    const auto rows = runner::check(sc.expect, rec, target, sc.run.dt_s);
    std::cout << "\n" << runner::format_check(sc.expect, rows);
    // The papers are discrete-time simulations: a wall-clock run, with its jitter, is
    // compared for information only.
    const bool binding = o.in_process || sc.run.clock == ClockMode::kLockstep;
    if (!binding) std::cout << "  (realtime run: the paper check is for information only)\n";
    for (const auto& r : rows)
      if (!r.ok && binding) return cli::kPaperMissed;
  }
  return cli::kDone;
}

}  // namespace

}  // namespace hil::tools
