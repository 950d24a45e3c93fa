// The distributions reported on the health topic: percentiles within the 1 % bins, exact
// for equal samples, the max exact; the Pacer's measured periods.
#include "hil/dds/pacer.hpp"
#include "hil/dds/timing.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

TEST(ddsTiming, PercentilesOfEqualSamplesAreExact) {
  hil::dds::TimingHistogram h;
  for (int i = 0; i < 300; ++i) h.add(0.010);
  const auto t = h.stats();
  EXPECT_EQ(t.count, 300u);
  EXPECT_NEAR(t.p50_s, 0.010, 1e-12);  // the mean of equal samples: exact up to rounding
  EXPECT_NEAR(t.p99_s, 0.010, 1e-12);
  EXPECT_DOUBLE_EQ(t.max_s, 0.010);
}

TEST(ddsTiming, PercentilesAreWithinOnePercentAndTheMaxIsExact) {
  hil::dds::TimingHistogram h;
  // 1..1000 us: p50 500 us, p99 990 us, max 1000 us.
  for (int i = 1; i <= 1000; ++i) h.add(i * 1e-6);
  const auto t = h.stats();
  EXPECT_NEAR(t.p50_s, 500e-6, 5e-6);
  EXPECT_NEAR(t.p99_s, 990e-6, 9.9e-6);
  EXPECT_DOUBLE_EQ(t.max_s, 1000e-6);
  // A single outlier moves the max, not the p99.
  h.add(0.5);
  EXPECT_DOUBLE_EQ(h.stats().max_s, 0.5);
  EXPECT_NEAR(h.stats().p99_s, 990e-6, 1.2e-5);
  // Nothing measured: zeros; a NaN is not a time.
  hil::dds::TimingHistogram e;
  e.add(std::nan(""));
  EXPECT_EQ(e.stats().count, 0u);
  EXPECT_EQ(e.stats().p99_s, 0.0);
}

TEST(ddsTiming, ThePacerMeasuresItsPeriods) {
  hil::Pacer p(0.002);
  for (int i = 0; i < 20; ++i) p.wait();
  const auto t = p.periods();
  EXPECT_EQ(t.count, 19u);  // wake-up to wake-up
  EXPECT_GT(t.p50_s, 0.0);
  EXPECT_LE(t.p50_s, t.p99_s);
  EXPECT_LE(t.p99_s, t.max_s);
}

}  // namespace
