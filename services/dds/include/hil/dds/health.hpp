// Heartbeat publisher: every process announces role, state, progress and faults
// at about 2 Hz on the wall clock, from its own thread, so peers and tools see
// who is alive even while the main loop is blocked waiting for a sample.
#pragma once

#include "hil/core/types.hpp"
#include "hil/dds/pacer.hpp"
#include "hil/dds/participant.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace hil::dds {

enum class ProcessState : std::uint32_t { kStarting = 0, kReady = 1, kRunning = 2, kFinished = 3, kFailed = 4 };
const char* to_string(ProcessState s);


/// What a process reports about itself beside its state (the Heartbeat's fields).
struct HealthFields {
  TimingStats period;                 ///< realtime: measured loop period, whole run
  std::uint64_t overruns = 0;         ///< realtime: periods dropped so far
  std::uint64_t missed_deadlines = 0; ///< DDS deadline misses so far
  TimingStats latency;                ///< realtime plant: state sample -> the actuator state answering it, whole run
  std::uint64_t set_aside = 0;        ///< samples set aside by the lockstep sequencer so far
  std::uint64_t refused = 0;          ///< samples refused (malformed, not from the run's peer) so far
  bool safe = false;                  ///< gateway: SAFE now
  std::string safe_reason;            ///< gateway: why
  std::uint64_t commands_accepted = 0;  ///< gateway
  std::uint64_t rejected[static_cast<int>(RejectReason::kCount)] = {};  ///< gateway, by RejectReason
};

class Health {
 public:
  /// Announces `p`'s name and role every `period_s` (and at once on a state change).
  explicit Health(Participant& p, double period_s = 0.5);
  ~Health();
  Health(const Health&) = delete;
  Health& operator=(const Health&) = delete;

  void set_state(ProcessState s);
  void set_matched(bool m) { matched_ = m; }
  void set_step(std::uint64_t k) { step_ = k; }
  void set_faults(std::uint32_t f) { faults_ = f; }
  void set_message(const std::string& m);
  /// What run.scheduling applied to the loop ("memory locked, SCHED_FIFO 50, 11 other
  /// threads SCHED_FIFO 49") and the keys refused; sent on every heartbeat.
  void set_scheduling(const std::string& s);
  /// Changes the reported fields under the heartbeat's lock: `f(fields)`.
  template <class F>
  void update(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    f(fields_);
  }
  /// Publish now (state changes are published at once, not at the next period).
  void publish();
  /// Waits until every matched reader acknowledged the heartbeats published so far (or
  /// `timeout`): a process about to leave knows its last state reached its peers.
  bool flush(std::chrono::nanoseconds timeout) { return writer_->wait_acked(timeout); }
  /// The participant it speaks for.
  Participant& participant() { return p_; }
  /// Heartbeats not written since the last one that was (each run of failures is said on
  /// stderr once, with the reason, and again when a heartbeat is written after it).
  std::uint64_t write_failures() const { return failed_; }

 private:
  void loop();
  Participant& p_;
  std::unique_ptr<Writer<hil::Heartbeat>> writer_;
  std::string name_, role_;
  double period_s_;
  std::atomic<std::uint32_t> state_{0};
  std::atomic<bool> matched_{false};
  std::atomic<std::uint64_t> step_{0};
  std::atomic<std::uint32_t> faults_{0};
  std::atomic<std::uint64_t> failed_{0};
  std::mutex mutex_;
  std::string message_;
  std::string scheduling_;
  HealthFields fields_;
  std::string host_;
  // The loop rate: steps over the time between two periodic heartbeats.
  std::uint64_t rate_step_ = 0;
  std::chrono::steady_clock::time_point rate_t_{};
  double rate_hz_ = 0.0;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

/// Latest heartbeat per source, read from the heartbeat topic.
class PeerTable {
 public:
  explicit PeerTable(Participant& p);
  /// Takes all pending heartbeats.
  void poll();
  /// Latest heartbeat of `source` (process name); false if never heard.
  bool get(const std::string& source, hil::Heartbeat& out) const;
  /// True when `source` was heard with endpoints matched and state ready or running.
  bool ready(const std::string& source) const;
  /// Seconds since `source` was last heard (infinity if never).
  double silence_s(const std::string& source) const;

 private:
  std::unique_ptr<Reader<hil::Heartbeat>> reader_;
  std::map<std::string, hil::Heartbeat> latest_;
  std::map<std::string, std::chrono::steady_clock::time_point> heard_;
};

/// A fatal condition of a service: "hil-PROCESS: message" on stderr, the message
/// and state failed on the heartbeat, then a short linger so peers see it.
/// Returns the exit code for it (2).
int report_failure(Health& health, const std::string& process, const std::string& message);

/// The plant `plant` (the run's clock) as a peer sees it, from its heartbeats: "" while it runs
/// (or was never heard), else why it ended: "plant finished", "plant failed: REASON",
/// "plant silent for 3.2 s" (longer than `silence_limit_s`). *finished tells the first
/// from the others.
std::string clock_ended(PeerTable& peers, const std::string& plant, double silence_limit_s, bool* finished);

/// One real-time period: waits on `schedule`; dropped periods are reported on the heartbeat.
void pace(Schedule& schedule, Health& health);

}  // namespace hil::dds
