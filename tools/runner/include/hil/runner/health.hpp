// The bench's health over a run, and its verdict: a run that went wrong never looks like a
// run that went right. From the gateway's actuator states of every step (SAFE, fault bits,
// accepted and rejected commands), what the recorder lost, and each process's timing as
// its heartbeats reported it. A scenario may declare the episodes it expects (a
// fault-injection scenario): then the run passes only if exactly those happen.
#pragma once

#include "hil/runner/record.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hil::config {
class Node;
}

namespace hil::runner {

/// One stretch of SAFE: from the first state that said SAFE to the first that did not.
struct SafeEpisode {
  double from_s = 0.0;
  std::optional<double> to_s;  ///< empty: SAFE to the end of the run
  std::string reason;          ///< the gateway's reason when it entered SAFE
};

/// What a process's heartbeats said about its timing, at the end of the run.
/// A measured time's distribution over the run (from a process's last heartbeat), s.
struct TimeDistribution {
  double p50_s = 0, p99_s = 0, max_s = 0;
  std::uint64_t count = 0;  ///< 0: not measured (lockstep, or not this process's)
};

struct ProcessTiming {
  std::string process;
  std::uint64_t overruns = 0;
  std::uint64_t missed_deadlines = 0;
  std::uint64_t set_aside = 0;
  std::uint64_t refused = 0;
  TimeDistribution period;   ///< realtime: the loop's measured period
  TimeDistribution latency;  ///< realtime plant: a state sample to the actuator state answering it
  /// realtime: what run.scheduling applied and the keys refused (its heartbeat); "" none asked
  std::string scheduling;
};

/// A realtime process that fell silent while the run went on (stopped, hung, starved):
/// its heartbeat was missing for longer than the stall limit.
struct Stall {
  std::string process;   ///< "hil-gateway (pid 4711)"
  double from_s = 0;     ///< simulation time when it fell silent
  double silent_s = 0;   ///< longest heartbeat silence, wall-clock s
  bool to_end = false;   ///< still silent at the end of the run
};

struct BenchHealth {
  std::vector<SafeEpisode> safe;             ///< every SAFE episode, in order
  std::uint32_t fault_bits = 0;              ///< every fault bit seen during the run
  std::map<std::uint32_t, double> first_fault_s;  ///< when each bit was first seen
  std::uint64_t accepted = 0;                ///< commands accepted (last actuator state)
  std::uint64_t rejected[static_cast<int>(RejectReason::kCount)] = {};  ///< by reason (last actuator state)
  std::uint64_t actuator_states = 0;         ///< actuator states recorded
  std::uint64_t lost = 0;                    ///< samples the run should have had and has not
  std::string lost_detail;                   ///< "12 controller statuses, 3 actuator states (steps 40..42)"
  std::vector<ProcessTiming> timing;         ///< per process, from its last heartbeat
  std::vector<Stall> stalls;                 ///< realtime: processes that fell silent during the run
  double start_s = 0;                        ///< distributed: hil run's start to the first plant state, s
  double stepping_s = 0;                     ///< distributed: the first plant state to the final one, s (0: unknown)
  std::uint64_t steps = 0;                   ///< steps in stepping_s
  std::uint64_t rejected_total() const;
};

/// The health of `r` (rows with their actuator states); `lost`/`lost_detail` and `timing`
/// are the recorder's, filled by the caller.
BenchHealth summarize_health(const Record& r);

/// The fault bits that mean a drive or the bus faulted (not a policy flag such as a
/// clamped rate, nor the bookkeeping of SAFE itself).
std::uint32_t drive_fault_bits();

/// A scenario's `expect.health` section: the episodes a fault-injection run must show.
struct HealthExpectation {
  bool declared = false;  ///< the section is present
  struct Episode {
    double from_min_s = 0, from_max_s = 0;       ///< the episode starts within [from_min, from_max]
    std::optional<double> to_min_s, to_max_s;    ///< it ends within [to_min, to_max]; none: to the end
    bool to_end = false;                         ///< `to: end`: SAFE to the end of the run
    std::string reason;                          ///< the reason contains this text
  };
  std::vector<Episode> safe;            ///< exactly these SAFE episodes, in order
  std::uint32_t faults = 0;             ///< the fault bits allowed (and each must appear)
  std::map<int, std::uint64_t> rejected;  ///< exact rejected counts by reason (others 0)
  std::uint64_t lost = 0;               ///< samples allowed lost
};

/// Reads `expect.health` (optional): safe: [{from_s: [a, b], to_s: [c, d] | end, reason: TEXT}],
/// faults: [names], rejected: {reason: count}, lost_samples: N.
HealthExpectation loadHealthExpectation(const hil::config::Node& root);

/// What is wrong with the run's health: every problem as one line (empty: healthy, or
/// exactly as expected). Without an expectation, any SAFE episode, drive fault or lost
/// sample is a problem.
std::vector<std::string> health_problems(const BenchHealth& h, const HealthExpectation& e);

/// The "Bench health" block of the result table.
std::string format_health(const BenchHealth& h);

}  // namespace hil::runner
