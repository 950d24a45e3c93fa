// The run topology of hil::app and its --clock override. No DDS traffic.
// (The dds and run section loaders are tested without DDS in tests/run.)
#include "hil/config/config.hpp"
#include "hil/dds/app.hpp"
#include "hil/run/run_config.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using hil::config::Document;

// ------------------------------------------------------------------ run topology

const std::vector<std::string> kPeers = {"plant", "controller", "gateway", "recorder"};

TEST(ddsApp, RoleOfStripsTheSuffix) {
  EXPECT_EQ(hil::app::role_of("plant"), "plant");
  EXPECT_EQ(hil::app::role_of("recorder-2"), "recorder");
  EXPECT_EQ(hil::app::role_of("gateway-left-1"), "gateway");
  EXPECT_EQ(hil::app::role_of(""), "");
}

TEST(ddsApp, ReadersAndWritersOfTheStandardPeerList) {
  using hil::app::readers_of;
  using hil::app::writers_of;
  // plant_state: plant -> controller, recorder
  EXPECT_EQ(readers_of("plant_state", kPeers, "plant"), 2);
  EXPECT_EQ(readers_of("plant_state", kPeers, "controller"), 1);  // self not counted
  EXPECT_EQ(writers_of("plant_state", kPeers, "controller"), 1);
  EXPECT_EQ(writers_of("plant_state", kPeers, "recorder"), 1);
  EXPECT_EQ(writers_of("plant_state", kPeers, "plant"), 0);
  // actuator_command: controller -> gateway, plant
  EXPECT_EQ(readers_of("actuator_command", kPeers, "controller"), 2);
  EXPECT_EQ(writers_of("actuator_command", kPeers, "gateway"), 1);
  EXPECT_EQ(writers_of("actuator_command", kPeers, "plant"), 1);
  EXPECT_EQ(writers_of("actuator_command", kPeers, "controller"), 0);
  // actuator_state: gateway -> plant, recorder
  EXPECT_EQ(readers_of("actuator_state", kPeers, "gateway"), 2);
  EXPECT_EQ(writers_of("actuator_state", kPeers, "plant"), 1);
  EXPECT_EQ(writers_of("actuator_state", kPeers, "recorder"), 1);
  EXPECT_EQ(readers_of("actuator_state", kPeers, "plant"), 1);
  // controller_status: controller -> recorder
  EXPECT_EQ(readers_of("controller_status", kPeers, "controller"), 1);
  EXPECT_EQ(writers_of("controller_status", kPeers, "recorder"), 1);
  EXPECT_EQ(readers_of("controller_status", kPeers, "recorder"), 0);
  // Topics outside the table have no expected endpoints.
  EXPECT_EQ(readers_of("heartbeat", kPeers, "plant"), 0);
  EXPECT_EQ(writers_of("no_such_topic", kPeers, "plant"), 0);
}

TEST(ddsApp, PeersWithoutRecorderAndSuffixedNames) {
  using hil::app::readers_of;
  const std::vector<std::string> three = {"plant", "controller", "gateway"};
  EXPECT_EQ(readers_of("plant_state", three, "plant"), 1);
  EXPECT_EQ(readers_of("controller_status", three, "controller"), 0);
  const std::vector<std::string> two_rec = {"plant", "controller", "gateway", "recorder-1", "recorder-2"};
  EXPECT_EQ(readers_of("plant_state", two_rec, "plant"), 3);
  EXPECT_EQ(readers_of("plant_state", two_rec, "recorder-1"), 2);  // controller, recorder-2
  EXPECT_EQ(hil::app::writers_of("actuator_state", two_rec, "recorder-2"), 1);
}

// ------------------------------------------------------------------ run config

TEST(ddsRunConfig, CommandLineClockOverridesTheFile) {
  const auto doc = Document::parse("run:\n  clock: lockstep\n  dt_s: 0.01\n  duration_s: 1\n");
  hil::app::Args args;
  args.clock = "realtime";
  EXPECT_EQ(hil::app::run_config(doc, args).clock, hil::ClockMode::kRealtime);
  args.clock.clear();
  EXPECT_EQ(hil::app::run_config(doc, args).clock, hil::ClockMode::kLockstep);
}

}  // namespace
