// The stall guard: a marked call into Fast DDS that never returns ends the process with
// a reason and exit code 2 instead of a silent hang (docs/fastdds.md#monitor-deadlock).
#include "hil/dds/stall_guard.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace {

using hil::dds::kStallLimit_s;
using hil::dds::StallScope;

const auto kPastTheLimit = std::chrono::duration<double>(kStallLimit_s + 3.0);

TEST(StallGuardDeathTest, ACallStuckPastTheLimitEndsTheProcessNamingIt) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        // More threads than slots came and went first: each gave its slot back.
        for (int i = 0; i < 40; ++i) std::thread([] { const StallScope s("writing", "hil/heartbeat"); }).join();
        std::thread([] {
          const StallScope stuck("writing", "hil/plant_state");
          std::this_thread::sleep_for(kPastTheLimit);
        }).join();
        std::_Exit(0);
      },
      testing::ExitedWithCode(2), "stuck [0-9]+ s inside Fast DDS writing hil/plant_state .*monitor-deadlock");
}

TEST(StallGuardDeathTest, CallsThatReturnAreNeverCounted) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        for (int i = 0; i < 3; ++i) {
          const StallScope outer("writing", "hil/actuator_state");
          const StallScope nested("deleting participant", "gateway");  // inside the outer one: not its own
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        std::thread other([] { const StallScope s("writing", "hil/heartbeat"); });
        other.join();
        std::this_thread::sleep_for(kPastTheLimit);
        std::_Exit(0);
      },
      testing::ExitedWithCode(0), "");
}

}  // namespace
