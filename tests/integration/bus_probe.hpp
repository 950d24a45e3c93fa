// A monitor on a test's domain: waits for the events a multi-process test needs (a process
// heard, a step reached) from the heartbeats, instead of sleeping and hoping.
#pragma once

#include "../support/wait_for_heartbeat.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"

#include <chrono>
#include <string>
#include <thread>

namespace hil::test {

class BusProbe {
 public:
  explicit BusProbe(int domain, const std::string& partition = "bench0")
      : part_(config(domain, partition), {"monitor-probe", dds::Role::kMonitor}), table_(part_) {}

  /// Until `process`'s heartbeat says `pred`, at most `timeout_s`.
  template <class Pred>
  bool wait_for(const std::string& process, Pred pred, double timeout_s = 20.0) {
    return wait_for_heartbeat(table_, process, pred, timeout_s);
  }
  bool heard(const std::string& process, double timeout_s = 20.0) {
    return wait_for(process, [](const hil::Heartbeat&) { return true; }, timeout_s);
  }
  /// Until `process` reports a step >= `step`.
  bool reached(const std::string& process, std::uint64_t step, double timeout_s = 20.0) {
    return wait_for(process, [step](const hil::Heartbeat& hb) { return hb.last_step() >= step; }, timeout_s);
  }
  dds::PeerTable& table() { return table_; }

 private:
  static dds::DdsConfig config(int domain, const std::string& partition) {
    dds::DdsConfig c;
    c.domain_id = domain;
    c.partition = partition;
    return c;
  }
  dds::Participant part_;
  dds::PeerTable table_;
};

}  // namespace hil::test
