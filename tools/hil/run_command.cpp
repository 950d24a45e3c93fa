#include "run_command.hpp"

#include "distributed.hpp"

#include "hil/cli/program.hpp"
#include "hil/config/config.hpp"
#include "hil/run/shutdown.hpp"
#include "hil/runner/health.hpp"
#include "hil/runner/in_process.hpp"
#include "hil/runner/output.hpp"
#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

#include <unistd.h>

#include <chrono>
#include <ctime>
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
  std::string partition;  // "" = a partition of the run's own
  std::string clock;      // overrides run.clock for every process
  std::vector<std::string> external;     // roles started elsewhere
  std::vector<std::string> extra_peers;  // passive peers admitted into the handshake
  std::string record;     // record every topic into this file (hil record as a peer)
};

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y%m%d-%H%M%S", std::localtime(&t));
  return b;
}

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
  cmd.add_option("--out", o->out_dir,
                 "the run's folder: timeseries.csv, summary.json, logs/ (default runs/NAME-YYYYmmdd-HHMMSS)")
      ->type_name("DIR");
  cmd.add_flag("--in-process", o->in_process, "run the three cores wired directly, without DDS");
  cmd.add_option("--domain", o->domain, "DDS domain for this run, 0..232 (default: dds.domain_id of the scenario)")
      ->check(cli::integer_in(0, 232))
      ->type_name("N");
  cmd.add_option("--bin", o->bin_dir, "where hil-plant, hil-controller, hil-gateway are (default: beside hil)")
      ->type_name("DIR");
  cmd.add_option("--partition", o->partition,
                 "the run's DDS partition (default: the scenario's, suffixed with a run id, so runs never mix)")
      ->check(cli::partition_name())
      ->type_name("NAME");
  cmd.add_option("--clock", o->clock, "overrides run.clock of the scenario")
      ->check(cli::one_of({"lockstep", "realtime"}))
      ->type_name("lockstep|realtime");
  cmd.add_option("--record", o->record,
                 "record every topic into FILE (hil record among the run's processes, in its start handshake)")
      ->type_name("FILE.db");
  cmd.add_flag("--reverse-start", o->reverse_start, "start gateway, controller, plant in that order (start order is free)");
  cmd.add_flag("--no-check", o->no_check, "do not compare with the scenario's expected paper figures");
  cmd.add_option("--external", o->external,
                 "leave roles to processes started elsewhere (plant, controller, gateway): not started, waited for "
                 "in the start handshake, named when missing; the partition is then the scenario's")
      ->delimiter(',')
      ->type_name("ROLE[,ROLE]");
  cmd.add_option("--peer", o->extra_peers,
                 "admit a passive peer into the start handshake (monitor, monitor-NAME, recorder-NAME): every "
                 "writer waits for it before step 0")
      ->delimiter(',')
      ->type_name("NAME");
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
  for (const auto& w : sc.warnings) std::cerr << "hil run: warning: " << w << std::endl;
  if (!o.clock.empty()) sc.run.clock = o.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  if (o.in_process && (!o.external.empty() || !o.extra_peers.empty())) {
    std::fprintf(stderr, "hil run: --external and --peer need the processes (not --in-process)\n");
    return cli::kUsage;
  }
  {
    DistributedOptions d;
    d.external = o.external;
    d.extra_peers = o.extra_peers;
    if (const std::string why = check_peers(d); !why.empty()) {
      std::fprintf(stderr, "hil run: %s\n", why.c_str());
      return cli::kUsage;
    }
  }
  if (!o.in_process && !distributed_available()) {
    std::fprintf(stderr, "hil run: this build has no DDS (HIL_WITH_DDS=OFF): use --in-process\n");
    return cli::kUsage;
  }
  if (!o.record.empty()) {
    std::error_code ec;
    if (o.in_process) {
      std::fprintf(stderr, "hil run: --record records the bus: it needs the processes (not --in-process)\n");
      return cli::kUsage;
    }
    if (fs::exists(o.record, ec)) {
      std::fprintf(stderr, "hil run: --record %s: exists (a recording is never overwritten; remove it or choose another)\n",
                   o.record.c_str());
      return cli::kUsage;
    }
  }
  // The output folder is checked before anything runs: nothing is lost to a bad --out.
  if (o.out_dir.empty()) o.out_dir = "runs/" + sc.run.name + "-" + timestamp();
  std::string why;
  auto out = runner::RunOutput::open(o.out_dir, &why);
  if (!out) {
    std::fprintf(stderr, "hil run: --out %s\n", why.c_str());
    return cli::kOutputIncomplete;
  }
  const std::string mode = o.in_process ? "in-process" : sc.run.clock_text() + ", 3 processes";
  out->begin(sc.run.name, mode, sc.file);
  {
    std::error_code ec;  // a folder used again: no paper check of an earlier run in it
    fs::remove(fs::path(o.out_dir) / "paper_check.txt", ec);
  }
  install_shutdown_handlers();
  runner::Record rec;
  const runner::RowSink sink = [&out](const runner::Row& r) { out->row(r); };
  const auto t0 = steady_clock::now();
  runner::Verdict v;
  DistributedResult res;
  if (o.in_process) {
    try {
      rec = runner::run_in_process(sc, sink);
    } catch (const runner::InProcessFailure& e) {
      rec = e.record();
      res.code = cli::kProcessFailed;
      res.reason = e.what();
    } catch (const std::exception& e) {
      res.code = cli::kConfigRefused;  // a core refused its parameters
      res.reason = e.what();
    }
  } else {
    std::error_code ec;
    fs::create_directories(fs::path(o.out_dir) / "logs", ec);
    DistributedOptions d{o.bin_dir, o.domain, o.partition, o.clock, o.reverse_start,
                         ec ? std::string() : (fs::path(o.out_dir) / "logs").string(), ::isatty(STDERR_FILENO) != 0,
                         o.external, o.extra_peers, o.record, (fs::path(self_dir()) / "hil").string()};
    res = run_distributed(sc, d, rec, sink);
  }
  const double wall = duration<double>(steady_clock::now() - t0).count();

  Eigen::Vector4d target(1, 0, 0, 0);
  double t_latest = -1;
  for (const auto& t : sc.controller.targets)
    if (t.t_from_s >= t_latest) {
      t_latest = t.t_from_s;
      target = t.q_des;
    }
  runner::BenchHealth health = runner::summarize_health(rec);
  health.lost = res.lost;
  health.lost_detail = res.lost_detail;
  health.timing = res.timing;
  health.stalls = res.stalls;
  health.start_s = res.start_s;
  health.stepping_s = res.stepping_s;
  health.steps = res.steps;
  const bool have_rows = !rec.rows.empty();
  const runner::Summary sum = runner::summarize(rec, target, sc.run.dt_s);
  if (have_rows) std::cout << runner::format_table(sum, sc.run.name, mode);
  std::printf("  %-34s%.2f s\n", "wall time", wall);
  std::cout << "\n" << runner::format_health(health);

  // The verdict, most serious first: a signal, a failed process, an unhealthy bench, a
  // missed paper figure, an incomplete output.
  const auto problems = runner::health_problems(health, sc.health);
  bool missed = false;
  if (res.code == 0 && have_rows && !sc.expect.figures.empty() && !o.no_check) {
    const auto rows = runner::check(sc.expect, rec, target, sc.run.dt_s);
    const std::string table = runner::format_check(sc.expect, rows);
    std::cout << "\n" << table;
    // Beside summary.json, for hil report (and a reader of the folder).
    std::ofstream(fs::path(o.out_dir) / "paper_check.txt") << table;
    // The papers are discrete-time simulations: a wall-clock run, with its jitter, is
    // compared for information only.
    const bool binding = o.in_process || sc.run.clock == ClockMode::kLockstep;
    if (!binding) std::cout << "  (realtime run: the paper check is for information only)\n";
    for (const auto& r : rows) missed = missed || (!r.ok && binding);
  }
  v.complete = res.code == 0 && !rec.rows.empty() && rec.rows.back().state.final_sample && health.lost == 0;
  if (res.code == cli::kInterrupted) {
    v.status = "interrupted";
    v.exit_code = cli::kInterrupted;
    v.reason = res.reason;
  } else if (res.code != 0) {
    v.status = "failed";
    v.exit_code = res.code;
    v.reason = res.reason;
  } else if (!problems.empty()) {
    v.status = "unhealthy";
    v.exit_code = cli::kBenchUnhealthy;
    for (const auto& p : problems) v.reason += (v.reason.empty() ? "" : "; ") + p;
  } else if (missed) {
    v.status = "paper_missed";
    v.exit_code = cli::kPaperMissed;
    v.reason = "a figure missed the paper (see the paper check)";
  } else {
    v.status = "ok";
    v.exit_code = cli::kDone;
  }
  out->finish(have_rows ? &sum : nullptr, health, v);
  if (!out->ok() && v.exit_code == cli::kDone) {
    v.status = "output_incomplete";
    v.exit_code = cli::kOutputIncomplete;
    v.reason = out->error();
  }
  std::printf("  %-34s%s/ (timeseries.csv %llu rows%s, summary.json%s)\n", "kept", o.out_dir.c_str(),
              static_cast<unsigned long long>(out->rows()), v.complete ? "" : ", incomplete",
              o.in_process ? "" : ", logs/");
  std::error_code rec_ec;
  if (!o.record.empty() && fs::exists(o.record, rec_ec))
    std::printf("  %-34s%s (every topic; hil info %s)\n", "recording", o.record.c_str(), o.record.c_str());
  if (!out->ok()) std::fprintf(stderr, "hil run: output incomplete: %s\n", out->error().c_str());
  if (v.exit_code == cli::kDone) std::printf("Verdict: ok\n");
  else std::fprintf(stderr, "hil run: %s: %s\n", v.status.c_str(), v.reason.c_str());
  return v.exit_code;
}

}  // namespace

}  // namespace hil::tools
