// The lockstep protocol, written once (docs/interface.md#lockstep).
//
// The plant is the clock: it publishes the state of step k, the controller answers
// step k with a command, the gateway answers that command with what the drives did,
// and the plant integrates to k+1 on that answer. Every sample carries its step;
// nothing is skipped, reused or answered twice, and a sample for another step never
// reorders or aborts the run: it is set aside and counted.
//
// Two state machines hold the rules, Clock (the plant's side) and Responder (the
// controller's and the gateway's side); run_clock() and run_responder() drive them
// over ports, so hil-plant, hil-controller, hil-gateway and the in-process runner
// share one implementation, and the unit tests drive it with fake ports (no DDS).
// No I/O here, no DDS, no threads.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace hil::lockstep {

using Clock_t = std::chrono::steady_clock;
using TimePoint = Clock_t::time_point;
using Duration = Clock_t::duration;

/// Where a sample's step stands against the step a process is due to handle.
enum class Order {
  kDue,        ///< the step due now: handle it
  kDuplicate,  ///< an older step, or one already handled: set aside
  kAhead,      ///< a later step than the one due: set aside (only a foreign or broken writer sends it)
};
const char* order_name(Order o);

/// Samples a sequencer set aside, by reason.
struct Discarded {
  std::uint64_t duplicate = 0;  ///< steps already handled
  std::uint64_t ahead = 0;      ///< steps later than the one due
  std::uint64_t total() const { return duplicate + ahead; }
};

/// The plant's side: publishes steps 0..final_step; after publishing step k < final_step
/// it waits for the answer to k, and advances once that answer is applied. The final
/// step is published and not answered.
class Clock {
 public:
  explicit Clock(std::uint64_t final_step) : final_(final_step) {}
  /// The step to publish now, then to wait for.
  std::uint64_t step() const { return k_; }
  bool is_final() const { return k_ == final_; }
  /// Classifies an answer that arrived while waiting for step(); anything not due is counted.
  Order offer(std::uint64_t answer_step);
  /// The due answer was applied: the next step is due.
  void advance() { ++k_; }
  const Discarded& discarded() const { return discarded_; }

 private:
  std::uint64_t final_;
  std::uint64_t k_ = 0;
  Discarded discarded_;
};

/// The controller's or the gateway's side: handles inputs for steps 0, 1, 2, ... in
/// order, each exactly once. Done once an input flagged final was answered.
class Responder {
 public:
  /// The step due next.
  std::uint64_t due() const { return due_; }
  /// Classifies an input; anything not due is counted.
  Order offer(std::uint64_t step);
  /// The due input was answered (`final`: it was the run's last).
  void answered(bool final) {
    ++due_;
    done_ = done_ || final;
  }
  bool done() const { return done_; }
  const Discarded& discarded() const { return discarded_; }

 private:
  std::uint64_t due_ = 0;
  bool done_ = false;
  Discarded discarded_;
};

/// How a sequencer's run ended.
struct Result {
  enum class End {
    kFinished,     ///< every step done
    kTimeout,      ///< a peer did not answer within the step timeout (reason names it)
    kRefused,      ///< an answer could not be used (reason says why)
    kClockEnded,   ///< responder: the clock finished the run, or failed, or fell silent (reason)
    kWriteFailed,  ///< this process could not publish its sample of the step (reason names the topic)
    kInterrupted,  ///< a signal asked to stop
  };
  End end = End::kFinished;
  std::uint64_t step = 0;  ///< the step it ended at
  std::string reason;      ///< one line, for every end but kFinished and kInterrupted
  Discarded discarded;
};

/// What run_clock() needs of the plant's process.
class ClockPorts {
 public:
  virtual ~ClockPorts() = default;
  /// Publish the state of step k (`final`: the last step of the run). False with *why when
  /// it could not be written: no peer can answer a step that never left.
  virtual bool publish(std::uint64_t k, bool final, std::string* why) = 0;
  /// The next answer that arrives before `deadline`, from the writer the protocol expects;
  /// its step in *step. False when none arrived in time.
  virtual bool receive(TimePoint deadline, std::uint64_t* step) = 0;
  /// Integrate step k on the answer just received. False with *why when it is unusable.
  virtual bool apply(std::uint64_t k, std::string* why) = 0;
  /// The answer just received was set aside (not due); it has been counted.
  virtual void set_aside(std::uint64_t /*step*/, Order /*why*/) {}
  /// The peer to blame when the answer to step k did not come ("controller").
  virtual std::string silent_peer(std::uint64_t k) = 0;
  /// True when a signal asks to stop.
  virtual bool interrupted() = 0;
  virtual TimePoint now() = 0;
};

struct ClockSettings {
  std::uint64_t final_step = 0;                   ///< steps 0..final_step
  Duration step_timeout = std::chrono::seconds(5);  ///< longest wait for one answer
  double dt_s = 0.01;                             ///< for messages: t = k dt
  Duration poll = std::chrono::milliseconds(5);   ///< longest single wait inside receive
};

/// Runs the clock to the end. Never throws (ports may).
Result run_clock(ClockPorts& ports, const ClockSettings& s);

/// What run_responder() needs of a controller or gateway process.
class ResponderPorts {
 public:
  virtual ~ResponderPorts() = default;
  /// The next input from the writer the protocol expects that arrives before
  /// `deadline`; its step in *step and whether it is the run's last in *final.
  virtual bool receive(TimePoint deadline, std::uint64_t* step, bool* final) = 0;
  /// Answer the input just received (it is due). False with *why when the answer could
  /// not be written.
  virtual bool answer(std::string* why) = 0;
  /// The input just received was set aside (not due); it has been counted.
  virtual void set_aside(std::uint64_t step, Order why) = 0;
  /// Whether the clock is still running: "" while it runs, else why it ended
  /// ("finished", "plant failed: ...", "plant silent for 3.2 s").
  virtual std::string clock_ended() = 0;
  /// True when the clock ended normally (finished) rather than failing.
  virtual bool clock_finished() = 0;
  virtual bool interrupted() = 0;
  virtual TimePoint now() = 0;
};

/// Runs a responder until its final answer, the clock's end, or a signal.
/// `poll` bounds each wait so the clock's health and signals are checked. Never throws.
Result run_responder(ResponderPorts& ports, Duration poll = std::chrono::milliseconds(5));

}  // namespace hil::lockstep
