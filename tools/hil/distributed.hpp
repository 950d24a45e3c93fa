// `hil run` across processes: starts hil-plant, hil-controller and hil-gateway on a
// partition of the run's own, records what they publish row by row, and says which
// process caused a failure. Needs DDS; a build without it refuses.
#pragma once

#include "hil/runner/health.hpp"
#include "hil/runner/in_process.hpp"
#include "hil/runner/record.hpp"
#include "hil/runner/scenario.hpp"

#include <string>
#include <vector>

namespace hil::tools {

struct DistributedOptions {
  std::string bin_dir;         ///< where hil-plant, hil-controller, hil-gateway are
  int domain = -1;             ///< DDS domain (-1: the scenario's)
  std::string partition;       ///< the run's partition ("" = the scenario's, suffixed with a run id)
  std::string clock;           ///< overrides run.clock of every process ("" = the scenario's)
  bool reverse_start = false;  ///< start gateway, controller, plant in that order
  std::string log_dir;         ///< the children's output goes to LOG_DIR/hil-NAME.log too ("" = none)
  bool progress = false;       ///< a progress line on stderr (a terminal)
  /// Roles left to processes started elsewhere ("plant", "controller", "gateway"): not
  /// started, waited for in the start handshake, named when they do not come.
  std::vector<std::string> external;
  /// Extra passive peers admitted into the start handshake ("monitor", "recorder-2"):
  /// every writer waits for their readers before step 0; not waited for at the end.
  std::vector<std::string> extra_peers;
  /// Record every topic into this file ("" = none): `hil record` as a child, a peer of
  /// the start handshake (recorder-db), so the run waits for it.
  std::string record_file;
  std::string hil_exe;         ///< the hil executable, for `hil record`
};

/// The name of the recorder child of `hil run --record`.
inline constexpr const char* kRecordChild = "recorder-db";

/// What is wrong with `external` and `extra_peers` ("" when nothing).
std::string check_peers(const DistributedOptions& o);

/// How the processes ended, and what the recorder saw.
struct DistributedResult {
  int code = 0;             ///< hil::cli code: kDone, kProcessFailed, kInterrupted
  std::string reason;       ///< one line naming the process that caused the failure
  std::string partition;    ///< the partition the run used
  int domain = 0;
  std::uint64_t lost = 0;   ///< samples the recorder should have had and has not
  std::string lost_detail;  ///< which
  std::vector<runner::ProcessTiming> timing;  ///< each process, from its last heartbeat
  std::vector<runner::Stall> stalls;          ///< realtime: children that fell silent while the run went on
  double start_s = 0;        ///< from the start of hil run to the first plant state (discovery, handshake), s
  double stepping_s = 0;     ///< from the first plant state to the final one, s (0: no final state)
  std::uint64_t steps = 0;   ///< steps stepped in stepping_s
};

/// True when this build can run processes over DDS.
bool distributed_available();

/// Runs the scenario through the three processes; fills `rec` and gives each row to
/// `sink` as soon as it is complete. Never throws for a process failure.
DistributedResult run_distributed(const runner::Scenario& sc, const DistributedOptions& o, runner::Record& rec,
                                  const runner::RowSink& sink);

}  // namespace hil::tools
