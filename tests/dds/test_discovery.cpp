// Discovery modes (unicast, server), the environment Fast DDS would otherwise act on
// silently, and the start handshake's explanation of a peer that is discovered but
// never matched (partition, type, QoS). Loopback only, private domains.
#include "dds_test_util.hpp"

#include "hil/config/config.hpp"
#include "hil/dds/mismatch.hpp"
#include "hil/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace {

using namespace std::chrono_literals;
using hil::dds::Directory;
using hil::dds::LocalEndpoint;
using hil::dds::Participant;
using hil::dds::PeerInfo;
using hil::dds::Qos;
using hil::dds::RemoteEndpoint;
using hil::dds::Role;
using hil::dds::test::as;
using hil::dds::test::private_cfg;
using hil::dds::test::wait_until;
using hil::test::TestDomain;

// ------------------------------------------------------------------ explanations, no DDS

hil::dds::GuidPrefix prefix(std::uint8_t n) {
  hil::dds::GuidPrefix p{};
  p[11] = n;
  return p;
}
hil::dds::Guid guid(std::uint8_t participant, std::uint8_t entity) {
  hil::dds::Guid g{};
  g[11] = participant;
  g[15] = entity;
  return g;
}
PeerInfo peer(std::uint8_t n, const std::string& name, const std::string& partition) {
  PeerInfo p;
  p.prefix = prefix(n);
  p.name = name;
  p.role = name.substr(0, name.find('-'));
  p.host = "lab2";
  p.pid = 4711;
  p.partition = partition;
  return p;
}
RemoteEndpoint writer(std::uint8_t n, const std::string& topic, const std::string& type, const std::string& partition) {
  RemoteEndpoint e;
  e.guid = guid(n, 3);
  e.writer = true;
  e.topic = topic;
  e.type = type;
  e.partitions = {partition};
  return e;
}
const LocalEndpoint kCommandReader{"hil/actuator_command", "hil::ActuatorCommand", false, true, 0, "a"};

TEST(Mismatch, NotDiscovered) {
  Directory d;
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"), "not discovered");
}

TEST(Mismatch, PartitionNamesTheProcessHostPidAndBothPartitions) {
  Directory d;
  d.participant_seen(peer(1, "controller", "b"));
  d.endpoint_seen(writer(1, "hil/actuator_command", "hil::ActuatorCommand", "b"));
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"),
            "controller (host lab2, pid 4711) publishes hil/actuator_command on partition 'b' but this gateway is on 'a'");
}

TEST(Mismatch, PartitionWithoutEndpointsYet) {
  Directory d;
  d.participant_seen(peer(1, "controller", "b"));
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"),
            "controller (host lab2, pid 4711) is on partition 'b' but this gateway is on 'a'");
}

TEST(Mismatch, TypeName) {
  Directory d;
  d.participant_seen(peer(1, "controller", "a"));
  d.endpoint_seen(writer(1, "hil/actuator_command", "bench::Command", "a"));
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"),
            "controller (host lab2, pid 4711) publishes hil/actuator_command as type 'bench::Command' but this gateway "
            "reads 'hil::ActuatorCommand'");
}

TEST(Mismatch, ReliabilityAndDurability) {
  Directory d;
  d.participant_seen(peer(1, "controller", "a"));
  auto w = writer(1, "hil/actuator_command", "hil::ActuatorCommand", "a");
  w.reliable = false;
  d.endpoint_seen(w);
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"),
            "controller (host lab2, pid 4711)'s writer on hil/actuator_command offers best-effort but this gateway's "
            "reader requests reliable");
  // A transient-local reader (operator commands) and a volatile writer.
  Directory e;
  e.participant_seen(peer(2, "operator", "a"));
  e.endpoint_seen(writer(2, "hil/emergency_stop", "hil::EmergencyStop", "a"));
  const LocalEndpoint estop{"hil/emergency_stop", "hil::EmergencyStop", false, true, 1, "a"};
  EXPECT_EQ(hil::dds::explain_unmatched(e, estop, "operator", "gateway"),
            "operator (host lab2, pid 4711)'s writer on hil/emergency_stop offers volatile but this gateway's reader "
            "requests transient-local");
  // A reader asking for less than our writer offers matches.
  Directory f;
  f.participant_seen(peer(3, "plant", "a"));
  RemoteEndpoint r = writer(3, "hil/actuator_command", "hil::ActuatorCommand", "a");
  r.writer = false;
  r.reliable = false;
  d.endpoint_seen(r);
  f.endpoint_seen(r);
  const LocalEndpoint cmd_writer{"hil/actuator_command", "hil::ActuatorCommand", true, true, 0, "a"};
  EXPECT_EQ(hil::dds::explain_unmatched(f, cmd_writer, "plant", "controller"), "discovered, matching");
}

TEST(Mismatch, NoEndpointOnTheTopic) {
  Directory d;
  d.participant_seen(peer(1, "controller", "a"));
  d.endpoint_seen(writer(1, "hil/heartbeat", "hil::Heartbeat", "a"));
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"),
            "controller (host lab2, pid 4711) is discovered but has no writer on hil/actuator_command");
}

TEST(Mismatch, ACompatibleCandidateWinsOverAnotherBenchsOne) {
  // Two controllers on the domain: another bench's in partition b, ours in a.
  Directory d;
  d.participant_seen(peer(1, "controller", "b"));
  d.endpoint_seen(writer(1, "hil/actuator_command", "hil::ActuatorCommand", "b"));
  d.participant_seen(peer(2, "controller", "a"));
  d.endpoint_seen(writer(2, "hil/actuator_command", "hil::ActuatorCommand", "a"));
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"), "discovered, matching");
}

TEST(Mismatch, AWriterOfAnotherName) {
  Directory d;
  PeerInfo ctl = peer(1, "ctl", "a");
  ctl.role = "";  // another vendor's process, no hil.role
  d.participant_seen(ctl);
  // The run's other peers on the topic are no suspects.
  d.participant_seen(peer(2, "recorder", "a"));
  d.endpoint_seen(writer(2, "hil/actuator_command", "hil::ActuatorCommand", "a"));
  d.endpoint_seen(writer(1, "hil/actuator_command", "hil::ActuatorCommand", "a"));
  EXPECT_EQ(hil::dds::explain_unmatched(d, kCommandReader, "controller", "gateway"),
            "not discovered; a writer on hil/actuator_command in 'a' belongs to ctl (host lab2, pid 4711), not to "
            "controller");
  // A controller under another name is named too.
  Directory e;
  e.participant_seen(peer(3, "controller-lab", "a"));
  e.endpoint_seen(writer(3, "hil/actuator_command", "hil::ActuatorCommand", "a"));
  EXPECT_EQ(hil::dds::explain_unmatched(e, kCommandReader, "controller", "gateway"),
            "not discovered; a writer on hil/actuator_command in 'a' belongs to controller-lab (host lab2, pid 4711), "
            "not to controller");
}

// ------------------------------------------------------------------ configuration

hil::config::Document doc(const std::string& yaml) { return hil::config::Document::parse(yaml, "t.yaml"); }

std::string refusal(const std::string& yaml) {
  auto d = doc(yaml);
  hil::dds::loadDdsConfig(d.root());
  try {
    d.finish();
  } catch (const hil::config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DiscoveryConfig, ModesAndTheirKeys) {
  EXPECT_EQ(refusal("dds: {discovery: unicast}\n"), "");
  EXPECT_EQ(refusal("dds: {discovery: server, discovery_server: ['127.0.0.1:11811', '127.0.0.2']}\n"), "");
  EXPECT_EQ(refusal("dds: {transport: network, interfaces: [10.77.0.1], discovery: multicast, security: off}\n"), "");
  EXPECT_EQ(refusal("dds: {transport: network, interfaces: [10.77.0.1], peers: [10.77.0.2], security: off}\n"), "");
  const std::string m = refusal("dds: {discovery: multicast}\n");
  EXPECT_NE(m.find("t.yaml: dds.discovery: expected multicast with transport network only"), std::string::npos) << m;
  const std::string s = refusal("dds: {discovery: server}\n");
  EXPECT_NE(s.find("dds.discovery_server: expected the discovery servers"), std::string::npos) << s;
  const std::string a = refusal("dds: {discovery: server, discovery_server: ['lab-server:11811', '127.0.0.1:99999']}\n");
  EXPECT_NE(a.find("dds.discovery_server[0]: expected an IPv4 address with an optional port (10.0.0.5:11811), found "
                   "'lab-server:11811'"),
            std::string::npos)
      << a;
  EXPECT_NE(a.find("dds.discovery_server[1]: expected a port in 1..65535"), std::string::npos) << a;
  const std::string l = refusal("dds: {discovery: server, discovery_server: ['10.0.0.5']}\n");
  EXPECT_NE(l.find("dds.discovery_server[0]: expected a 127.x.x.x address with transport 'loopback'"), std::string::npos)
      << l;
  const std::string p = refusal("dds: {discovery: multicast, transport: network, interfaces: [10.0.0.1], peers: [10.0.0.2]}\n");
  EXPECT_NE(p.find("dds.peers: expected no peers with discovery multicast"), std::string::npos) << p;
  const std::string u = refusal("dds: {transport: network, interfaces: [10.0.0.1]}\n");
  EXPECT_NE(u.find("dds.peers: expected the other hosts' addresses with discovery unicast"), std::string::npos) << u;
  const std::string x = refusal("dds: {discovery_server: ['127.0.0.1']}\n");
  EXPECT_NE(x.find("dds.discovery_server: expected no servers with discovery unicast"), std::string::npos) << x;
  const std::string f = refusal("dds: {profiles: no-such-profiles.xml}\n");
  EXPECT_NE(f.find("dds.profiles: expected a readable Fast DDS XML profiles file, found 'no-such-profiles.xml' (not "
                   "found or unreadable)"),
            std::string::npos)
      << f;
}

/// Sets an environment variable for one scope.
struct Env {
  std::string name;
  Env(const char* n, const char* v) : name(n) { ::setenv(n, v, 1); }
  ~Env() { ::unsetenv(name.c_str()); }
};

TEST(DiscoveryConfig, RosDiscoveryServerIsRefusedByName) {
  Env e("ROS_DISCOVERY_SERVER", "127.0.0.1:11811");
  const std::string r = refusal("dds: {domain_id: 7}\n");
  EXPECT_NE(r.find("t.yaml: dds.discovery: expected ROS_DISCOVERY_SERVER unset (Fast DDS would switch this process to "
                   "its discovery servers without saying so"),
            std::string::npos)
      << r;
  EXPECT_NE(r.find("found ROS_DISCOVERY_SERVER='127.0.0.1:11811'"), std::string::npos) << r;
  TestDomain domain;
  try {
    Participant p(private_cfg(domain.id()), as("plant", Role::kPlant));
    FAIL() << "a participant was created with ROS_DISCOVERY_SERVER set";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("ROS_DISCOVERY_SERVER"), std::string::npos) << err.what();
  }
}

TEST(DiscoveryConfig, EnvironmentFileIsRefusedToo) {
  Env e("FASTDDS_ENVIRONMENT_FILE", "/tmp/fastdds-env.json");
  EXPECT_NE(refusal("dds: {}\n").find("FASTDDS_ENVIRONMENT_FILE unset"), std::string::npos);
}

// ------------------------------------------------------------------ over DDS

/// A plant writer and a controller reader with `cfg`, one sample from one to the other.
/// `also` runs while both participants are still there.
void exchange(const hil::dds::DdsConfig& a_cfg, const hil::dds::DdsConfig& b_cfg,
              const std::function<void()>& also = [] {}) {
  Participant a(a_cfg, as("plant", Role::kPlant));
  Participant b(b_cfg, as("controller", Role::kController));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = b.reader<hil::PlantState>(Qos::kStream);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }, 10000ms))
      << "writer matched " << w->matched() << ", reader matched " << r->matched();
  hil::PlantState s;
  s.header().step(9);
  ASSERT_TRUE(w->write(s));
  hil::PlantState got;
  ASSERT_TRUE(r->take(got, 3s));
  EXPECT_EQ(got.header().step(), 9u);
  // The identity still comes through: the directory knows the writer by name.
  EXPECT_TRUE(wait_until([&] { return b.directory().find(a.prefix()).has_value(); }));
  also();
}

TEST(DiscoveryServer, ClientsMeetThroughAServerOfOurOwn) {
  TestDomain domain;
  const int port = 17000 + domain.id();  // test ports 17100..17199
  hil::dds::DiscoveryServer server(domain.id(), 0, {"127.0.0.1", port});
  auto cfg = private_cfg(domain.id());
  cfg.discovery = "server";
  cfg.discovery_server = {"127.0.0.1:" + std::to_string(port)};
  exchange(cfg, cfg, [&] {
    // The server knows both clients by their names.
    EXPECT_TRUE(wait_until([&] {
      int n = 0;
      for (const auto& p : server.directory().participants()) n += p.name == "plant" || p.name == "controller";
      return n == 2;
    }));
  });
}

TEST(DiscoveryServer, SecondEntryIsServerIdOne) {
  // Entry i of dds.discovery_server is server id i (its GUID prefix): a client whose list
  // has the server at position 1 finds it; a dead entry 0 does not stop it.
  TestDomain domain;
  const int port = 17000 + domain.id();
  hil::dds::DiscoveryServer server(domain.id(), 1, {"127.0.0.1", port});
  auto cfg = private_cfg(domain.id());
  cfg.discovery = "server";
  cfg.discovery_server = {"127.0.0.1:" + std::to_string(port + 100), "127.0.0.1:" + std::to_string(port)};
  exchange(cfg, cfg);
}

TEST(DiscoveryServer, RefusesAnAddressInUse) {
  TestDomain domain;
  const int port = 17000 + domain.id();
  hil::dds::DiscoveryServer first(domain.id(), 0, {"127.0.0.1", port});
  EXPECT_THROW(hil::dds::DiscoveryServer(domain.id(), 0, {"127.0.0.1", port}), std::runtime_error);
}

TEST(Lease, EachParticipantAnnouncesItsOwnLease) {
  // dds.lease_duration_s is what a participant announces: its peers drop it after that long
  // silent, and a lease check of theirs fires that long after they discovered it
  // (docs/fastdds.md#lease-check-abort).
  TestDomain domain;
  auto long_lease = private_cfg(domain.id());
  long_lease.lease_duration_s = 45.5;
  Participant plant(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant ctl(long_lease, as("controller", Role::kController));
  // A recorder announces dds.recorder_lease_s instead (docs/fastdds.md#dead-reader).
  Participant rec(long_lease, as("recorder", Role::kRecorder));
  std::optional<PeerInfo> seen_by_plant, seen_by_ctl, rec_seen;
  ASSERT_TRUE(wait_until([&] {
    seen_by_plant = plant.directory().find(ctl.prefix());
    seen_by_ctl = ctl.directory().find(plant.prefix());
    rec_seen = plant.directory().find(rec.prefix());
    return seen_by_plant && seen_by_ctl && rec_seen;
  }));
  EXPECT_DOUBLE_EQ(seen_by_plant->lease_s, 45.5);
  EXPECT_DOUBLE_EQ(seen_by_ctl->lease_s, hil::dds::kDefaultLeaseDurationS);
  EXPECT_DOUBLE_EQ(rec_seen->lease_s, hil::dds::kDefaultRecorderLeaseS);
}

TEST(Handshake, PartitionMismatchIsExplainedByName) {
  TestDomain domain;
  Participant plant(private_cfg(domain.id(), "loopback", "bench-a"), as("plant", Role::kPlant));
  Participant ctl(private_cfg(domain.id(), "loopback", "bench-b"), as("controller", Role::kController));
  auto w = plant.writer<hil::PlantState>(Qos::kStream);
  auto r = ctl.reader<hil::PlantState>(Qos::kStream);
  std::string last;
  const std::string want = "hil/plant_state reader <- plant (plant (host ";
  EXPECT_TRUE(wait_until(
      [&] {
        const auto m = ctl.unmatched({"plant", "controller"});
        last = m.empty() ? "" : m.front();
        return last.find("publishes hil/plant_state on partition 'bench-a' but this controller is on 'bench-b')") !=
               std::string::npos;
      },
      10000ms))
      << last;
  EXPECT_EQ(last.rfind(want, 0), 0u) << last;
  EXPECT_NE(last.find("pid " + std::to_string(::getpid())), std::string::npos) << last;
}

TEST(Handshake, TypeMismatchIsExplainedByName) {
  // A "plant" of another make writes hil/plant_state with a type of another name.
  namespace fdds = eprosima::fastdds::dds;
  TestDomain domain;
  Participant ctl(private_cfg(domain.id(), "udp_loopback", "test"), as("controller", Role::kController));
  auto r = ctl.reader<hil::PlantState>(Qos::kStream);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq;
  pq.name("plant");
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  udp->maxInitialPeersRange = hil::dds::kMaxInitialPeersRange;
  pq.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  auto* other = factory->create_participant(static_cast<fdds::DomainId_t>(domain.id()), pq);
  ASSERT_NE(other, nullptr);
  fdds::TypeSupport ts(new hil::PlantStatePubSubType());
  ts->setName("bench::State");
  ts.register_type(other);
  auto* topic = other->create_topic("hil/plant_state", "bench::State", fdds::TOPIC_QOS_DEFAULT);
  fdds::PublisherQos pubq;
  pubq.partition().push_back("test");
  auto* pub = other->create_publisher(pubq);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  auto* w = pub->create_datawriter(topic, wq);
  ASSERT_NE(w, nullptr);
  std::string last;
  EXPECT_TRUE(wait_until(
      [&] {
        const auto m = ctl.unmatched({"plant", "controller"});
        last = m.empty() ? "" : m.front();
        return last.find("publishes hil/plant_state as type 'bench::State' but this controller reads "
                         "'hil::PlantState'") != std::string::npos;
      },
      10000ms))
      << last;
  other->delete_contained_entities();
  factory->delete_participant(other);
}

}  // namespace
