// A call into Fast DDS that returns within DDS's own blocking limit (a reliable write
// waits at most twice its max_blocking_time, kMaxBlockingS = 2 s) unless Fast DDS
// itself hangs. Fast DDS 2.9.1 can: a lock-order deadlock between its flow-controller
// thread and a reader's removal (docs/fastdds.md#monitor-deadlock). A process hung
// there says nothing and ignores SIGTERM, and its peers see only a silence. A
// StallScope marks such a call; a watcher thread ends the process with a one-line
// reason on stderr and exit code 2 (a process failed) once a marked call has lasted
// kStallLimit_s, naming the call and the topic.
#pragma once

namespace hil::dds {

/// How long a marked call may last before the process gives up on it, s (a write waits
/// up to twice the 2 s blocking limit, kMaxBlockingS).
inline constexpr double kStallLimit_s = 8.0;

class StallScope {
 public:
  /// `what` and `name` ("writing", "hil/plant_state"; "deleting the reader of",
  /// "hil/heartbeat") must outlive the scope.
  StallScope(const char* what, const char* name);
  ~StallScope();
  StallScope(const StallScope&) = delete;
  StallScope& operator=(const StallScope&) = delete;

 private:
  int slot_;
};

}  // namespace hil::dds
