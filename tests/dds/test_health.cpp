// Health (heartbeat publisher) and PeerTable (heartbeat reader) across two
// participants.
#include "dds_test_util.hpp"
#include "../support/wait_for_heartbeat.hpp"

#include "hil/core/types.hpp"
#include "hil/dds/health.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

namespace {

using namespace std::chrono_literals;
using hil::dds::Health;
using hil::dds::Participant;
using hil::dds::PeerTable;
using hil::dds::ProcessState;
using hil::dds::Role;
using hil::dds::test::as;
using hil::dds::test::private_cfg;
using hil::test::TestDomain;
using hil::test::wait_for_heartbeat;

TEST(ddsHealth, StateNames) {
  EXPECT_STREQ(hil::dds::to_string(ProcessState::kStarting), "starting");
  EXPECT_STREQ(hil::dds::to_string(ProcessState::kReady), "ready");
  EXPECT_STREQ(hil::dds::to_string(ProcessState::kRunning), "running");
  EXPECT_STREQ(hil::dds::to_string(ProcessState::kFinished), "finished");
  EXPECT_STREQ(hil::dds::to_string(ProcessState::kFailed), "failed");
}

TEST(ddsHealth, HeartbeatsAreSeenWithRoleStateAndProgress) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("plant-hb", Role::kPlant));
  Participant b(private_cfg(domain.id()), as("monitor-peers", Role::kMonitor));
  PeerTable table(b);
  EXPECT_FALSE(table.ready("plant-hb"));
  EXPECT_TRUE(std::isinf(table.silence_s("plant-hb")));
  hil::Heartbeat hb;
  EXPECT_FALSE(table.get("plant-hb", hb));

  Health health(a, 0.05);
  // Periodic heartbeats arrive without any state change.
  ASSERT_TRUE(wait_for_heartbeat(table, "plant-hb", [](const hil::Heartbeat&) { return true; }))
      << "no heartbeat from plant-hb";
  ASSERT_TRUE(table.get("plant-hb", hb));
  EXPECT_EQ(hb.header().source().to_string(), "plant-hb");
  EXPECT_EQ(hb.role().to_string(), "plant");
  EXPECT_EQ(hb.pid(), static_cast<std::uint32_t>(::getpid()));
  EXPECT_EQ(hb.state(), static_cast<std::uint32_t>(ProcessState::kStarting));
  EXPECT_FALSE(hb.endpoints_matched());
  EXPECT_FALSE(table.ready("plant-hb"));
  EXPECT_LT(table.silence_s("plant-hb"), 5.0);
  // Nobody else is heard.
  EXPECT_FALSE(table.get("tool-peers", hb));

  // Ready but not matched: not ready for the run.
  health.set_state(ProcessState::kReady);
  ASSERT_TRUE(wait_for_heartbeat(table, "plant-hb", [](const hil::Heartbeat& h) { return h.state() == 1u; }));
  EXPECT_FALSE(table.ready("plant-hb"));

  health.set_matched(true);
  health.set_step(42);
  health.set_faults(hil::kFaultWatchdog | hil::kFaultBackend);
  health.set_message("stepping");
  health.set_state(ProcessState::kRunning);
  ASSERT_TRUE(wait_for_heartbeat(table, "plant-hb", [](const hil::Heartbeat& h) { return h.state() == 2u; }));
  ASSERT_TRUE(table.get("plant-hb", hb));
  EXPECT_TRUE(hb.endpoints_matched());
  EXPECT_EQ(hb.last_step(), 42u);
  EXPECT_EQ(hb.header().step(), 42u);
  EXPECT_EQ(hb.fault_bits(), static_cast<std::uint32_t>(hil::kFaultWatchdog | hil::kFaultBackend));
  EXPECT_EQ(hb.message().to_string(), "stepping");
  EXPECT_TRUE(table.ready("plant-hb"));

  health.set_state(ProcessState::kFinished);
  ASSERT_TRUE(wait_for_heartbeat(table, "plant-hb", [](const hil::Heartbeat& h) { return h.state() == 3u; }));
  EXPECT_FALSE(table.ready("plant-hb"));

  health.set_message(std::string(200, 'x'));  // longer than string<128>
  health.set_state(ProcessState::kFailed);
  ASSERT_TRUE(wait_for_heartbeat(table, "plant-hb", [](const hil::Heartbeat& h) { return h.state() == 4u; }));
  ASSERT_TRUE(table.get("plant-hb", hb));
  EXPECT_EQ(hb.message().to_string(), std::string(125, 'x') + "...") << "cut visibly";
  EXPECT_FALSE(table.ready("plant-hb"));
}

TEST(ddsHealth, SilenceGrowsAfterTheHealthObjectIsDestroyed) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("gateway-sil", Role::kGateway));
  Participant b(private_cfg(domain.id()), as("monitor-sil", Role::kMonitor));
  PeerTable table(b);
  auto health = std::make_unique<Health>(a, 0.05);
  ASSERT_TRUE(wait_for_heartbeat(table, "gateway-sil",
                                 [](const hil::Heartbeat& h) { return h.role().to_string() == "gateway"; }));
  // Alive: heard again and again, the silence stays far below the waiting time.
  std::this_thread::sleep_for(600ms);
  table.poll();
  EXPECT_LT(table.silence_s("gateway-sil"), 0.45) << "heartbeats stopped while Health was alive";

  health.reset();  // no more heartbeats
  table.poll();    // drain what was already sent
  const double s0 = table.silence_s("gateway-sil");
  std::this_thread::sleep_for(600ms);
  table.poll();
  const double s1 = table.silence_s("gateway-sil");
  EXPECT_GE(s1, 0.59);
  EXPECT_GE(s1 - s0, 0.55);
  hil::Heartbeat hb;
  EXPECT_TRUE(table.get("gateway-sil", hb)) << "the last heartbeat is still known";
}

}  // namespace
