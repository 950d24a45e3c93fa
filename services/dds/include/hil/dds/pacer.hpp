// Fixed-period pacing of a real-time loop on the steady clock.
//
// A loop that falls behind (the process was not scheduled for a while) does not
// burst through the missed periods to catch up: a burst would hand its peers many
// steps at once with no fresh input between them, which is a large, hidden
// latency inside the control loop. The missed periods are dropped and counted.
#pragma once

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
    return missed;
  }
  /// Periods dropped so far.
  std::uint64_t overruns() const { return overruns_; }

 private:
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_;
  std::uint64_t overruns_ = 0;
};

}  // namespace hil
