// What every testbed process does around its loop, in one place: the heartbeat, the
// peers of its run, the start handshake (derived from the topology, checked by
// identity), the watch on the run's clock (the plant) and reporting a failure.
#pragma once

#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/run/run_config.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hil::dds {

class Service {
 public:
  /// `peers`: the process names of the run, this one included ("plant", "controller",
  /// "gateway", "recorder"). Throws std::invalid_argument for a name whose role is unknown.
  Service(Participant& p, const RunConfig& run, std::vector<std::string> peers);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  Participant& participant() { return p_; }
  Health& health() { return *health_; }
  PeerTable& peer_table() { return *table_; }
  const RunConfig& run() const { return run_; }
  const std::vector<std::string>& peers() const { return peers_; }
  /// The peers (not this process) with role `r`.
  std::vector<std::string> peers_with(Role r) const;
  /// True when `process` is one of the peers with role `r` (a sample's writer, by identity).
  bool is_peer(const std::string& process, Role r) const;

  /// The start handshake: waits until every endpoint of this process on a handshake
  /// topic is matched with every peer on the other side (Participant::unmatched) and,
  /// with `all_ready`, until every peer reports ready too (the clock waits for that
  /// before step 0). Bounded by run.start_timeout_s; names what it waits for every
  /// 5 s on stderr. Returns 0 when complete, else the exit code (2 after reporting the
  /// timeout with what is missing, 130 on a signal).
  int handshake(bool all_ready);

  /// One round of the handshake, for a process that cannot block (hil run's recorder):
  /// "" when complete, else what is missing; the heartbeat says so. A conflict (below)
  /// is returned in *conflict.
  std::string handshake_round(bool all_ready, std::string* conflict);

  /// Another process with the name of one of this run's processes on this domain and
  /// partition ("another plant is on domain 42, partition bench0: plant (host lab2, pid
  /// 4711)"); "" when there is none. Two runs never mix their samples silently.
  std::string conflict() const;

  /// The plant as this process sees it: "" while it runs, else why it ended (finished,
  /// failed, or silent for max(3 s, run.step_timeout_s)). Realtime: a silent plant is
  /// waited for up to run.rejoin_timeout_s of silence, said on stderr and on the
  /// heartbeat message ("waiting for plant to rejoin: ..."), in case it is restarted.
  std::string clock_ended(bool* finished);

  /// A fatal condition: "hil-ROLE: message" on stderr, the heartbeat says failed with
  /// the message; returns 2.
  int fail(const std::string& message);
  /// A line for the operator: "hil-NAME: text" on stderr.
  void say(const std::string& text) const;
  /// Realtime: applies run.scheduling to the calling (loop) thread; says what was
  /// applied and warns, with the reason, about what the system refused (also on the
  /// heartbeat message).
  void schedule_loop();

 private:
  std::string not_ready() const;  // peers whose heartbeat does not say ready
  std::string last_own_ = "?";    // what the heartbeat last said this process waits for
  bool plant_waiting_ = false;    // realtime: the plant is silent, a rejoin awaited
  long plant_note_ = -1;          // whole seconds of silence the heartbeat last said
  double plant_silent_s_ = 0.0;   // the silence last seen while waiting

  Participant& p_;
  RunConfig run_;
  std::vector<std::string> peers_;
  std::unique_ptr<Health> health_;
  std::unique_ptr<PeerTable> table_;
};

}  // namespace hil::dds
