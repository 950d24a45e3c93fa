// BusThreads: every bus's job runs at once, each exactly once per run, and run() returns
// only when all have. "At once" is shown by a rendezvous that only completes when every
// job is inside it together (polled in turn, the first would wait for ever: its bounded
// wait then fails the test), never by a timing.
#include "hil/gateway/modbus/bus_threads.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace hil::gateway::modbus {
namespace {

TEST(BusThreads, EveryBusRunsItsJobAtOnceAndOncePerRound) {
  constexpr std::size_t kBuses = 5;
  BusThreads threads(kBuses);
  for (int round = 0; round < 50; ++round) {
    std::mutex m;
    std::condition_variable cv;
    std::size_t inside = 0;
    std::vector<int> ran(kBuses, 0);
    std::vector<bool> met(kBuses, false);
    std::vector<std::thread::id> who(kBuses);
    threads.run([&](std::size_t b) {
      std::unique_lock<std::mutex> lock(m);
      ++ran[b];
      who[b] = std::this_thread::get_id();
      ++inside;
      cv.notify_all();
      met[b] = cv.wait_for(lock, std::chrono::seconds(10), [&] { return inside == kBuses; });
    });
    // run() returned: every job finished, none twice.
    for (std::size_t b = 0; b < kBuses; ++b) {
      EXPECT_EQ(ran[b], 1) << "round " << round << ", bus " << b;
      EXPECT_TRUE(met[b]) << "round " << round << ", bus " << b << " never met the others: the buses ran in turn";
    }
    EXPECT_EQ(who[0], std::this_thread::get_id()) << "bus 0 runs on the caller's thread";
    for (std::size_t b = 1; b < kBuses; ++b) EXPECT_NE(who[b], who[0]) << "bus " << b;
  }
}

TEST(BusThreads, OneBusRunsOnTheCallerAndNoneRunsNothing) {
  BusThreads one(1);
  std::thread::id who;
  int ran = 0;
  one.run([&](std::size_t b) {
    EXPECT_EQ(b, 0u);
    ++ran;
    who = std::this_thread::get_id();
  });
  EXPECT_EQ(ran, 1);
  EXPECT_EQ(who, std::this_thread::get_id());
  BusThreads none(0);
  none.run([&](std::size_t) { ++ran; });
  EXPECT_EQ(ran, 1);
}

TEST(BusThreads, DestroyedWithoutARunOrAfterManyItJoinsItsThreads) {
  { BusThreads idle(4); }
  std::atomic<int> jobs{0};
  {
    BusThreads busy(3);
    for (int i = 0; i < 1000; ++i) busy.run([&](std::size_t) { jobs.fetch_add(1); });
  }
  EXPECT_EQ(jobs.load(), 3000);
}

}  // namespace
}  // namespace hil::gateway::modbus
