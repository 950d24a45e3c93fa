// Distributions of measured times (loop periods, closed-loop latencies) for the health
// topic and a run's result: p50, p99 and max over the whole run in constant memory.
#pragma once

#include <array>
#include <cstdint>

namespace hil::dds {

/// A measured time's distribution (Heartbeat Timing), s.
struct TimingStats {
  double p50_s = 0.0, p99_s = 0.0, max_s = 0.0;
  std::uint64_t count = 0;
};

/// Times from 1 us to 100 s in logarithmic bins 1 % wide; a percentile is the mean of
/// the samples in its bin (within 1 % of the exact one, exact when they are equal), the
/// max is exact. Not thread-safe: one writer.
class TimingHistogram {
 public:
  void add(double seconds);
  TimingStats stats() const;
  std::uint64_t count() const { return count_; }

 private:
  static constexpr int kBins = 1852;  // ln(1e8) / ln(1.01) + 1
  std::array<std::uint32_t, kBins> bins_{};
  std::array<double, kBins> sums_{};  // of the samples in each bin, s
  std::uint64_t count_ = 0;
  double max_s_ = 0.0;
  int lo_ = kBins, hi_ = -1;  // occupied bins: stats() scans only these (a loop's periods fill a few)
};

}  // namespace hil::dds
