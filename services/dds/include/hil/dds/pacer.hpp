// Fixed-period pacing of a real-time loop on an absolute steady-clock schedule: period
// k starts at t0 + k T, so sleeping late once never shifts the periods after it (no
// drift). The measured period (from one wake-up to the next) is kept as a distribution.
//
// A loop that falls behind (the process was not scheduled for a while) does not
// burst through the missed periods to catch up: a burst would hand its peers many
// steps at once with no fresh input between them, which is a large, hidden
// latency inside the control loop. The missed periods are dropped and counted.
#pragma once

#include "hil/dds/timing.hpp"

#include <chrono>
#include <cstdint>
#include <thread>

namespace hil {

class Pacer {
 public:
  explicit Pacer(double period_s)
      : period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(period_s))),
        next_(std::chrono::steady_clock::now()) {}

  /// Sleeps until the next period starts. Returns the number of whole periods
  /// missed since the last call (0 when on time).
  std::uint64_t wait() {
    next_ += period_;
    const auto now = std::chrono::steady_clock::now();
    std::uint64_t missed = 0;
    if (now > next_ + period_) {
      missed = static_cast<std::uint64_t>((now - next_) / period_);
      next_ = now;  // start again from here instead of bursting
      overruns_ += missed;
    }
    std::this_thread::sleep_until(next_);
    const auto woke = std::chrono::steady_clock::now();
    if (woken_) periods_.add(std::chrono::duration<double>(woke - last_).count());
    woken_ = true;
    last_ = woke;
    return missed;
  }
  /// When the current period ends (the next wait() returns then).
  std::chrono::steady_clock::time_point period_end() const { return next_ + period_; }
  /// Periods dropped so far.
  std::uint64_t overruns() const { return overruns_; }
  /// The measured periods so far (wake-up to wake-up).
  dds::TimingStats periods() const { return periods_.stats(); }

 private:
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_;
  std::chrono::steady_clock::time_point last_{};
  bool woken_ = false;
  std::uint64_t overruns_ = 0;
  dds::TimingHistogram periods_;
};

}  // namespace hil
