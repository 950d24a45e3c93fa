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
