// The plant's clock and the schedule that follows it (ClockFollower), and the wall-clock
// Pacer at a time scale. No timing is asserted beyond what sleeping guarantees (a
// sleep is never shorter than asked).
#include "dds_test_util.hpp"

#include "hil/convert/convert.hpp"
#include "hil/dds/sim_clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace {

using namespace std::chrono_literals;
using hil::dds::ClockFollower;
using hil::dds::Participant;
using hil::dds::Role;
using hil::dds::test::as;
using hil::dds::test::private_cfg;
using hil::dds::test::wait_until;
using hil::test::TestDomain;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

hil::SimClock tick(double t, double scale, const char* source = "plant") {
  return hil::convert::to_idl(hil::SimClockData{static_cast<std::uint64_t>(std::lround(t / 0.01)), t, scale}, source);
}

TEST(ddsSimClock, AScaledPacerRunsItsPeriodsFasterOrSlowerOnTheWall) {
  {
    const auto t0 = Clock::now();
    hil::Pacer p(0.01, 2.0);  // 10 ms of sim time in 5 ms of wall time
    for (int i = 0; i < 10; ++i) p.wait();
    EXPECT_GE(since(t0), 10 * 0.005);
    EXPECT_GE(p.now_s(), 2.0 * 10 * 0.005 * (1 - 1e-9)) << "sim time = 2 x wall time";
    EXPECT_LE(p.now_s(), 2.0 * since(t0));
  }
  {
    const auto t0 = Clock::now();
    hil::Pacer p(0.004, 0.5);  // 4 ms of sim time in 8 ms of wall time
    for (int i = 0; i < 5; ++i) p.wait();
    EXPECT_GE(since(t0), 5 * 0.008);
    EXPECT_LE(p.now_s(), 0.5 * since(t0));
  }
}

// A loop that acts once per period on its input's arrival: an input that came while the
// loop slept (before the period began) moves the boundaries so that inputs come a quarter
// period after them; one that came within the period, or more than a period ago, does not.
TEST(ddsSimClock, TheWallScheduleLocksItsPhaseToItsInput) {
  using namespace std::chrono;
  hil::Pacer p(0.01);
  p.wait();
  const auto start = p.period_end() - milliseconds(10);
  p.align(start + milliseconds(3));  // came within the period: acted on at arrival
  EXPECT_EQ(p.period_end(), start + milliseconds(10));
  p.align(start - milliseconds(11));  // older than a period: late, not early
  EXPECT_EQ(p.period_end(), start + milliseconds(10));
  EXPECT_EQ(p.aligned(), 0u);
  const auto arrived = start - milliseconds(3);  // waited 3 ms for this boundary
  p.align(arrived);
  EXPECT_EQ(p.aligned(), 1u);
  EXPECT_EQ(p.period_end(), arrived - microseconds(2500) + milliseconds(10)) << "boundaries a quarter period before inputs";
  EXPECT_EQ(p.wait(), 0u) << "moving the phase drops no period";
  EXPECT_EQ(p.overruns(), 0u);
}

// Inputs at another rate than the loop's have no phase to lock to: fed faster, one comes
// during every sleep, and moving the boundaries to each would make the loop run at its
// inputs' rate instead of its own.
TEST(ddsSimClock, TheWallScheduleKeepsItsPhaseWhenItsInputsComeAtAnotherRate) {
  using namespace std::chrono;
  for (const double input_s : {0.005, 0.02}) {
    hil::Pacer p(0.01);
    p.set_input_period(input_s);
    p.wait();
    const auto end = p.period_end();
    p.align(end - milliseconds(13));  // waited 3 ms for the boundary: would move it at the loop's rate
    EXPECT_EQ(p.period_end(), end) << "inputs every " << input_s << " s";
    EXPECT_EQ(p.aligned(), 0u);
  }
  hil::Pacer same(0.01);
  same.set_input_period(0.01);
  same.wait();
  const auto end = same.period_end();
  same.align(end - milliseconds(13));
  EXPECT_EQ(same.aligned(), 1u) << "at its own rate it locks";
  EXPECT_EQ(same.period_end(), end - milliseconds(3) - microseconds(2500));
}

TEST(ddsSimClock, AsFastAsPossibleNeverSleepsAndCountsItsPeriods) {
  const auto t0 = Clock::now();
  hil::Pacer p(0.01, 0.0);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(p.wait(), 0u);
  EXPECT_DOUBLE_EQ(p.now_s(), 10.0) << "1000 periods of 10 ms";
  EXPECT_EQ(p.overruns(), 0u);
  EXPECT_EQ(p.periods().count, 999u);
  EXPECT_LT(since(t0), 5.0) << "1000 sleeps of 10 ms would take 10 s";
}

// Periods start when the plant's clock has passed them; a jump drops the periods it
// skips; a silent clock hands the loop back; ticks of another writer or unusable ones
// are refused and counted.
TEST(ddsSimClock, TheFollowerStartsAPeriodWhenThePlantsClockPassesIt) {
  TestDomain domain;
  Participant plant(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant intruder(private_cfg(domain.id()), as("intruder", Role::kPlant));
  Participant ctrl(private_cfg(domain.id()), as("controller", Role::kController));
  auto w = plant.writer<hil::SimClock>();
  auto w2 = intruder.writer<hil::SimClock>();
  ClockFollower f(ctrl, 0.01, [](const hil::dds::Origin& o) { return o.process == "plant"; }, 300ms);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && w2->matched() == 1; }));

  // Silent clock: back after the silent wait, nothing begun.
  EXPECT_EQ(f.wait(), 0u);
  EXPECT_FALSE(f.heard());

  ASSERT_TRUE(w->write(tick(0.0, 2.0)));
  EXPECT_EQ(f.wait(), 0u);  // the first tick starts period 0
  ASSERT_TRUE(f.heard());
  EXPECT_EQ(f.periods().count, 0u);

  // Half a period later: the next period has not begun when wait() hands back.
  ASSERT_TRUE(w->write(tick(0.005, 2.0)));
  EXPECT_EQ(f.wait(), 0u);
  EXPECT_EQ(f.periods().count, 0u) << "period 1 must not start at t = 0.005";
  EXPECT_GE(f.now_s(), 0.005);

  ASSERT_TRUE(w->write(tick(0.01, 2.0)));
  EXPECT_EQ(f.wait(), 0u);
  EXPECT_EQ(f.periods().count, 1u) << "period 1 starts at t = 0.01";
  EXPECT_EQ(f.overruns(), 0u);

  // A jump to 0.05: periods 2, 3 and 4 are dropped, period 5 starts.
  ASSERT_TRUE(w->write(tick(0.05, 2.0)));
  EXPECT_EQ(f.wait(), 3u);
  EXPECT_EQ(f.overruns(), 3u);
  EXPECT_EQ(f.periods().count, 2u);
  const double t = f.now_s();
  EXPECT_GE(t, 0.05);
  EXPECT_GE(f.now_s(), t) << "the follower's time never goes back";
  EXPECT_GE(f.period_end(), Clock::now() - 1ms);

  // Another writer's tick, a tick that is not finite, a negative scale: refused, and
  // none of them starts period 6.
  ASSERT_TRUE(w2->write(tick(0.06, 2.0, "intruder")));
  ASSERT_TRUE(w->write(tick(std::nan(""), 2.0)));
  ASSERT_TRUE(w->write(tick(0.06, -1.0)));
  ASSERT_TRUE(wait_until([&] {
    f.wait();
    return f.refused() == 3;
  }));
  EXPECT_EQ(f.periods().count, 2u) << "no period began";
  EXPECT_EQ(f.ticks(), 4u);

  ASSERT_TRUE(w->write(tick(0.06, 2.0)));
  EXPECT_EQ(f.wait(), 0u);
  EXPECT_EQ(f.periods().count, 3u);
}

// While the plant's clock is silent (the plant died), the follower's time goes on at
// the tick's scale, so a gateway's watchdog still expires.
TEST(ddsSimClock, TheFollowersTimeGoesOnWhenTheClockFallsSilent) {
  TestDomain domain;
  Participant plant(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant gw(private_cfg(domain.id()), as("gateway", Role::kGateway));
  auto w = plant.writer<hil::SimClock>();
  ClockFollower f(gw, 0.01, [](const hil::dds::Origin&) { return true; }, 20ms);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1; }));
  ASSERT_TRUE(w->write(tick(1.0, 0.5)));
  // Matching is one-sided (the writer may see the reader first): wait until it is heard.
  ASSERT_TRUE(wait_until([&] {
    f.wait();
    return f.heard();
  }));
  const auto t0 = Clock::now();
  for (int i = 0; i < 5; ++i) f.wait();  // silent: each hands back after 20 ms
  EXPECT_GE(since(t0), 5 * 0.02);
  EXPECT_GE(f.now_s(), 1.0 + 0.5 * 5 * 0.02 * (1 - 1e-9)) << "half a second of sim time per wall second";
  EXPECT_EQ(f.periods().count, 0u);

  // A plant that rejoins after more than a second continues the bench's clock, behind
  // the follower's time: that goes on from where it is, never back, and periods start
  // again from the new clock.
  while (since(t0) < 1.2) f.wait();
  const double before = f.now_s();
  ASSERT_GT(before, 1.5);
  ASSERT_TRUE(w->write(tick(1.01, 0.5)));
  f.wait();
  EXPECT_GE(f.now_s(), before) << "never backwards";
  EXPECT_EQ(f.periods().count, 1u) << "period 1 of the new clock started at t = 1.01";
  ASSERT_TRUE(w->write(tick(1.02, 0.5)));
  f.wait();
  EXPECT_EQ(f.periods().count, 2u);
  EXPECT_GE(f.now_s(), before + 0.01 * (1 - 1e-9)) << "and on with the new clock";
}

}  // namespace
