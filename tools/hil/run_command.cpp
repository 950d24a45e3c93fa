#include "run_command.hpp"

#include "hil/runner/process.hpp"

#include "hil/config/config.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/app.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/dds/shutdown.hpp"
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
using runner::Child;
using runner::poll;
using runner::spawn;
using runner::terminate_all;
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

void usage(FILE* f) {
  std::fprintf(f,
               "usage: hil run SCENARIO.yaml [--out DIR] [--in-process] [--domain N] [--bin DIR]\n"
               "  --out DIR       write DIR/timeseries.csv and DIR/summary.json\n"
               "  --in-process    run the three cores wired directly, without DDS\n"
               "  --domain N      DDS domain for this run (default: dds.domain_id of the scenario)\n"
               "  --bin DIR       where hil-plant, hil-controller, hil-gateway are (default: beside hil)\n"
               "  --clock MODE    lockstep | realtime: overrides run.clock of the scenario\n"
               "  --reverse-start start gateway, controller, plant in that order (start order is free)\n"
               "  --no-check      do not compare with the scenario's expected paper figures\n"
               "exit codes: 0 done (and every expected figure within tolerance), 1 configuration refused,\n"
               "            2 a process failed, 3 a figure missed the paper, 130 interrupted\n");
}

std::string self_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

/// The recorder side of a distributed run: collects every sample by step.
struct Recorded {
  std::map<std::uint64_t, PlantStateData> states;
  std::map<std::uint64_t, ControllerStatusData> status;
  std::uint64_t actuator_states = 0;
  bool final_seen = false;
  std::uint64_t final_step = 0;
};

int run_distributed(const runner::Scenario& sc, const Options& o, runner::Record& rec) {
  if (o.domain >= 0) ::setenv("HIL_DOMAIN_ID", std::to_string(o.domain).c_str(), 1);
  dds::DdsConfig dcfg = sc.dds;
  if (o.domain >= 0) dcfg.domain_id = o.domain;
  const bool lockstep = sc.run.clock == ClockMode::kLockstep;
  const std::vector<std::string> peers = {"plant", "controller", "gateway", "recorder"};

  dds::Participant part(dcfg, "recorder");
  // The recorder keeps everything, whatever the writers' history.
  auto states = part.reader<hil::PlantState>(dds::Qos::kStream);
  auto status = part.reader<hil::ControllerStatus>(dds::Qos::kStream);
  auto actuators = part.reader<hil::ActuatorState>(dds::Qos::kStream);
  dds::Health health(part, "recorder");
  health.set_state(dds::ProcessState::kStarting);

  std::string peer_list;
  for (const auto& p : peers) peer_list += (peer_list.empty() ? "" : ",") + p;
  std::vector<std::vector<std::string>> cmds = {
      {o.bin_dir + "/hil-plant", "--config", sc.file, "--peers", peer_list},
      {o.bin_dir + "/hil-controller", "--config", sc.file, "--peers", peer_list},
      {o.bin_dir + "/hil-gateway", "--config", sc.file, "--peers", peer_list},
  };
  for (auto& c : cmds)
    if (!o.clock.empty()) c.insert(c.end(), {"--clock", o.clock});
  if (o.reverse_start) std::reverse(cmds.begin(), cmds.end());
  std::vector<Child> children;
  for (const auto& c : cmds) {
    if (::access(c[0].c_str(), X_OK) != 0) {
      std::fprintf(stderr, "hil run: %s not found (use --bin DIR)\n", c[0].c_str());
      terminate_all(children);
      return 2;
    }
    children.push_back(spawn(c, fs::path(c[0]).filename().string()));
  }
  std::fprintf(stderr, "hil run: started");
  for (const auto& c : children) std::fprintf(stderr, " %s (pid %d)", c.name.c_str(), c.pid);
  std::fprintf(stderr, " on domain %d, partition %s\n", dcfg.domain_id, dcfg.partition.c_str());

  Recorded r;
  const int n_state = app::writers_of("plant_state", peers, "recorder");
  const int n_act = app::writers_of("actuator_state", peers, "recorder");
  const int n_status = app::writers_of("controller_status", peers, "recorder");
  bool ready = false;
  int rc = 0;
  for (;;) {
    if (!ready && states->matched() >= n_state && actuators->matched() >= n_act &&
        status->matched() >= n_status) {
      ready = true;
      health.set_matched(true);
      health.set_state(dds::ProcessState::kReady);
    }
    hil::PlantState ms;
    while (states->take(ms, milliseconds(2))) {
      PlantStateData s;
      std::string why;
      if (!convert::from_idl(ms, s, &why)) {
        std::fprintf(stderr, "hil run: refused plant state %llu: %s\n",
                     static_cast<unsigned long long>(ms.header().step()), why.c_str());
        continue;
      }
      if (s.final_sample) {
        r.final_seen = true;
        r.final_step = s.step;
      }
      r.states[s.step] = s;
    }
    hil::ControllerStatus mc;
    while (status->take(mc)) {
      ControllerStatusData c;
      std::string why;
      // A refused status is dropped: its row has no status (and a lockstep run fails on the count).
      if (!convert::from_idl(mc, c, &why)) {
        std::fprintf(stderr, "hil run: refused controller status %llu: %s\n",
                     static_cast<unsigned long long>(mc.header().step()), why.c_str());
        continue;
      }
      r.status[c.step] = c;
    }
    hil::ActuatorState ma;
    while (actuators->take(ma)) ++r.actuator_states;
    health.set_step(r.states.empty() ? 0 : r.states.rbegin()->first);

    bool all_exited = true;
    for (auto& c : children) {
      if (!poll(c)) {
        all_exited = false;
        continue;
      }
      if (c.status != 0 && rc == 0) {
        std::fprintf(stderr, "hil run: %s exited with code %d; stopping the others\n", c.name.c_str(),
                     c.status);
        rc = 2;
      }
    }
    if (rc != 0) {
      terminate_all(children);
      return rc;
    }
    if (shutdown_requested()) {
      std::fprintf(stderr, "hil run: interrupted; stopping %zu processes\n", children.size());
      terminate_all(children);
      return 130;
    }
    if (all_exited) break;
  }
  // Drain what is still in flight after the last exit.
  hil::PlantState ms;
  while (states->take(ms, milliseconds(50))) {
    PlantStateData s;
    if (convert::from_idl(ms, s)) r.states[s.step] = s;
  }
  hil::ControllerStatus mc;
  while (status->take(mc, milliseconds(50))) {
    ControllerStatusData c;
    if (convert::from_idl(mc, c)) r.status[c.step] = c;
  }
  health.set_state(dds::ProcessState::kFinished);
  if (!r.final_seen) {
    std::fprintf(stderr, "hil run: the plant finished without a final sample\n");
    return 2;
  }
  // In lockstep nothing may be missing; in realtime the recorder keeps what came.
  for (const auto& [step, s] : r.states) {
    runner::Row row;
    row.state = s;
    auto it = r.status.find(step);
    row.has_status = it != r.status.end();
    if (row.has_status) row.status = it->second;
    rec.rows.push_back(row);
  }
  if (lockstep) {
    const std::size_t expected = r.final_step + 1;
    if (r.states.size() != expected || r.status.size() != expected) {
      std::fprintf(stderr, "hil run: recorder got %zu plant states and %zu controller statuses, expected %zu\n",
                   r.states.size(), r.status.size(), expected);
      return 2;
    }
  }
  return 0;
}

}  // namespace

int run_command(int argc, char** argv) {
  Options o;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hil run: %s needs a value\n", a.c_str());
        usage(stderr);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") o.out_dir = value();
    else if (a == "--in-process") o.in_process = true;
    else if (a == "--domain") o.domain = std::atoi(value().c_str());
    else if (a == "--bin") o.bin_dir = value();
    else if (a == "--reverse-start") o.reverse_start = true;
    else if (a == "--no-check") o.no_check = true;
    else if (a == "--clock") {
      o.clock = value();
      if (o.clock != "lockstep" && o.clock != "realtime") {
        std::fprintf(stderr, "hil run: --clock expects lockstep or realtime, got '%s'\n", o.clock.c_str());
        return 2;
      }
    }
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hil run: unknown option %s\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (o.scenario.empty()) o.scenario = a;
    else {
      std::fprintf(stderr, "hil run: one scenario only (got %s and %s)\n", o.scenario.c_str(), a.c_str());
      return 2;
    }
  }
  if (o.scenario.empty()) {
    usage(stderr);
    return 2;
  }
  if (o.bin_dir.empty()) o.bin_dir = self_dir();

  runner::Scenario sc;
  try {
    sc = runner::loadScenario(o.scenario);
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hil run: " << o.scenario << ": " << e.what() << std::endl;
    return 1;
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
      const int rc = run_distributed(sc, o, rec);
      if (rc != 0) return rc;
    }
  } catch (const std::exception& e) {
    std::cerr << "hil run: " << e.what() << std::endl;
    return 1;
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
    fs::create_directories(o.out_dir);
    std::ofstream csv(fs::path(o.out_dir) / "timeseries.csv");
    runner::write_csv(csv, rec);
    std::ofstream js(fs::path(o.out_dir) / "summary.json");
    runner::write_summary_json(js, sum, sc.run.name, mode);
    if (!csv || !js) {
      std::fprintf(stderr, "hil run: cannot write to %s\n", o.out_dir.c_str());
      return 1;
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
      if (!r.ok && binding) return 3;  // a figure missed the paper
  }
  return 0;
}

}  // namespace hil::tools
