#include "distributed.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"
#include "hil/run/shutdown.hpp"
#include "hil/runner/process.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <thread>

namespace hil::tools {

namespace fs = std::filesystem;
using namespace std::chrono;
using runner::Child;
using runner::Row;

bool distributed_available() { return true; }

std::string check_peers(const DistributedOptions& o) {
  std::vector<std::string> seen = {"recorder"};
  if (!o.record_file.empty()) seen.push_back(kRecordChild);
  for (const auto& e : o.external) {
    if (e != "plant" && e != "controller" && e != "gateway")
      return "--external: expected plant, controller or gateway, found '" + e + "'";
    if (std::find(seen.begin(), seen.end(), e) != seen.end()) return "--external: '" + e + "' given twice";
    seen.push_back(e);
  }
  for (const auto& p : o.extra_peers) {
    const auto role = dds::role_of(p);
    if (!role || (*role != dds::Role::kMonitor && *role != dds::Role::kRecorder))
      return "--peer: expected a passive process name (monitor, monitor-NAME, recorder-NAME), found '" + p + "'";
    if (std::find(seen.begin(), seen.end(), p) != seen.end())
      return "--peer: '" + p + "' is already a process of the run";
    seen.push_back(p);
  }
  return "";
}

namespace {

std::string run_id() {
  std::random_device rd;
  char b[16];
  std::snprintf(b, sizeof b, "%06x", static_cast<unsigned>(rd()) & 0xFFFFFFu);
  return b;
}

std::string role_of_child(const Child& c) { return c.name.substr(c.name.find('-') + 1); }  // "hil-plant" -> "plant", "hil-recorder-db" -> "recorder-db"

/// Rows from the samples of the streams, in step order. Lockstep: a row is complete with
/// its state, status and (but for the final step) the gateway's answer. Realtime: a row
/// is written once states half a second (and at least 50 steps) later came: what came for
/// it by then is in it. Samples are stored as they are taken and rows written by
/// `write_ready`, once every stream was taken: a backlog of states (the recorder was slow
/// for a moment) must not write rows before the answers queued behind it were taken.
class Rows {
 public:
  Rows(bool lockstep, double dt_s, runner::Record& rec, const runner::RowSink& sink)
      : lockstep_(lockstep), window_(std::max<std::uint64_t>(50, static_cast<std::uint64_t>(std::lround(0.5 / dt_s)))),
        rec_(rec), sink_(sink) {}

  void state(const PlantStateData& s) {
    if (s.step < next_) return;  // a row already written
    Row& r = pending_[s.step];
    r.state = s;
    have_state_[s.step] = true;
    if (s.final_sample) {
      final_seen_ = true;
      final_step_ = s.step;
    }
    newest_ = std::max(newest_, s.step);
  }
  void status(const ControllerStatusData& c) {
    if (c.step < next_) return;
    Row& r = pending_[c.step];
    r.status = c;
    r.has_status = true;
  }
  void act(const ActuatorStateData& a) {
    if (a.step < next_) return;
    if (final_seen_ && a.step >= final_step_) return;  // the answer to the final state is not part of the run
    Row& r = pending_[a.step];
    r.act = a;
    r.has_act = true;
  }
  /// Writes the rows that are ready.
  void write_ready() { emit(false); }
  /// Writes what is left (the end of the run, or its failure), complete or not.
  void flush_all() { emit(true); }

  bool final_seen() const { return final_seen_; }
  std::uint64_t final_step() const { return final_step_; }
  std::uint64_t written() const { return written_; }
  double sim_time_s() const { return sim_t_; }
  bool safe() const { return safe_; }
  /// What the run lacks: states (gaps), statuses and the gateway's answers.
  std::uint64_t lost(std::string* detail) const {
    std::string d;
    auto add = [&d](std::uint64_t n, const char* what, const std::string& steps) {
      if (n) d += (d.empty() ? "" : ", ") + std::to_string(n) + " " + what + " (" + steps + ")";
    };
    add(lost_states_, "plant states", lost_state_steps_);
    // Realtime: the controller and gateway run their own periods, so a plant step without
    // an answer of its own is no loss (and not named as one).
    if (lockstep_) {
      add(lost_status_, "controller statuses", lost_status_steps_);
      add(lost_act_, "actuator states", lost_act_steps_);
    }
    *detail = d;
    return lost_states_ + (lockstep_ ? lost_status_ + lost_act_ : 0);
  }

 private:
  void emit(bool all) {
    for (;;) {
      auto it = pending_.begin();
      if (it == pending_.end()) return;
      const std::uint64_t k = it->first;
      const bool has_state = have_state_.count(k) != 0;
      Row& r = it->second;
      bool ready;
      if (all) ready = true;
      else if (lockstep_) ready = has_state && r.has_status && (r.has_act || (final_seen_ && k == final_step_));
      else ready = has_state && newest_ >= k + window_;
      if (!ready) return;
      if (has_state) {
        for (std::uint64_t gap = next_; gap < k; ++gap) note(lost_states_, lost_state_steps_, gap);
        if (!r.has_status) note(lost_status_, lost_status_steps_, k);
        if (!r.has_act && !(final_seen_ && k == final_step_)) note(lost_act_, lost_act_steps_, k);
        r.state.final_sample = final_seen_ && k == final_step_;
        if (r.state.final_sample) r.has_act = false;  // the final state is published, not answered
        sim_t_ = r.state.t_s;
        if (r.has_act) safe_ = r.act.safe;
        rec_.rows.push_back(r);
        if (sink_) sink_(r);
        ++written_;
        next_ = k + 1;
      }
      have_state_.erase(k);
      pending_.erase(it);
    }
  }
  // The first few steps of a kind of loss are named, the rest counted.
  static void note(std::uint64_t& n, std::string& steps, std::uint64_t k) {
    ++n;
    if (n <= 5) steps += (steps.empty() ? "step " : ", ") + std::to_string(k);
    else if (n == 6) steps += ", ...";
  }

  bool lockstep_;
  std::uint64_t window_;  // realtime: steps a row waits for its answers
  runner::Record& rec_;
  const runner::RowSink& sink_;
  std::map<std::uint64_t, Row> pending_;
  std::map<std::uint64_t, bool> have_state_;
  std::uint64_t next_ = 0, newest_ = 0, written_ = 0, final_step_ = 0;
  bool final_seen_ = false, safe_ = false;
  double sim_t_ = 0.0;
  std::uint64_t lost_states_ = 0, lost_status_ = 0, lost_act_ = 0;
  std::string lost_state_steps_, lost_status_steps_, lost_act_steps_;
};

/// The line of a child that says why it failed: its last "hil-ROLE: ..." line.
std::string failure_line(const runner::Relay& relay, const Child& c) {
  const auto& lines = relay.lines(c.name);
  const std::string prefix = "hil-" + role_of_child(c) + ": ";
  for (auto it = lines.rbegin(); it != lines.rend(); ++it)
    if (it->rfind(prefix, 0) == 0 && it->find(": ready") == std::string::npos && it->find(": done") == std::string::npos)
      return it->substr(prefix.size());
  return lines.empty() ? std::string() : lines.back();
}

std::string signal_name(int sig) {
  const char* n = ::sigabbrev_np(sig);
  return n ? std::string("SIG") + n : "signal " + std::to_string(sig);
}

/// True while `pid` is stopped (SIGSTOP, a debugger): /proc/PID/stat state T or t.
bool is_stopped(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (!f) return false;
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  // "PID (COMM) S ...": the state follows the last ')' (COMM may hold spaces and parens).
  const char* close = std::strrchr(buf, ')');
  if (!close || close + 2 >= buf + n) return false;
  return close[2] == 'T' || close[2] == 't';
}

/// Realtime: a child whose heartbeat stays away longer than kStallS while the run goes on
/// (stopped, hung, starved) is a stall; the bench ran without it, so the run cannot pass.
/// Lockstep needs no watch: a silent peer stops the run at its step timeout.
class StallWatch {
 public:
  static constexpr double kStallS = 1.5;  // three heartbeat periods
  void poll(const std::vector<Child>& children, dds::PeerTable& table, double sim_t) {
    for (const auto& c : children) {
      if (c.exited) continue;
      const std::string role = role_of_child(c);
      const double silent = table.silence_s(role);
      if (!std::isfinite(silent)) continue;  // not heard yet: the start handshake's business
      auto it = open_.find(role);
      if (silent > kStallS) {
        if (it == open_.end()) it = open_.emplace(role, runner::Stall{c.name + " (pid " + std::to_string(c.pid) + ")", sim_t, 0, false}).first;
        it->second.silent_s = std::max(it->second.silent_s, silent);
      } else if (it != open_.end()) {
        done_.push_back(it->second);
        open_.erase(it);
      }
    }
  }
  /// Every stall, the ones still open marked to the end.
  std::vector<runner::Stall> finish() {
    for (auto& [role, s] : open_) {
      s.to_end = true;
      done_.push_back(s);
    }
    open_.clear();
    return done_;
  }

 private:
  std::map<std::string, runner::Stall> open_;
  std::vector<runner::Stall> done_;
};

/// Which child caused the run to fail, in one line: one killed from outside, then one that
/// stopped answering (alive, heartbeat silent), then one whose reason blames nobody else,
/// then the first that failed.
std::string diagnose(std::vector<Child>& children, const runner::Relay& relay, dds::PeerTable& table) {
  table.poll();
  for (auto& c : children)
    if (c.exited && c.status > 128 && c.status != 128 + SIGTERM)
      return c.name + " (pid " + std::to_string(c.pid) + ") was killed by " + signal_name(c.status - 128) +
             (failure_line(relay, c).empty() ? std::string() : "; it last said: " + failure_line(relay, c));
  for (auto& c : children)
    if (!runner::poll(c) && is_stopped(c.pid)) {
      char b[64];
      std::snprintf(b, sizeof b, "%.1f", table.silence_s(role_of_child(c)));
      return c.name + " (pid " + std::to_string(c.pid) + ") stopped responding: the process is stopped (SIGSTOP or a debugger), no heartbeat for " + b + " s";
    }
  for (auto& c : children)
    if (!runner::poll(c) && table.silence_s(role_of_child(c)) > 1.5) {
      char b[64];
      std::snprintf(b, sizeof b, "%.1f", table.silence_s(role_of_child(c)));
      return c.name + " (pid " + std::to_string(c.pid) + ") stopped responding: no heartbeat for " + b + " s";
    }
  const Child* first = nullptr;
  for (auto& c : children) {
    if (!c.exited || c.status == 0) continue;
    if (!first) first = &c;
    const std::string why = failure_line(relay, c);
    bool blames_other = false;
    for (const auto& o : children)
      if (&o != &c && why.find(role_of_child(o)) != std::string::npos) blames_other = true;
    if (!blames_other) return c.name + " failed (exit " + std::to_string(c.status) + "): " + why;
  }
  // Everyone blames someone: the plant's reason names the silent peer.
  for (auto& c : children)
    if (c.exited && c.status != 0 && role_of_child(c) == "plant")
      return c.name + " failed (exit " + std::to_string(c.status) + "): " + failure_line(relay, c);
  if (first) return first->name + " failed (exit " + std::to_string(first->status) + "): " + failure_line(relay, *first);
  return "a process failed";
}

void progress(const Rows& rows, double duration_s, steady_clock::time_point t0, bool clear) {
  if (clear) {
    std::fprintf(stderr, "\r\033[K");
    return;
  }
  const double wall = duration<double>(steady_clock::now() - t0).count();
  std::fprintf(stderr, "\r\033[K[hil run] t %.2f / %.2f s, %llu steps, %.0f steps/s, SAFE %s", rows.sim_time_s(),
               duration_s, static_cast<unsigned long long>(rows.written()),
               wall > 0 ? static_cast<double>(rows.written()) / wall : 0.0, rows.safe() ? "yes" : "no");
}

/// How an external process ended, from its heartbeat: "" while it runs (or was never
/// heard), else "external plant finished", "external plant failed: REASON", "external
/// plant fell silent for 3.2 s".
std::string external_ended(dds::PeerTable& table, const std::string& name, double silence_limit_s) {
  table.poll();
  hil::Heartbeat hb;
  if (!table.get(name, hb)) return "";
  const auto state = static_cast<dds::ProcessState>(hb.state());
  if (state == dds::ProcessState::kFinished) return "external " + name + " finished";
  if (state == dds::ProcessState::kFailed) return "external " + name + " failed: " + hb.message().to_string();
  const double silent = table.silence_s(name);
  if (silent > silence_limit_s) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", silent);
    return "external " + name + " fell silent for " + b + " s";
  }
  return "";
}

/// The start failed while peers started elsewhere were expected: which never came.
std::string missing_peers(const DistributedOptions& o, const std::vector<std::string>& peers, dds::Service& svc,
                          double timeout_s, const dds::DdsConfig& cfg) {
  std::string never;
  for (const auto& p : peers) {
    const bool outside = std::find(o.external.begin(), o.external.end(), p) != o.external.end() ||
                         std::find(o.extra_peers.begin(), o.extra_peers.end(), p) != o.extra_peers.end();
    hil::Heartbeat hb;
    if (outside && !svc.peer_table().get(p, hb)) never += (never.empty() ? "" : ", ") + p;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%g", timeout_s);
  if (never.empty()) return "";
  return never + " (started elsewhere) never joined within " + b + " s on domain " + std::to_string(cfg.domain_id) +
         ", partition " + cfg.partition + ": ";
}

}  // namespace

DistributedResult run_distributed(const runner::Scenario& sc, const DistributedOptions& o, runner::Record& rec,
                                  const runner::RowSink& sink) {
  DistributedResult res;
  dds::DdsConfig dcfg = sc.dds;
  if (o.domain >= 0) dcfg.domain_id = o.domain;
  // A run of its own: two users on one domain never mix their samples.
  // A process started elsewhere must know the partition: then it is the scenario's as it is.
  const bool shared = !o.external.empty() || !o.extra_peers.empty();
  dcfg.partition = !o.partition.empty() ? o.partition : shared ? sc.dds.partition : sc.dds.partition + "." + run_id();
  res.partition = dcfg.partition;
  res.domain = dcfg.domain_id;
  const ClockMode clock = o.clock.empty() ? sc.run.clock : o.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  const bool lockstep = clock == ClockMode::kLockstep;
  std::vector<std::string> peers = {"plant", "controller", "gateway", "recorder"};
  peers.insert(peers.end(), o.extra_peers.begin(), o.extra_peers.end());
  auto external = [&o](const std::string& role) {
    return std::find(o.external.begin(), o.external.end(), role) != o.external.end();
  };
  if (!o.record_file.empty()) peers.push_back(kRecordChild);
  if (dcfg.security.given) {
    // Each process of the run is the identity of its name; refused here, before anything starts.
    if (!dcfg.security.identity.empty()) {
      res.code = cli::kConfigRefused;
      res.reason = sc.file + ": dds.security.identity: expected none in a scenario hil run starts (each process is "
                   "the identity of its name), found '" + dcfg.security.identity + "'";
      return res;
    }
    for (const char* who : {"plant", "controller", "gateway", "recorder"}) {
      if (external(who)) continue;
      if (const auto issues = dds::security_issues(dcfg.security, who); !issues.empty()) {
        res.code = cli::kConfigRefused;
        res.reason = sc.file + ": " + issues.front().key + ": expected " + issues.front().expected + ", found " +
                     issues.front().found;
        return res;
      }
    }
  }

  dds::Participant part(dcfg, {"recorder", dds::Role::kRecorder}, clock);
  // The recorder keeps everything, whatever the writers' history; it reads every stream
  // its role reads, so every writer waits for it before step 0.
  auto states = part.reader<hil::PlantState>(dds::Qos::kStream);
  auto status = part.reader<hil::ControllerStatus>(dds::Qos::kStream);
  auto actuators = part.reader<hil::ActuatorState>(dds::Qos::kStream);
  auto commands = part.reader<hil::ActuatorCommand>(dds::Qos::kStream);
  RunConfig run = sc.run;
  run.clock = clock;
  dds::Service svc(part, run, peers);

  std::string peer_list;
  for (const auto& p : peers) peer_list += (peer_list.empty() ? "" : ",") + p;
  std::vector<std::vector<std::string>> cmds;
  for (const char* role : {"plant", "controller", "gateway"}) {
    if (external(role)) continue;
    const std::string exe = std::string("hil-") + role;
    cmds.push_back({o.bin_dir + "/" + exe, "--config", sc.file, "--peers", peer_list, "--partition", dcfg.partition});
    if (!o.clock.empty()) cmds.back().insert(cmds.back().end(), {"--clock", o.clock});
  }
  if (o.reverse_start) std::reverse(cmds.begin(), cmds.end());
  if (!o.record_file.empty()) {
    // Started first: it is the run's witness, and the plant waits for it anyway.
    cmds.insert(cmds.begin(), {o.hil_exe, "record", "-o", o.record_file, "--all", "--name", kRecordChild, "--peers", peer_list,
                               "--config", sc.file, "--partition", dcfg.partition, "--clock",
                               clock_name(lockstep ? ClockMode::kLockstep : ClockMode::kRealtime)});
  }
  std::vector<Child> children;
  runner::Relay relay;
  for (const auto& c : cmds)
    if (::access(c[0].c_str(), X_OK) != 0) {
      res.code = cli::kProcessFailed;
      res.reason = c[0] + " not found (use --bin DIR)";
      return res;
    }
  // The children's environment gives the domain the way their files are read.
  ::setenv("HIL_DOMAIN_ID", std::to_string(dcfg.domain_id).c_str(), 1);
  for (const auto& c : cmds) {
    children.push_back(runner::spawn_relayed(c, c.size() > 1 && c[1] == "record" ? std::string("hil-") + kRecordChild
                                                                                   : fs::path(c[0]).filename().string()));
    relay.add(children.back(), o.log_dir.empty() ? "" : o.log_dir + "/" + children.back().name + ".log");
  }
  std::fprintf(stderr, "hil run: started");
  for (const auto& c : children) std::fprintf(stderr, " %s (pid %d)", c.name.c_str(), c.pid);
  std::fprintf(stderr, " on domain %d, partition %s\n", dcfg.domain_id, dcfg.partition.c_str());
  for (const auto& e : o.external)
    std::fprintf(stderr,
                 "hil run: waiting for the external %s (start it with: HIL_DOMAIN_ID=%d hil-%s --config FILE --peers %s "
                 "--partition %s%s)\n",
                 e.c_str(), dcfg.domain_id, e.c_str(), peer_list.c_str(), dcfg.partition.c_str(),
                 dcfg.security.given ? (", FILE with dds.security: {keystore: DIR, identity: " + e +
                                        "} and its identity from hil security add DIR " + e + " " + e)
                                           .c_str()
                                     : "");
  for (const auto& p : o.extra_peers)
    std::fprintf(stderr, "hil run: waiting for %s to join the start handshake (name %s, partition %s)\n", p.c_str(),
                 p.c_str(), dcfg.partition.c_str());
  // Peers that are not children: hil run itself gives up on them after the start timeout.
  const double own_start_timeout_s = sc.run.start_timeout_s + 2.0;
  std::string waiting_for;
  bool started = false;  // a plant state came: the run is under way
  const auto began = steady_clock::now();
  steady_clock::time_point first_state{}, final_state{};

  Rows rows(lockstep, sc.run.dt_s, rec, sink);
  StallWatch stalls;
  bool ready = false, progress_shown = false;
  const auto t0 = steady_clock::now();
  auto next_progress = t0 + milliseconds(250);
  auto finish = [&](int code, const std::string& reason) {
    if (progress_shown) progress(rows, sc.run.duration_s, t0, true);
    runner::terminate_all(children);
    relay.pump();
    rows.flush_all();
    res.code = code;
    res.reason = reason;
    res.stalls = stalls.finish();
    return res;
  };
  for (;;) {
    if (relay.pump() && progress_shown) progress(rows, sc.run.duration_s, t0, false);
    if (!ready) {
      std::string clash;
      waiting_for = svc.handshake_round(false, &clash);
      ready = waiting_for.empty();
      if (!clash.empty()) return finish(cli::kProcessFailed, "refusing to start: " + clash);
    }
    if (!started && duration<double>(steady_clock::now() - t0).count() > own_start_timeout_s) {
      std::string clash;
      const std::string missing = svc.handshake_round(true, &clash);
      return finish(cli::kProcessFailed, missing_peers(o, peers, svc, sc.run.start_timeout_s, dcfg) +
                                             (missing.empty() ? "the plant never started" : missing));
    }
    if (ready) {
      // An external process's end or failure is only known from its heartbeat.
      for (const auto& e : o.external) {
        const std::string why = external_ended(svc.peer_table(), e, std::max(3.0, sc.run.step_timeout_s));
        if (!why.empty() && why.find("finished") == std::string::npos) return finish(cli::kProcessFailed, why);
      }
    }
    // Waits for a state, then takes what is there without waiting: at 1 kHz a state comes
    // within any wait, and a loop that waited for the next one would take the statuses and
    // the gateway's answers only when the states paused (their rows written without them).
    hil::PlantState ms;
    for (auto wait = milliseconds(2); states->take(ms, wait); wait = milliseconds(0)) {
      PlantStateData s;
      std::string why;
      if (!started) first_state = steady_clock::now();
      started = true;
      if (convert::from_idl(ms, s, &why)) {
        rows.state(s);
        if (s.final_sample) final_state = steady_clock::now();
      }
      else std::fprintf(stderr, "hil run: refused plant state %llu: %s\n", static_cast<unsigned long long>(ms.header().step()), why.c_str());
    }
    hil::ControllerStatus mc;
    while (status->take(mc)) {
      ControllerStatusData c;
      std::string why;
      // A refused status is dropped: its row has no status (and a lockstep run counts it lost).
      if (convert::from_idl(mc, c, &why)) rows.status(c);
      else std::fprintf(stderr, "hil run: refused controller status %llu: %s\n", static_cast<unsigned long long>(mc.header().step()), why.c_str());
    }
    hil::ActuatorState ma;
    while (actuators->take(ma)) {
      ActuatorStateData a;
      if (convert::from_idl(ma, a)) rows.act(a);
    }
    rows.write_ready();
    hil::ActuatorCommand mcmd;
    while (commands->take(mcmd)) {
    }
    svc.health().set_step(rows.written());
    if (!lockstep && started) {
      svc.peer_table().poll();
      stalls.poll(children, svc.peer_table(), rows.sim_time_s());
    }
    if (o.progress && steady_clock::now() > next_progress) {
      progress(rows, sc.run.duration_s, t0, false);
      progress_shown = true;
      next_progress = steady_clock::now() + milliseconds(250);
    }

    // A signal first: the children get it too (Ctrl-C goes to the whole process group)
    // and exit with 130, which is no failure of theirs.
    if (shutdown_requested()) return finish(cli::kInterrupted, "interrupted by " + signal_name(shutdown_signal()));
    bool all_exited = true, failed = false;
    for (auto& c : children) {
      if (!runner::poll(c)) all_exited = false;
      else if (c.status != 0) failed = true;
    }
    if (failed) {
      // Give the others a moment to say what they saw, then name the cause.
      const auto until = steady_clock::now() + milliseconds(500);
      while (steady_clock::now() < until) {
        relay.pump();
        bool all = true;
        for (auto& c : children) all = runner::poll(c) && all;
        if (all) break;
        std::this_thread::sleep_for(milliseconds(10));
      }
      if (progress_shown) progress(rows, sc.run.duration_s, t0, true);
      progress_shown = false;
      const std::string cause = diagnose(children, relay, svc.peer_table());
      if (!started && shared)
        return finish(cli::kProcessFailed, missing_peers(o, peers, svc, sc.run.start_timeout_s, dcfg) + cause);
      return finish(cli::kProcessFailed, cause);
    }
    if (all_exited) {
      // Started processes are done; the external ones end by their heartbeat.
      bool externals_done = true;
      for (const auto& e : o.external) {
        const std::string why = external_ended(svc.peer_table(), e, std::max(3.0, sc.run.step_timeout_s));
        if (why.empty()) externals_done = false;
        else if (why.find("finished") == std::string::npos) return finish(cli::kProcessFailed, why);
      }
      if (externals_done || o.external.empty()) break;
    }
  }
  if (progress_shown) progress(rows, sc.run.duration_s, t0, true);
  relay.pump();
  // Take what came after the last look. From the processes started here nothing is in
  // flight any more: each left after its readers (this one among them) acknowledged its
  // last samples, and an acknowledged sample is in the reader's queue. An external
  // process (maybe another implementation) gets a moment for what it sent last.
  const auto drain = o.external.empty() ? milliseconds(0) : milliseconds(50);
  hil::PlantState ms;
  while (states->take(ms, drain)) {
    PlantStateData s;
    if (convert::from_idl(ms, s)) rows.state(s);
  }
  hil::ControllerStatus mc;
  while (status->take(mc, drain)) {
    ControllerStatusData c;
    if (convert::from_idl(mc, c)) rows.status(c);
  }
  hil::ActuatorState ma;
  while (actuators->take(ma, drain)) {
    ActuatorStateData a;
    if (convert::from_idl(ma, a)) rows.act(a);
  }
  rows.flush_all();
  svc.health().set_state(dds::ProcessState::kFinished);
  svc.peer_table().poll();
  for (const char* p : {"plant", "controller", "gateway"}) {
    hil::Heartbeat hb;
    if (external(p)) {  // its last heartbeat (finished) may take a moment to come
      for (int i = 0; i < 50 && (!svc.peer_table().get(p, hb) ||
                                 static_cast<dds::ProcessState>(hb.state()) != dds::ProcessState::kFinished); ++i) {
        std::this_thread::sleep_for(milliseconds(10));
        svc.peer_table().poll();
      }
    }
    if (!svc.peer_table().get(p, hb)) continue;
    auto dist = [](const hil::Timing& t) {
      return runner::TimeDistribution{t.p50_s(), t.p99_s(), t.max_s(), t.count()};
    };
    res.timing.push_back({p, hb.overruns(), hb.missed_deadlines(), hb.set_aside(), hb.refused(), dist(hb.period()),
                          dist(hb.latency()), hb.scheduling().to_string()});
  }
  res.lost = rows.lost(&res.lost_detail);
  res.stalls = stalls.finish();
  // Where the wall time went: start (discovery, handshake) and stepping (state 0 to the final one).
  if (started) res.start_s = duration<double>(first_state - began).count();
  if (started && rows.final_seen() && final_state > first_state) {
    res.stepping_s = duration<double>(final_state - first_state).count();
    res.steps = rows.final_step();
  }
  if (!rows.final_seen()) {
    res.code = cli::kProcessFailed;
    res.reason = "the plant finished without a final sample";
  }
  return res;
}

}  // namespace hil::tools
