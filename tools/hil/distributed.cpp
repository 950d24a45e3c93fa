#include "distributed.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/run/shutdown.hpp"
#include "hil/runner/process.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace hil::tools {

namespace fs = std::filesystem;
using runner::Child;
using runner::poll;
using runner::spawn;
using runner::terminate_all;
using namespace std::chrono;

namespace {

/// The recorder side of a distributed run: collects every sample by step.
struct Recorded {
  std::map<std::uint64_t, PlantStateData> states;
  std::map<std::uint64_t, ControllerStatusData> status;
  std::uint64_t actuator_states = 0;
  std::uint64_t commands = 0;
  bool final_seen = false;
  std::uint64_t final_step = 0;
};

}  // namespace

bool distributed_available() { return true; }

int run_distributed(const runner::Scenario& sc, const DistributedOptions& o, runner::Record& rec) {
  if (o.domain >= 0) ::setenv("HIL_DOMAIN_ID", std::to_string(o.domain).c_str(), 1);
  dds::DdsConfig dcfg = sc.dds;
  if (o.domain >= 0) dcfg.domain_id = o.domain;
  const bool lockstep = sc.run.clock == ClockMode::kLockstep;
  const std::vector<std::string> peers = {"plant", "controller", "gateway", "recorder"};

  dds::Participant part(dcfg, {"recorder", dds::Role::kRecorder}, sc.run.clock);
  // The recorder keeps everything, whatever the writers' history; it reads every
  // handshake topic its role reads, so the processes wait for it before step 0.
  auto states = part.reader<hil::PlantState>(dds::Qos::kStream);
  auto status = part.reader<hil::ControllerStatus>(dds::Qos::kStream);
  auto actuators = part.reader<hil::ActuatorState>(dds::Qos::kStream);
  auto commands = part.reader<hil::ActuatorCommand>(dds::Qos::kStream);
  dds::Health health(part);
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
      return cli::kProcessFailed;
    }
    children.push_back(spawn(c, fs::path(c[0]).filename().string()));
  }
  std::fprintf(stderr, "hil run: started");
  for (const auto& c : children) std::fprintf(stderr, " %s (pid %d)", c.name.c_str(), c.pid);
  std::fprintf(stderr, " on domain %d, partition %s\n", dcfg.domain_id, dcfg.partition.c_str());

  Recorded r;
  bool ready = false;
  int rc = 0;
  for (;;) {
    if (!ready && part.unmatched(peers).empty()) {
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
    hil::ActuatorCommand mcmd;
    while (commands->take(mcmd)) ++r.commands;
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
        rc = cli::kProcessFailed;
      }
    }
    if (rc != 0) {
      terminate_all(children);
      return rc;
    }
    if (shutdown_requested()) {
      std::fprintf(stderr, "hil run: interrupted; stopping %zu processes\n", children.size());
      terminate_all(children);
      return cli::kInterrupted;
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
    return cli::kProcessFailed;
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
      return cli::kProcessFailed;
    }
  }
  return cli::kDone;
}

}  // namespace hil::tools
