// Where a real-time loop's periods come from (Schedule), and the wall-clock schedule
// (Pacer): fixed-period pacing on an absolute steady-clock schedule, period k starts at
// t0 + k T, so sleeping late once never shifts the periods after it (no drift). The
// measured period (from one wake-up to the next) is kept as a distribution.
//
// A loop that falls behind (the process was not scheduled for a while) does not
// burst through the missed periods to catch up: a burst would hand its peers many
// steps at once with no fresh input between them, which is a large, hidden
// latency inside the control loop. The missed periods are dropped and counted.
//
// The other schedule follows the plant's simulation clock (sim_clock.hpp).
#pragma once

#include "hil/dds/timing.hpp"

#include <chrono>
#include <cstdint>
#include <thread>

namespace hil {

class Schedule {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  virtual ~Schedule() = default;
  /// Waits until the next period starts. Returns the number of whole periods dropped
  /// since the last call (0 when on time).
  virtual std::uint64_t wait() = 0;
  /// When the current period is expected to end (the next wait() returns then).
  virtual time_point period_end() const = 0;
  /// The loop's time, s: simulated seconds since the loop started (a drive's watchdog
  /// and motion run on it).
  virtual double now_s() const = 0;
  /// The input the loop acts on in this period came at `arrived` (steady clock). A loop
  /// that acts once per period, on its input's arrival, sleeps after acting until the
  /// period ends; an input that came during that sleep waits for the boundary, period
  /// after period (a latency of up to a period, fixed by the start order). The wall
  /// schedule then moves its boundaries so that inputs come a quarter period after them,
  /// when its inputs come once per period (set_input_period).
  virtual void align(time_point /*arrived*/) {}
  /// Periods dropped so far.
  std::uint64_t overruns() const { return overruns_; }
  /// The measured periods so far (wake-up to wake-up, wall seconds).
  dds::TimingStats periods() const { return periods_.stats(); }

 protected:
  void woke(time_point at) {
    if (woken_) periods_.add(std::chrono::duration<double>(at - last_).count());
    woken_ = true;
    last_ = at;
  }
  std::uint64_t overruns_ = 0;

 private:
  time_point last_{};
  bool woken_ = false;
  dds::TimingHistogram periods_;
};

/// The wall-clock schedule: a period of `period_s` simulated seconds lasts
/// period_s / time_scale on the wall; time_scale 0 (as fast as possible) never sleeps.
class Pacer : public Schedule {
 public:
  explicit Pacer(double period_s, double time_scale = 1.0)
      : period_(std::chrono::round<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(time_scale > 0 ? period_s / time_scale : 0.0))),
        sim_period_s_(period_s),
        time_scale_(time_scale),
        start_(std::chrono::steady_clock::now()),
        next_(start_),
        input_period_(period_) {}

  std::uint64_t wait() override {
    ++k_;
    if (period_.count() == 0) {  // as fast as possible: nothing to wait for, nothing to drop
      woke(std::chrono::steady_clock::now());
      return 0;
    }
    next_ += period_;
    const auto now = std::chrono::steady_clock::now();
    std::uint64_t missed = 0;
    if (now > next_ + period_) {
      missed = static_cast<std::uint64_t>((now - next_) / period_);
      next_ = now;  // start again from here instead of bursting
      overruns_ += missed;
      k_ += missed;
    }
    std::this_thread::sleep_until(next_);
    woke(std::chrono::steady_clock::now());
    return missed;
  }
  time_point period_end() const override { return next_ + period_; }
  /// The inputs come every `input_period_s` simulated seconds (default: the period). Only
  /// inputs at the loop's own rate have a phase to lock to: faster ones come during every
  /// sleep and each would pull the boundaries earlier (a 2 ms loop fed at 1 kHz would
  /// run at 1 kHz), slower ones leave periods without input. align() then does nothing.
  void set_input_period(double input_period_s) {
    input_period_ = std::chrono::round<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(time_scale_ > 0 ? input_period_s / time_scale_ : 0.0));
  }
  void align(time_point arrived) override {
    if (input_period_ != period_) return;
    // next_ is the current period's start (wait() returned then).
    // An input older than a period did not wait for this boundary: it is late, not early.
    if (period_.count() == 0 || arrived >= next_ || arrived < next_ - period_) return;
    next_ = arrived - period_ / 4;
    ++aligned_;
  }
  /// Times align() moved the boundaries.
  std::uint64_t aligned() const { return aligned_; }
  /// Wall time since the start times the time scale (as fast as possible: periods waited
  /// times their simulated length).
  double now_s() const override {
    if (period_.count() == 0) return static_cast<double>(k_) * sim_period_s_;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() * time_scale_;
  }

 private:
  std::chrono::steady_clock::duration period_;
  double sim_period_s_;
  double time_scale_;
  time_point start_;
  time_point next_;
  std::chrono::steady_clock::duration input_period_;
  std::uint64_t k_ = 0;
  std::uint64_t aligned_ = 0;
};

}  // namespace hil
