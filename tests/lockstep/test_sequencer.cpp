// The lockstep sequencer on fake ports (no DDS, no threads, a fake clock): the clock
// publishes every step once and integrates on its own answer only; responders answer
// each step once, in order; duplicates and steps ahead are set aside and counted;
// a missing answer ends the run naming the silent peer, the step and the time.
#include "hil/lockstep/sequencer.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace std::chrono_literals;
using hil::lockstep::ClockPorts;
using hil::lockstep::ClockSettings;
using hil::lockstep::Duration;
using hil::lockstep::Order;
using hil::lockstep::ResponderPorts;
using hil::lockstep::Result;
using hil::lockstep::TimePoint;

/// A clock that only moves when a port waits: waiting for nothing costs no real time.
struct FakeTime {
  TimePoint t{};
  TimePoint now() const { return t; }
  void wait_until(TimePoint deadline) { t = std::max(t, deadline); }
};

/// The plant's ports: each published step k < final is answered by the script for k
/// (a list of answer steps delivered in that order, possibly none).
struct FakeClockPorts : ClockPorts {
  FakeTime time;
  std::vector<std::vector<std::uint64_t>> script;  // answers delivered after publishing step k
  std::deque<std::uint64_t> inbox;
  std::vector<std::pair<std::uint64_t, bool>> published;
  std::vector<std::uint64_t> applied;
  std::vector<std::pair<std::uint64_t, Order>> aside;
  std::uint64_t refuse_at = UINT64_MAX;
  std::uint64_t fail_write_at = UINT64_MAX;  // the state of this step is not written
  int interrupt_after_publishes = -1;
  std::string silent = "controller";

  bool publish(std::uint64_t k, bool final, std::string* why) override {
    if (k == fail_write_at) {
      *why = "hil/plant_state not written: no room";
      return false;
    }
    published.emplace_back(k, final);
    if (k < script.size())
      for (auto a : script[k]) inbox.push_back(a);
    return true;
  }
  bool receive(TimePoint deadline, std::uint64_t* step) override {
    if (inbox.empty()) {
      time.wait_until(deadline);
      return false;
    }
    *step = inbox.front();
    inbox.pop_front();
    return true;
  }
  void set_aside(std::uint64_t step, Order why) override { aside.emplace_back(step, why); }
  bool apply(std::uint64_t k, std::string* why) override {
    if (k == refuse_at) {
      *why = "actuator state for step " + std::to_string(k) + ": gimbal_rate has 3 entries, expected 4";
      return false;
    }
    applied.push_back(k);
    return true;
  }
  std::string silent_peer(std::uint64_t) override { return silent; }
  bool interrupted() override {
    return interrupt_after_publishes >= 0 && published.size() >= static_cast<std::size_t>(interrupt_after_publishes);
  }
  TimePoint now() override { return time.now(); }
};

ClockSettings settings(std::uint64_t final_step) {
  ClockSettings s;
  s.final_step = final_step;
  s.step_timeout = 5s;
  s.dt_s = 0.01;
  return s;
}

std::vector<std::uint64_t> iota(std::uint64_t n) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t i = 0; i < n; ++i) v.push_back(i);
  return v;
}

TEST(lockstepClock, PublishesEveryStepOnceAndAppliesEachAnswerOnce) {
  FakeClockPorts p;
  for (std::uint64_t k = 0; k < 4; ++k) p.script.push_back({k});
  const Result r = run_clock(p, settings(4));
  EXPECT_EQ(r.end, Result::End::kFinished);
  EXPECT_EQ(r.step, 4u);
  ASSERT_EQ(p.published.size(), 5u);
  for (std::uint64_t k = 0; k <= 4; ++k) {
    EXPECT_EQ(p.published[k].first, k);
    EXPECT_EQ(p.published[k].second, k == 4) << "only the last step is final";
  }
  EXPECT_EQ(p.applied, iota(4));
  EXPECT_EQ(r.discarded.total(), 0u);
}

TEST(lockstepClock, DuplicatesAndStepsAheadAreSetAsideAndCountedNeverApplied) {
  FakeClockPorts p;
  // Step 0: a rogue answer for step 5 comes first. Step 1: a repeat of 0, then 1.
  // Step 2: 2, then a second 2 which is only seen while waiting for 3.
  p.script = {{5, 0}, {0, 1}, {2, 2}, {3}};
  const Result r = run_clock(p, settings(4));
  EXPECT_EQ(r.end, Result::End::kFinished);
  EXPECT_EQ(p.applied, iota(4)) << "the run is neither reordered nor aborted";
  EXPECT_EQ(r.discarded.ahead, 1u);
  EXPECT_EQ(r.discarded.duplicate, 2u);
  ASSERT_EQ(p.aside.size(), 3u) << "every sample set aside is reported to the ports";
  EXPECT_EQ(p.aside[0], std::make_pair(std::uint64_t{5}, Order::kAhead));
  EXPECT_EQ(p.aside[1], std::make_pair(std::uint64_t{0}, Order::kDuplicate));
  EXPECT_EQ(p.aside[2], std::make_pair(std::uint64_t{2}, Order::kDuplicate));
}

TEST(lockstepClock, MissingAnswerNamesTheSilentPeerTheStepAndTheTime) {
  FakeClockPorts p;
  p.script = {{0}, {1}, {}};  // nobody answers step 2
  p.silent = "gateway";
  const TimePoint start = p.time.now();
  const Result r = run_clock(p, settings(10));
  EXPECT_EQ(r.end, Result::End::kTimeout);
  EXPECT_EQ(r.step, 2u);
  EXPECT_EQ(r.reason, "gateway did not answer step 2 (t = 0.02 s) within 5 s");
  EXPECT_EQ(p.applied, iota(2));
  EXPECT_GE(p.time.now() - start, Duration(5s)) << "it waited the whole step timeout";
}

TEST(lockstepClock, AnswersForOtherStepsDoNotExtendTheWait) {
  // A flood of stale answers must not keep the clock waiting forever: the deadline is
  // the step's, not the last sample's.
  FakeClockPorts p;
  p.script = {{0}, std::vector<std::uint64_t>(1000, 0)};
  const Result r = run_clock(p, settings(3));
  EXPECT_EQ(r.end, Result::End::kTimeout);
  EXPECT_EQ(r.step, 1u);
  EXPECT_EQ(r.discarded.duplicate, 1000u);
}

TEST(lockstepClock, UnusableAnswerEndsTheRunWithTheReason) {
  FakeClockPorts p;
  for (std::uint64_t k = 0; k < 5; ++k) p.script.push_back({k});
  p.refuse_at = 3;
  const Result r = run_clock(p, settings(5));
  EXPECT_EQ(r.end, Result::End::kRefused);
  EXPECT_EQ(r.step, 3u);
  EXPECT_EQ(r.reason, "actuator state for step 3: gimbal_rate has 3 entries, expected 4");
  EXPECT_EQ(p.applied, iota(3));
}

TEST(lockstepClock, AStateNotWrittenEndsTheRunAtOnceWithTheReason) {
  // No peer can answer a step that never left: the clock does not wait out its timeout
  // to blame one of them.
  FakeClockPorts p;
  for (std::uint64_t k = 0; k < 5; ++k) p.script.push_back({k});
  p.fail_write_at = 2;
  const auto t0 = p.time.now();
  const Result r = run_clock(p, settings(5));
  EXPECT_EQ(r.end, Result::End::kWriteFailed);
  EXPECT_EQ(r.step, 2u);
  EXPECT_EQ(r.reason, "hil/plant_state not written: no room");
  EXPECT_EQ(p.applied, iota(2));
  EXPECT_EQ(p.time.now(), t0) << "no step timeout waited";
}

TEST(lockstepClock, InterruptStopsWhileWaiting) {
  FakeClockPorts p;
  p.script = {{0}, {}};
  p.interrupt_after_publishes = 2;
  const Result r = run_clock(p, settings(5));
  EXPECT_EQ(r.end, Result::End::kInterrupted);
  EXPECT_EQ(r.step, 1u);
}

TEST(lockstepClock, ASingleStepRunPublishesOnlyTheFinalState) {
  FakeClockPorts p;
  const Result r = run_clock(p, settings(0));
  EXPECT_EQ(r.end, Result::End::kFinished);
  ASSERT_EQ(p.published.size(), 1u);
  EXPECT_TRUE(p.published[0].second);
  EXPECT_TRUE(p.applied.empty());
}

/// A responder's ports: inputs (step, final) arrive in the given order.
struct FakeResponderPorts : ResponderPorts {
  FakeTime time;
  std::deque<std::pair<std::uint64_t, bool>> inputs;
  std::pair<std::uint64_t, bool> current{};
  std::vector<std::uint64_t> answered;
  std::vector<std::pair<std::uint64_t, Order>> aside;
  std::string ended;  // what clock_ended() says once the inputs ran out
  bool finished = false;
  int polls_without_input = 0;
  std::uint64_t fail_write_at = UINT64_MAX;  // the answer to this step is not written

  bool receive(TimePoint deadline, std::uint64_t* step, bool* final) override {
    if (inputs.empty()) {
      ++polls_without_input;
      time.wait_until(deadline);
      return false;
    }
    current = inputs.front();
    inputs.pop_front();
    *step = current.first;
    *final = current.second;
    return true;
  }
  bool answer(std::string* why) override {
    if (current.first == fail_write_at) {
      *why = "hil/actuator_command not written: no room";
      return false;
    }
    answered.push_back(current.first);
    return true;
  }
  void set_aside(std::uint64_t step, Order why) override { aside.emplace_back(step, why); }
  std::string clock_ended() override { return polls_without_input > 3 ? ended : ""; }
  bool clock_finished() override { return finished; }
  bool interrupted() override { return false; }
  TimePoint now() override { return time.now(); }
};

TEST(lockstepResponder, AnswersEachStepOnceInOrderUntilTheFinalInput) {
  FakeResponderPorts p;
  p.inputs = {{0, false}, {0, false}, {2, false}, {1, false}, {2, false}, {3, true}, {4, false}};
  const Result r = run_responder(p);
  EXPECT_EQ(r.end, Result::End::kFinished);
  EXPECT_EQ(p.answered, iota(4));
  ASSERT_EQ(p.aside.size(), 2u);
  EXPECT_EQ(p.aside[0], std::make_pair(std::uint64_t{0}, Order::kDuplicate));
  EXPECT_EQ(p.aside[1], std::make_pair(std::uint64_t{2}, Order::kAhead));
  EXPECT_EQ(r.discarded.duplicate, 1u);
  EXPECT_EQ(r.discarded.ahead, 1u);
  EXPECT_EQ(p.inputs.size(), 1u) << "nothing is taken after the final answer";
}

TEST(lockstepResponder, ARogueStepFarAheadNeverDisplacesTheDueOne) {
  FakeResponderPorts p;
  p.inputs = {{0, false}, {1ull << 62, false}, {1, false}, {2, true}};
  const Result r = run_responder(p);
  EXPECT_EQ(r.end, Result::End::kFinished);
  EXPECT_EQ(p.answered, iota(3));
  EXPECT_EQ(r.discarded.ahead, 1u);
}

TEST(lockstepResponder, TheClockFinishingEndsARunWithoutAFinalInput) {
  FakeResponderPorts p;  // the gateway: commands carry no final flag
  p.inputs = {{0, false}, {1, false}};
  p.ended = "plant finished";
  p.finished = true;
  const Result r = run_responder(p);
  EXPECT_EQ(r.end, Result::End::kFinished);
  EXPECT_EQ(p.answered, iota(2));
}

TEST(lockstepResponder, TheClockFailingEndsTheRunWithItsReason) {
  FakeResponderPorts p;
  p.inputs = {{0, false}};
  p.ended = "plant failed: gateway did not answer step 1 (t = 0.01 s) within 5 s";
  const Result r = run_responder(p);
  EXPECT_EQ(r.end, Result::End::kClockEnded);
  EXPECT_EQ(r.reason, p.ended);
  EXPECT_EQ(r.step, 1u);
}

TEST(lockstepResponder, AnAnswerNotWrittenEndsTheRunWithTheReason) {
  FakeResponderPorts p;
  p.inputs = {{0, false}, {1, false}, {2, true}};
  p.fail_write_at = 1;
  const Result r = run_responder(p);
  EXPECT_EQ(r.end, Result::End::kWriteFailed);
  EXPECT_EQ(r.reason, "hil/actuator_command not written: no room");
  EXPECT_EQ(r.step, 1u);
  EXPECT_EQ(p.answered, iota(1));
}

}  // namespace
