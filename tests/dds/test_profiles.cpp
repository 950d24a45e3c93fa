// User XML profiles (dds.profiles, FASTRTPS_DEFAULT_PROFILES_FILE): honoured for what the
// configuration does not set, overridden where it does (docs/fastdds.md#profile-loading).
// Its own executable: loaded profiles stay for the life of a process.
#include "dds_test_util.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using namespace std::chrono_literals;
using hil::dds::Participant;
using hil::dds::Qos;
using hil::dds::Role;
using hil::dds::test::as;
using hil::dds::test::private_cfg;
using hil::dds::test::wait_until;
using hil::test::TestDomain;

/// A profiles file whose defaults say: a propagated property (honoured), builtin
/// transports and a bogus initial peer (ours win), best-effort transient-local writers (ours win).
std::string write_profiles(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << R"(<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="site" is_default_profile="true">
    <rtps>
      <useBuiltinTransports>true</useBuiltinTransports>
      <builtin>
        <initialPeersList>
          <locator><udpv4><address>10.99.99.99</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <propertiesPolicy>
        <properties>
          <property><name>hil.run</name><value>from-xml</value><propagate>true</propagate></property>
        </properties>
      </propertiesPolicy>
    </rtps>
  </participant>
  <data_writer profile_name="site_writer" is_default_profile="true">
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
    </qos>
  </data_writer>
</profiles>
)";
  return path.string();
}

TEST(Profiles, HonouredWhereTheConfigurationIsSilentOverriddenWhereItSpeaks) {
  TestDomain domain;
  const std::string file = write_profiles("site");
  auto cfg = private_cfg(domain.id());
  cfg.profiles = file;
  Participant a(cfg, as("plant", Role::kPlant));
  Participant b(private_cfg(domain.id()), as("controller", Role::kController));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = b.reader<hil::PlantState>(Qos::kStream);
  // Our transports and discovery won (loopback, unicast to 127.0.0.1): they meet.
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }, 10000ms));
  // The XML's property came through.
  ASSERT_TRUE(wait_until([&] { return b.directory().find(a.prefix()).has_value(); }));
  EXPECT_EQ(b.directory().find(a.prefix())->run, "from-xml");
  // The topology's reliability and durability won over the XML's writer defaults.
  bool seen = false;
  for (const auto& e : b.directory().endpoints())
    if (e.writer && e.topic == "hil/plant_state") {
      seen = true;
      EXPECT_TRUE(e.reliable);
      EXPECT_EQ(e.durability, 0);
    }
  EXPECT_TRUE(seen);
  std::filesystem::remove(file);
}

TEST(Profiles, AFileFastDdsCannotParseStopsTheParticipantByName) {
  TestDomain domain;
  const auto path = std::filesystem::temp_directory_path() / ("broken-" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << "<profiles><participant profile_name='x'>";
  auto cfg = private_cfg(domain.id());
  cfg.profiles = path.string();
  try {
    Participant a(cfg, as("plant", Role::kPlant));
    FAIL() << "a participant was created from a broken profiles file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("dds.profiles: Fast DDS refused the XML profiles file '" + path.string() + "'"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Profiles, TheEnvironmentsFileIsNamedOnStderr) {
  TestDomain domain;
  const std::string file = write_profiles("env");
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", file.c_str(), 1);
  testing::internal::CaptureStderr();
  {
    Participant a(private_cfg(domain.id()), as("plant", Role::kPlant));
  }
  const std::string err = testing::internal::GetCapturedStderr();
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  EXPECT_NE(err.find("hil-plant: note: FASTRTPS_DEFAULT_PROFILES_FILE=" + file +
                     ": its default profiles are the base of every QoS; dds.* and the topology's QoS win"),
            std::string::npos)
      << err;
  std::filesystem::remove(file);
}

}  // namespace
