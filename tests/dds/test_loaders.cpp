// loadDdsConfig, loadRunConfig and the run topology of hil::app. No DDS traffic.
#include "hil/config/config.hpp"
#include "hil/dds/app.hpp"
#include "hil/run/dds_config.hpp"
#include "hil/run/run_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace {

using hil::config::Document;
using hil::config::Issue;

std::optional<Issue> issue_at(const Document& doc, const std::string& key) {
  for (const auto& i : doc.issues())
    if (i.key == key) return i;
  return std::nullopt;
}

std::string all_issues(const Document& doc) {
  std::string s;
  for (const auto& i : doc.issues()) s += i.str() + "\n";
  return s;
}

/// Unsets HIL_DOMAIN_ID for the test and restores it afterwards.
class ddsConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("HIL_DOMAIN_ID")) saved_ = v;
    ::unsetenv("HIL_DOMAIN_ID");
  }
  void TearDown() override {
    if (saved_) ::setenv("HIL_DOMAIN_ID", saved_->c_str(), 1);
    else ::unsetenv("HIL_DOMAIN_ID");
  }
  std::optional<std::string> saved_;
};

// ------------------------------------------------------------------ loadDdsConfig

TEST_F(ddsConfig, DdsDefaultsWithoutSection) {
  const auto doc = Document::parse("other: 1\n", "defaults.yaml");
  doc.ignore_sections({"other"});
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_EQ(c.domain_id, 42);
  EXPECT_EQ(c.partition, "bench0");
  EXPECT_EQ(c.transport, "loopback");
  EXPECT_TRUE(c.interfaces.empty());
  EXPECT_TRUE(c.peers.empty());
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
}

TEST_F(ddsConfig, DdsSectionIsRead) {
  const auto doc = Document::parse(
      "dds:\n  domain_id: 7\n  partition: rigB\n  transport: network\n"
      "  interfaces: [127.0.0.1]\n  peers: [127.0.0.1]\n",
      "dds.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_EQ(c.domain_id, 7);
  EXPECT_EQ(c.partition, "rigB");
  EXPECT_EQ(c.transport, "network");
  EXPECT_EQ(c.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_EQ(c.peers, std::vector<std::string>{"127.0.0.1"});
  EXPECT_NO_THROW(doc.finish()) << all_issues(doc);
  // Every listed profile is a valid choice.
  for (const char* t : {"loopback", "shm", "udp_loopback"}) {
    const auto d = Document::parse(std::string("dds: {transport: ") + t + "}\n");
    EXPECT_EQ(hil::dds::loadDdsConfig(d.root()).transport, t);
    EXPECT_TRUE(d.issues().empty()) << all_issues(d);
  }
}

TEST_F(ddsConfig, DdsBadTransportIsRefused) {
  const auto doc = Document::parse("dds:\n  transport: tcp\n", "bad.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  const auto i = issue_at(doc, "dds.transport");
  ASSERT_TRUE(i) << all_issues(doc);
  EXPECT_EQ(i->file, "bad.yaml");
  EXPECT_NE(i->found.find("tcp"), std::string::npos) << i->str();
  EXPECT_NE(i->expected.find("udp_loopback"), std::string::npos) << i->str();
  EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  EXPECT_EQ(c.transport, "loopback");  // stays on a valid branch
}

TEST_F(ddsConfig, DdsDomainOutOfRangeIsRefused) {
  for (const char* v : {"233", "-1", "1000"}) {
    const auto doc = Document::parse(std::string("dds:\n  domain_id: ") + v + "\n", "bad.yaml");
    hil::dds::loadDdsConfig(doc.root());
    const auto i = issue_at(doc, "dds.domain_id");
    ASSERT_TRUE(i) << v << "\n" << all_issues(doc);
    EXPECT_EQ(i->found, v);
  }
  for (const char* v : {"0", "232"}) {
    const auto doc = Document::parse(std::string("dds:\n  domain_id: ") + v + "\n");
    EXPECT_EQ(hil::dds::loadDdsConfig(doc.root()).domain_id, std::atoi(v));
    EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  }
}

TEST_F(ddsConfig, DdsNetworkWithoutInterfacesIsRefused) {
  const auto doc = Document::parse("dds:\n  transport: network\n", "net.yaml");
  hil::dds::loadDdsConfig(doc.root());
  const auto i = issue_at(doc, "dds.interfaces");
  ASSERT_TRUE(i) << all_issues(doc);
  EXPECT_EQ(i->found, "none");
}

TEST_F(ddsConfig, HilDomainIdOverridesTheFile) {
  ::setenv("HIL_DOMAIN_ID", "161", 1);
  const auto doc = Document::parse("dds:\n  domain_id: 7\n");
  EXPECT_EQ(hil::dds::loadDdsConfig(doc.root()).domain_id, 161);
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  // And the default when the file has no dds section.
  const auto none = Document::parse("other: 1\n");
  none.ignore_sections({"other"});
  EXPECT_EQ(hil::dds::loadDdsConfig(none.root()).domain_id, 161);
  ::setenv("HIL_DOMAIN_ID", "0", 1);
  EXPECT_EQ(hil::dds::loadDdsConfig(Document::parse("dds: {domain_id: 7}\n").root()).domain_id, 0);
}

TEST_F(ddsConfig, BadHilDomainIdIsRefused) {
  for (const char* v : {"abc", "233", "-1", "12x", "1e2", "99999999999999999999"}) {
    ::setenv("HIL_DOMAIN_ID", v, 1);
    const auto doc = Document::parse("dds:\n  domain_id: 7\n", "env.yaml");
    hil::dds::loadDdsConfig(doc.root());
    const auto i = issue_at(doc, "dds.domain_id");
    ASSERT_TRUE(i) << "HIL_DOMAIN_ID='" << v << "' accepted";
    EXPECT_NE(i->expected.find("HIL_DOMAIN_ID"), std::string::npos) << i->str();
    EXPECT_NE(i->found.find(v), std::string::npos) << i->str();
    EXPECT_THROW(doc.finish(), hil::config::ConfigError);
  }
}

TEST_F(ddsConfig, EmptyHilDomainIdIsRefused) {
  // Set but empty (`HIL_DOMAIN_ID= hil run ...`) is not a domain id: it must not
  // silently select domain 0, the default domain of every other DDS application.
  ::setenv("HIL_DOMAIN_ID", "", 1);
  const auto doc = Document::parse("dds:\n  domain_id: 7\n", "env.yaml");
  const auto c = hil::dds::loadDdsConfig(doc.root());
  EXPECT_TRUE(issue_at(doc, "dds.domain_id")) << "empty HIL_DOMAIN_ID accepted as domain " << c.domain_id;
}

// ------------------------------------------------------------------ run topology


// ------------------------------------------------------------------ loadRunConfig

TEST(ddsRunConfig, ReadsEveryKey) {
  const auto doc = Document::parse(
      "run:\n  name: quick\n  clock: realtime\n  dt_s: 0.001\n  duration_s: 0.3\n"
      "  step_timeout_s: 2.5\n  start_timeout_s: 12\n  gateway_period_s: 0.002\n",
      "run.yaml");
  const auto r = hil::loadRunConfig(doc.root());
  EXPECT_NO_THROW(doc.finish()) << all_issues(doc);
  EXPECT_EQ(r.name, "quick");
  EXPECT_EQ(r.clock, hil::ClockMode::kRealtime);
  EXPECT_EQ(r.dt_s, 0.001);
  EXPECT_EQ(r.duration_s, 0.3);
  EXPECT_EQ(r.steps(), 300);  // 0.3 / 0.001 = 299.99999999999994 in doubles
  EXPECT_EQ(r.step_timeout_s, 2.5);
  EXPECT_EQ(r.start_timeout_s, 12.0);
  EXPECT_EQ(r.controller_period_s, 0.001);  // 0: the plant step
  EXPECT_EQ(r.gateway_period_s, 0.002);
}

TEST(ddsRunConfig, DefaultsAndSteps) {
  const auto doc = Document::parse("run:\n  dt_s: 0.01\n  duration_s: 20\n");
  const auto r = hil::loadRunConfig(doc.root());
  EXPECT_TRUE(doc.issues().empty()) << all_issues(doc);
  EXPECT_EQ(r.name, "run");
  EXPECT_EQ(r.clock, hil::ClockMode::kLockstep);
  EXPECT_EQ(r.steps(), 2000);
  EXPECT_EQ(r.step_timeout_s, 5.0);
  EXPECT_EQ(r.start_timeout_s, 30.0);
  EXPECT_EQ(r.controller_period_s, 0.01);
  EXPECT_EQ(r.gateway_period_s, 0.01);
  const auto zero = Document::parse("run:\n  dt_s: 0.01\n  duration_s: 0\n");
  EXPECT_EQ(hil::loadRunConfig(zero.root()).steps(), 0);
  EXPECT_TRUE(zero.issues().empty()) << all_issues(zero);
}

TEST(ddsRunConfig, RequiredKeysAreReported) {
  const auto doc = Document::parse("run:\n  name: x\n", "req.yaml");
  hil::loadRunConfig(doc.root());
  for (const char* key : {"run.dt_s", "run.duration_s"}) {
    const auto i = issue_at(doc, key);
    ASSERT_TRUE(i) << key << "\n" << all_issues(doc);
    EXPECT_EQ(i->found, "missing");
    EXPECT_EQ(i->file, "req.yaml");
  }
  const auto none = Document::parse("other: 1\n", "none.yaml");
  none.ignore_sections({"other"});
  hil::loadRunConfig(none.root());
  const auto i = issue_at(none, "run");
  ASSERT_TRUE(i) << all_issues(none);
  EXPECT_EQ(i->found, "missing");
}

TEST(ddsRunConfig, DurationThatIsNotAWholeNumberOfStepsIsRefused) {
  for (const char* d : {"0.015", "20.005", "1.0001"}) {
    const auto doc = Document::parse(std::string("run:\n  dt_s: 0.01\n  duration_s: ") + d + "\n");
    hil::loadRunConfig(doc.root());
    const auto i = issue_at(doc, "run.duration_s");
    ASSERT_TRUE(i) << "duration " << d << " accepted\n" << all_issues(doc);
    EXPECT_NE(i->expected.find("whole number"), std::string::npos) << i->str();
  }
}

TEST(ddsRunConfig, BadValuesAreRefused) {
  const auto doc = Document::parse("run:\n  clock: fast\n  dt_s: 0\n  duration_s: -1\n", "bad.yaml");
  hil::loadRunConfig(doc.root());
  const auto clock = issue_at(doc, "run.clock");
  ASSERT_TRUE(clock) << all_issues(doc);
  EXPECT_NE(clock->found.find("fast"), std::string::npos);
  EXPECT_TRUE(issue_at(doc, "run.dt_s")) << all_issues(doc);
  EXPECT_TRUE(issue_at(doc, "run.duration_s")) << all_issues(doc);
}

TEST(ddsRunConfig, CommandLineClockOverridesTheFile) {
  const auto doc = Document::parse("run:\n  clock: lockstep\n  dt_s: 0.01\n  duration_s: 1\n");
  hil::app::Args args;
  args.clock = "realtime";
  EXPECT_EQ(hil::app::run_config(doc, args).clock, hil::ClockMode::kRealtime);
  args.clock.clear();
  EXPECT_EQ(hil::app::run_config(doc, args).clock, hil::ClockMode::kLockstep);
}

}  // namespace
