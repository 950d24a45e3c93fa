#include "hil/dds/timing.hpp"

#include <algorithm>
#include <cmath>

namespace hil::dds {

namespace {
constexpr double kMin = 1e-6;
const double kLogStep = std::log(1.01);
}  // namespace

void TimingHistogram::add(double seconds) {
  if (!std::isfinite(seconds)) return;
  const double s = std::max(seconds, kMin);
  const int bin = std::min(kBins - 1, static_cast<int>(std::log(s / kMin) / kLogStep));
  ++bins_[static_cast<std::size_t>(bin)];
  sums_[static_cast<std::size_t>(bin)] += seconds;
  lo_ = std::min(lo_, bin);
  hi_ = std::max(hi_, bin);
  ++count_;
  max_s_ = std::max(max_s_, seconds);
}

TimingStats TimingHistogram::stats() const {
  TimingStats t;
  t.count = count_;
  t.max_s = max_s_;
  if (count_ == 0) return t;
  auto quantile = [this](double q) {
    const auto want = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (int i = lo_; i <= hi_; ++i) {
      seen += bins_[static_cast<std::size_t>(i)];
      // The mean of the bin's samples: within the bin's 1 %, exact when they are equal.
      if (seen >= std::max<std::uint64_t>(want, 1))
        return sums_[static_cast<std::size_t>(i)] / static_cast<double>(bins_[static_cast<std::size_t>(i)]);
    }
    return max_s_;
  };
  t.p50_s = quantile(0.50);
  t.p99_s = quantile(0.99);
  return t;
}

}  // namespace hil::dds
