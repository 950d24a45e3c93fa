// The topology table: every topic once, with a writer and its readers, typed endpoints
// that find their row, roles parsed from process names.
#include "hil/dds/lab_security.hpp"
#include "hil/dds/topology.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace {

using hil::dds::Qos;
using hil::dds::Role;
using hil::dds::Topic;

TEST(ddsTopology, EveryTopicOnceWithAWriterAndAReader) {
  std::set<std::string> names, types;
  for (const auto& t : hil::dds::topics()) {
    EXPECT_TRUE(names.insert(t.name).second) << t.name << " twice";
    EXPECT_TRUE(types.insert(t.type).second) << t.type << " twice";
    EXPECT_EQ(std::string(t.name).rfind("hil/", 0), 0u) << t.name;
    EXPECT_FALSE(t.writers.str().empty()) << t.name << " has no writer";
    EXPECT_FALSE(t.readers.str().empty()) << t.name << " has no reader";
    EXPECT_NE(std::string(t.meaning), "");
    EXPECT_EQ(hil::dds::find_topic(t.name), &t);
  }
  EXPECT_EQ(names.size(), 8u);
  EXPECT_EQ(hil::dds::find_topic("hil/plant_sate"), nullptr) << "a misspelled topic is no topic";
}

TEST(ddsTopology, TypedEndpointsFindTheirRow) {
  EXPECT_STREQ(Topic<hil::PlantState>::info().name, "hil/plant_state");
  EXPECT_STREQ(Topic<hil::PlantState>::info().type, "hil::PlantState");
  EXPECT_STREQ(Topic<hil::EmergencyStop>::info().name, "hil/emergency_stop");
  EXPECT_STREQ(Topic<hil::Heartbeat>::info().name, "hil/heartbeat");
  // The generated type names are what another vendor must use: module::Struct.
  hil::PlantStatePubSubType ps;
  EXPECT_EQ(std::string(ps.getName()), Topic<hil::PlantState>::info().type);
}

TEST(ddsTopology, TheLockstepLoopAndWhoMayCommand) {
  const auto& state = Topic<hil::PlantState>::info();
  const auto& cmd = Topic<hil::ActuatorCommand>::info();
  const auto& act = Topic<hil::ActuatorState>::info();
  EXPECT_TRUE(state.writers.has(Role::kPlant) && state.readers.has(Role::kController));
  EXPECT_TRUE(cmd.writers.has(Role::kController) && cmd.readers.has(Role::kGateway));
  EXPECT_TRUE(act.writers.has(Role::kGateway) && act.readers.has(Role::kPlant));
  // Only the controller commands the drives, only operators stop them.
  EXPECT_EQ(cmd.writers.str(), "controller");
  EXPECT_EQ(Topic<hil::EmergencyStop>::info().writers.str(), "operator");
  EXPECT_EQ(Topic<hil::AttitudeTarget>::info().writers.str(), "operator");
  EXPECT_EQ(act.writers.str(), "gateway");
  for (const auto* t : {&state, &cmd, &act}) {
    EXPECT_TRUE(t->handshake);
    EXPECT_EQ(t->qos(hil::ClockMode::kLockstep), Qos::kStream) << t->name << ": lockstep loses nothing";
    EXPECT_EQ(t->qos(hil::ClockMode::kRealtime), Qos::kLatest) << t->name;
  }
  EXPECT_FALSE(Topic<hil::Heartbeat>::info().handshake);
  EXPECT_EQ(Topic<hil::AttitudeTarget>::info().qos(hil::ClockMode::kRealtime), Qos::kCommand);
}

TEST(ddsTopology, MonitorsReadStreamsBestEffortAndCommandsAsTheyAre) {
  using hil::dds::find_topic;
  for (const auto& t : hil::dds::topics()) {
    if (t.realtime == Qos::kLatest) EXPECT_EQ(t.monitor(), Qos::kMonitor) << t.name;
    else EXPECT_EQ(t.monitor(), t.realtime) << t.name;
    EXPECT_NE(t.lockstep, Qos::kMonitor) << t.name << ": the monitor profile is no topic's own";
  }
  EXPECT_EQ(find_topic("hil/plant_state")->monitor(), Qos::kMonitor);
  EXPECT_EQ(find_topic("hil/emergency_stop")->monitor(), Qos::kCommand) << "a late monitor gets the latched e-stop";
  EXPECT_EQ(find_topic("hil/heartbeat")->monitor(), Qos::kHeartbeat);
  EXPECT_STREQ(hil::dds::qos_name(Qos::kMonitor), "monitor");
}

TEST(ddsTopology, RolesFromProcessNames) {
  EXPECT_EQ(hil::dds::role_of("plant"), Role::kPlant);
  EXPECT_EQ(hil::dds::role_of("recorder-2"), Role::kRecorder);
  EXPECT_EQ(hil::dds::role_of("gateway-left-1"), Role::kGateway);
  EXPECT_FALSE(hil::dds::role_of("").has_value());
  EXPECT_FALSE(hil::dds::role_of("plants").has_value());
  EXPECT_FALSE(hil::dds::role_of("tool").has_value());
  EXPECT_EQ(hil::dds::role_names(), "plant | controller | gateway | operator | recorder | monitor");
  for (int i = 0; i < hil::dds::kRoleCount; ++i) {
    const auto r = static_cast<Role>(i);
    EXPECT_EQ(hil::dds::parse_role(hil::dds::role_name(r)), r);
  }
}

// The README and the interface document show the table itself, never a copy that drifts.
TEST(ddsTopology, DocumentsShowTheTableAsDeclared) {
  for (const char* doc : {"README.md", "docs/interface.md"}) {
    std::ifstream f(std::string(HIL_SOURCE_DIR) + "/" + doc);
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    const std::string open = "<!-- topology: generated from services/dds/include/hil/dds/topology.hpp; a test keeps it equal -->\n";
    const auto a = text.find(open);
    const auto b = text.find("<!-- /topology -->");
    ASSERT_NE(a, std::string::npos) << doc << " has no topology marker";
    ASSERT_NE(b, std::string::npos) << doc << " has no end marker";
    EXPECT_EQ(text.substr(a + open.size(), b - a - open.size()), hil::dds::topology_markdown())
        << doc << ": replace the table between the markers with:\n"
        << hil::dds::topology_markdown();
  }
}

}  // namespace

// The lab's grants are the table's rows: only the controller writes the drives' commands,
// only an operator the e-stop and targets, a recorder or monitor nothing but its heartbeat.
TEST(ddsLabSecurity, GrantsFollowTheTable) {
  using hil::dds::lab_grant;
  using hil::dds::Role;
  auto writes = [](Role r, const std::string& topic) {
    const auto g = lab_grant(r);
    return std::find(g.publish.begin(), g.publish.end(), topic) != g.publish.end();
  };
  for (int i = 0; i < hil::dds::kRoleCount; ++i) {
    const Role r = static_cast<Role>(i);
    EXPECT_EQ(writes(r, "hil/actuator_command"), r == Role::kController) << hil::dds::role_name(r);
    EXPECT_EQ(writes(r, "hil/emergency_stop"), r == Role::kOperator) << hil::dds::role_name(r);
    EXPECT_EQ(writes(r, "hil/attitude_target"), r == Role::kOperator) << hil::dds::role_name(r);
    EXPECT_EQ(writes(r, "hil/actuator_state"), r == Role::kGateway) << hil::dds::role_name(r);
    EXPECT_TRUE(writes(r, "hil/heartbeat"));
  }
  for (Role r : {Role::kRecorder, Role::kMonitor}) EXPECT_EQ(lab_grant(r).publish, std::vector<std::string>{"hil/heartbeat"});
  const auto monitor = lab_grant(Role::kMonitor);
  EXPECT_EQ(monitor.subscribe.size(), hil::dds::topics().size());  // it reads everything

  const auto gov = hil::dds::lab_governance(hil::security::Protection::kEncrypt);
  ASSERT_EQ(gov.rules.size(), hil::dds::topics().size() + 1);
  EXPECT_EQ(gov.rules.back().topic, "*");  // the rest of the domain: access control, no grant
  for (const auto& rule : gov.rules) {
    EXPECT_TRUE(rule.read_access_control && rule.write_access_control) << rule.topic;
    const auto* t = hil::dds::find_topic(rule.topic);
    const bool command = t && t->guard == hil::dds::Guard::kCommand;
    EXPECT_EQ(rule.data, command ? hil::security::Protection::kEncrypt : hil::security::Protection::kNone) << rule.topic;
  }
  EXPECT_EQ(hil::dds::find_topic("hil/actuator_command")->guard, hil::dds::Guard::kCommand);
  EXPECT_EQ(hil::dds::find_topic("hil/emergency_stop")->guard, hil::dds::Guard::kCommand);
  EXPECT_EQ(hil::dds::find_topic("hil/attitude_target")->guard, hil::dds::Guard::kCommand);
}

// docs/security.md shows the grants themselves.
TEST(ddsLabSecurity, TheSecurityDocumentShowsTheGrantsAsDerived) {
  std::ifstream f(std::string(HIL_SOURCE_DIR) + "/docs/security.md");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::string open = "<!-- grants: generated from the topology table (hil::dds::lab_grant); a test keeps it equal -->\n";
  const auto a = text.find(open), b = text.find("<!-- /grants -->");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(text.substr(a + open.size(), b - a - open.size()), hil::dds::lab_grants_markdown())
      << "replace the table between the markers with:\n" << hil::dds::lab_grants_markdown();
}
