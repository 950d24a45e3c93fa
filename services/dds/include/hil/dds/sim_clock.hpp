// The plant's simulation clock (hil/clock) and the schedule that follows it.
//
// In realtime the plant publishes, after each step's state, its sim time and the run's
// time scale. With run.time_scale 1 every process keeps its own wall-clock schedule (a
// bench's drives run on the wall clock whatever the plant does). With any other scale
// the controller's and the gateway's periods are periods of simulated time: a period
// starts when the plant's clock has passed its start, so at 2x a 10 ms controller
// period takes 5 ms of wall time and as fast as possible takes what the plant takes.
#pragma once

#include "hil/dds/pacer.hpp"
#include "hil/dds/participant.hpp"
#include "hil/run/run_config.hpp"

#include <chrono>
#include <functional>
#include <memory>

namespace hil::dds {

/// A schedule whose period k starts once the plant's clock reads t0 + k T (t0: the
/// first tick heard). Ticks jumping several periods drop them (counted as overruns).
/// While the clock is silent, wait() returns after `silent_wait` so the loop can look at
/// its peers, and now_s() goes on at the last rate heard: a gateway's watchdog still
/// runs when the plant dies. A clock that comes back behind (a plant that rejoined) moves
/// now_s() on from where it is, never back.
class ClockFollower : public Schedule {
 public:
  /// `accept` says whether a tick comes from the run's plant (by its origin).
  ClockFollower(Participant& p, double period_s, std::function<bool(const Origin&)> accept,
                std::chrono::milliseconds silent_wait = std::chrono::milliseconds(200));
  std::uint64_t wait() override;
  time_point period_end() const override;
  double now_s() const override;
  /// True once a tick of the plant was heard.
  bool heard() const { return heard_; }
  /// Ticks taken from the plant so far, and samples refused (another writer).
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t refused() const { return refused_; }

 private:
  /// Takes every tick waiting (up to `timeout` for the first one); true when one came.
  bool take(std::chrono::nanoseconds timeout);
  /// Simulated seconds per wall second: the tick's scale, or the rate measured between
  /// ticks when the plant steps as fast as it can.
  double rate() const;

  std::unique_ptr<Reader<hil::SimClock>> reader_;
  double period_s_;
  std::function<bool(const Origin&)> accept_;
  std::chrono::milliseconds silent_wait_;
  bool heard_ = false;
  bool started_ = false;
  double sim_t_ = 0.0;      // latest tick, simulated s
  time_point rx_{};         // when it came
  double scale_ = 1.0;      // its time scale
  double first_t_ = 0.0;    // first tick, for the measured rate
  time_point first_rx_{};
  double next_ = 0.0;       // simulated start of the current period
  mutable double last_now_ = 0.0;
  double offset_ = 0.0;     // now_s() - the plant's clock, grown by clocks that came back behind
  std::uint64_t ticks_ = 0;
  std::uint64_t refused_ = 0;
};

/// The schedule of a controller's or gateway's realtime loop with periods of `period_s`
/// simulated seconds, fed every `input_period_s` (the plant's step, the controller's
/// period): the wall clock when run.time_scale is 1, else the plant's clock.
std::unique_ptr<Schedule> loop_schedule(Participant& p, const RunConfig& run, double period_s, double input_period_s,
                                        std::function<bool(const Origin&)> is_plant);

}  // namespace hil::dds
