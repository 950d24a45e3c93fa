// The gateway's README tables are the declarations': one table for section gateway and
// one per drive backend of the build (gateway.sim, gateway.modbus), each backend's with a
// note of the gateway.backend it applies to, and the README holds exactly them.
#include "hil/gateway/backends.hpp"
#include "hil/params/catalog.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string readme() {
  std::ifstream in(std::string(HIL_SOURCE_DIR) + "/README.md", std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(GatewayTables, TheReadmeHoldsTheGeneratedTables) {
  const std::string text = readme();
  ASSERT_FALSE(text.empty());
  for (const std::string section : {"gateway", "gateway.sim", "gateway.modbus"}) {
    const std::string block = hil::params::readme_block(section);
    EXPECT_NE(text.find(block), std::string::npos)
        << "README's keys:" << section << " differs from the declarations; run build/bin/hil-params --update README.md\n"
        << block;
  }
}

TEST(GatewayTables, OneTablePerBackendEachNamingItsBackend) {
  const auto sections = hil::params::table_sections();
  for (const auto& name : hil::gateway::backends().names()) {
    const std::string section = "gateway." + name;
    EXPECT_NE(std::find(sections.begin(), sections.end(), section), sections.end()) << section;
    const std::string block = hil::params::readme_block(section);
    EXPECT_NE(block.find("(applies with `backend: " + name + "`)"), std::string::npos) << block;
    // Its keys are in its own table, not in the gateway's.
    EXPECT_EQ(hil::params::readme_block("gateway").find("| `" + name + "."), std::string::npos);
  }
  const std::string modbus = hil::params::readme_block("gateway.modbus");
  EXPECT_NE(modbus.find("| `layout.target_velocity.address` | 0x60FF | [-1, 65535], decimal or 0x hex |"),
            std::string::npos)
      << modbus;
  EXPECT_NE(modbus.find("| `drive_watchdog_s` | none | [0, 65.535] | s |"), std::string::npos) << modbus;
  const std::string sim = hil::params::readme_block("gateway.sim");
  EXPECT_NE(sim.find("| `faults.error_code` | 0x7500 |"), std::string::npos) << sim;
  const std::string gw = hil::params::readme_block("gateway");
  EXPECT_NE(gw.find("| `backend` | `sim` | sim \\| modbus |"), std::string::npos) << gw;
  EXPECT_NE(gw.find("| `watchdog_s` | 0.1 | [1e-06, 3600] | s |"), std::string::npos) << gw;
  EXPECT_NE(gw.find("| `gimbal_drives[].cmg` | drive i | [1, 16] |"), std::string::npos) << gw;
  EXPECT_NE(gw.find("| `stepper.angle_limits_deg` | [-180, 180] |"), std::string::npos) << gw;
}
