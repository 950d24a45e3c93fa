// Participant, Writer and Reader: every transport profile, a lossless ordered
// stream, partition isolation, match counts and the take() timeout.
#include "dds_test_util.hpp"

#include "hil/convert/convert.hpp"
#include "hil/dds/participant.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {

using namespace std::chrono_literals;
using hil::dds::Participant;
using hil::dds::Qos;
using hil::dds::Role;
using hil::dds::test::as;
using hil::test::TestDomain;
using hil::dds::test::private_cfg;
using hil::dds::test::wait_until;

hil::PlantState plant_sample(std::uint64_t k) {
  hil::PlantStateData s;
  s.step = k;
  s.t_s = 0.01 * static_cast<double>(k);
  s.gimbal_angle = Eigen::VectorXd::Constant(4, 1e-3 * static_cast<double>(k));
  s.gimbal_rate = Eigen::VectorXd::Zero(4);
  s.wheel_speed = Eigen::VectorXd::Constant(4, 1047.2);
  s.stepper_angle = -1.0 / (1.0 + static_cast<double>(k));
  return hil::convert::to_idl(s, "plant");
}

/// Two participants of one profile on one domain exchange one PlantState.
void exchange_one(const std::string& transport) {
  TestDomain domain;
  Participant a(private_cfg(domain.id(), transport), as("plant-" + transport, Role::kPlant));
  Participant b(private_cfg(domain.id(), transport), as("controller-" + transport, Role::kController));
  EXPECT_EQ(a.name(), "plant-" + transport);
  EXPECT_EQ(a.config().transport, transport);
  EXPECT_EQ(a.config().domain_id, domain.id());
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = b.reader<hil::PlantState>(Qos::kStream);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }))
      << transport << ": writer matched " << w->matched() << ", reader matched " << r->matched();
  ASSERT_TRUE(w->write(plant_sample(7)));
  hil::PlantState got;
  ASSERT_TRUE(r->take(got, 3s)) << transport << ": nothing received";
  hil::PlantStateData d;
  std::string why;
  ASSERT_TRUE(hil::convert::from_idl(got, d, &why)) << why;
  EXPECT_EQ(d.step, 7u);
  EXPECT_EQ(d.stepper_angle, -1.0 / 8.0);
  EXPECT_EQ(got.header().source().to_string(), "plant");
}

TEST(ddsParticipant, LoopbackProfileCreatesAndExchanges) { exchange_one("loopback"); }
TEST(ddsParticipant, ShmProfileCreatesAndExchanges) { exchange_one("shm"); }
TEST(ddsParticipant, UdpLoopbackProfileCreatesAndExchanges) { exchange_one("udp_loopback"); }

TEST(ddsParticipant, NetworkProfileWithoutInterfacesIsRefused) {
  TestDomain domain;
  auto cfg = private_cfg(domain.id(), "network");
  cfg.interfaces.clear();
  try {
    Participant p(cfg, as("refused", Role::kMonitor));
    FAIL() << "a 'network' participant without interfaces was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("interfaces"), std::string::npos) << e.what();
  }
}

TEST(ddsParticipant, UnknownTransportProfileIsRefused) {
  TestDomain domain;
  auto cfg = private_cfg(domain.id(), "tcp");
  try {
    Participant p(cfg, as("refused", Role::kMonitor));
    FAIL() << "a participant with transport 'tcp' was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("tcp"), std::string::npos) << e.what();
  }
}

TEST(ddsParticipant, StreamDelivers1000SamplesInOrderWithoutLoss) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant b(private_cfg(domain.id()), as("controller", Role::kController));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = b.reader<hil::PlantState>(Qos::kStream);
  // Matching is one-sided (docs/fastdds.md#one-sided-matching): wait for both sides before the first sample.
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }));
  constexpr std::uint64_t kN = 1000;
  for (std::uint64_t k = 0; k < kN; ++k) ASSERT_TRUE(w->write(plant_sample(k))) << "write " << k;
  EXPECT_TRUE(w->wait_acked(std::chrono::seconds(5)));
  hil::PlantState got;
  for (std::uint64_t k = 0; k < kN; ++k) {
    ASSERT_TRUE(r->take(got, 2s)) << "sample " << k << " of " << kN << " missing";
    ASSERT_EQ(got.header().step(), k) << "out of order or lost";
    ASSERT_EQ(got.header().sim_time_s(), 0.01 * static_cast<double>(k));
    ASSERT_EQ(got.stepper_angle_rad(), -1.0 / (1.0 + static_cast<double>(k)));
  }
  EXPECT_FALSE(r->take(got, 100ms)) << "an extra sample, step " << got.header().step();
}

// A reader that stops taking fills its 4096 and then acknowledges nothing more; the
// keep-all writer then finds no room, waits twice the max blocking time and says so,
// naming the readers matched (docs/fastdds.md#dead-reader). Lockstep ends on it.
TEST(ddsParticipant, AWriteWithNoRoomFailsSayingWhyAndNamingTheMatchedReaders) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant b(private_cfg(domain.id()), as("controller", Role::kController));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = b.reader<hil::PlantState>(Qos::kStream);  // never taken
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }));
  ASSERT_TRUE(wait_until([&] { return !a.directory().name_of(w->matches().remotes().front()).empty(); }));
  std::string why;
  std::uint64_t k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (k < 3 * 4096 && w->write(plant_sample(k), &why)) ++k;
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(k, 4096u) << "the reader's own history takes 4096 first";
  EXPECT_LT(k, 3u * 4096u) << "a write failed";
  EXPECT_EQ(why, "hil/plant_state not written: no room within twice the max blocking time (2 x 2 s): a reliable "
                 "reader acknowledged none of the writer's last samples (it hangs, or died and is not forgotten "
                 "yet) (matched readers: controller)");
  EXPECT_GE(waited_s, 2.0 * hil::dds::kMaxBlockingS - 0.1) << "the failed write waited twice";
}

// A monitor's reader (best effort) matches a stream's reliable keep-all writer and gets
// its samples; the writer never waits for it. The profile is for readers only.
TEST(ddsParticipant, AMonitorReadsAStreamBestEffortAndNeverWritesWithThatProfile) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant m(private_cfg(domain.id()), as("monitor", Role::kMonitor));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = m.reader<hil::PlantState>(hil::dds::find_topic("hil/plant_state")->monitor());
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }));
  for (std::uint64_t k = 0; k < 10; ++k) ASSERT_TRUE(w->write(plant_sample(k)));
  hil::PlantState got;
  ASSERT_TRUE(r->take(got, 2s)) << "the monitor got nothing";
  EXPECT_LT(got.header().step(), 10u);
  try {
    auto bad = a.writer<hil::PlantState>(Qos::kMonitor);
    FAIL() << "a writer with the monitor profile";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("Qos::kMonitor is for readers only (writer on hil/plant_state)"), std::string::npos)
        << e.what();
  }
}

TEST(ddsParticipant, DifferentPartitionDoesNotReceive) {
  TestDomain domain;
  Participant a(private_cfg(domain.id(), "loopback", "benchA"), as("plant-a", Role::kPlant));
  Participant same(private_cfg(domain.id(), "loopback", "benchA"), as("controller-a", Role::kController));
  Participant other(private_cfg(domain.id(), "loopback", "benchB"), as("controller-b", Role::kController));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r_same = same.reader<hil::PlantState>(Qos::kStream);
  auto r_other = other.reader<hil::PlantState>(Qos::kStream);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r_same->matched() == 1; }));
  ASSERT_TRUE(w->write(plant_sample(1)));
  hil::PlantState got;
  ASSERT_TRUE(r_same->take(got, 3s)) << "the control reader in the same partition got nothing";
  EXPECT_EQ(got.header().step(), 1u);
  // The other partition: no match, no sample, even given time to (wrongly) match.
  EXPECT_FALSE(r_other->take(got, 500ms)) << "a reader in partition benchB received step "
                                          << got.header().step();
  EXPECT_EQ(r_other->matched(), 0);
  EXPECT_EQ(w->matched(), 1);
}

TEST(ddsParticipant, MatchedCountsOnBothSides) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("controller", Role::kController));
  Participant b(private_cfg(domain.id()), as("gateway", Role::kGateway));
  Participant c(private_cfg(domain.id()), as("recorder", Role::kRecorder));
  Participant d(private_cfg(domain.id()), as("controller-2", Role::kController));
  auto w = a.writer<hil::ActuatorCommand>(Qos::kStream);
  EXPECT_EQ(w->matched(), 0);
  auto r1 = b.reader<hil::ActuatorCommand>(Qos::kStream);
  auto r2 = c.reader<hil::ActuatorCommand>(Qos::kStream);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 2 && r1->matched() == 1 && r2->matched() == 1; }))
      << "writer " << w->matched() << ", readers " << r1->matched() << " / " << r2->matched();
  // A reader of another topic on the same participant matches nothing.
  auto other = b.reader<hil::EmergencyStop>(Qos::kStream);
  // A second writer is counted by both readers.
  auto w2 = d.writer<hil::ActuatorCommand>(Qos::kStream);
  ASSERT_TRUE(wait_until([&] { return r1->matched() == 2 && r2->matched() == 2 && w2->matched() == 2; }));
  EXPECT_EQ(other->matched(), 0);
  // Deleting a reader is seen by the writers.
  r1.reset();
  EXPECT_TRUE(wait_until([&] { return w->matched() == 1 && w2->matched() == 1; }))
      << "writer still counts " << w->matched();
}

TEST(ddsParticipant, ARoleCreatesOnlyTheEndpointsTheTopologyGivesIt) {
  TestDomain domain;
  Participant monitor(private_cfg(domain.id()), as("monitor", Role::kMonitor));
  try {
    auto w = monitor.writer<hil::ActuatorCommand>();
    FAIL() << "a monitor got a writer of hil/actuator_command";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("role monitor does not write hil/actuator_command (writers: controller"),
              std::string::npos)
        << e.what();
  }
  Participant gateway(private_cfg(domain.id()), as("gateway", Role::kGateway));
  EXPECT_THROW(gateway.reader<hil::PlantState>(), std::logic_error);
  EXPECT_NO_THROW(monitor.reader<hil::ActuatorCommand>());
}

TEST(ddsParticipant, SamplesCarryTheWritingProcessFromDiscoveryNotTheHeader) {
  TestDomain domain;
  Participant plant(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant ctl(private_cfg(domain.id()), as("controller", Role::kController));
  auto w = plant.writer<hil::PlantState>();
  auto r = ctl.reader<hil::PlantState>();
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }));
  hil::PlantState s = plant_sample(4);
  s.header().source("gateway");  // a header can claim anything
  ASSERT_TRUE(w->write(s));
  hil::PlantState got;
  hil::dds::Origin from;
  ASSERT_TRUE(r->take(got, 3s, &from));
  EXPECT_EQ(from.process, "plant");
  EXPECT_EQ(got.header().source().to_string(), "gateway");
  EXPECT_GT(from.received_ns, 0);
  const auto peer = ctl.directory().find(hil::dds::prefix_of(from.writer));
  ASSERT_TRUE(peer.has_value());
  EXPECT_EQ(peer->role, "plant");
  EXPECT_EQ(peer->pid, static_cast<std::uint32_t>(::getpid()));
  EXPECT_EQ(peer->partition, "test");
}

TEST(ddsParticipant, TheHandshakeChecksEachExpectedPeerByIdentityNotByCount) {
  TestDomain domain;
  const std::vector<std::string> run = {"plant", "controller", "gateway"};
  Participant gw(private_cfg(domain.id()), as("gateway", Role::kGateway));
  auto cmd = gw.reader<hil::ActuatorCommand>();
  auto state = gw.writer<hil::ActuatorState>();
  EXPECT_EQ(gw.unmatched(run).size(), 2u);
  // Extra readers and writers of the right topics from processes that are not the run's
  // controller and plant do not make the gateway ready.
  Participant rogue(private_cfg(domain.id()), as("controller-rogue", Role::kController));
  Participant rec(private_cfg(domain.id()), as("recorder", Role::kRecorder));
  auto rogue_cmd = rogue.writer<hil::ActuatorCommand>();
  auto rec_state = rec.reader<hil::ActuatorState>();
  ASSERT_TRUE(wait_until([&] { return cmd->matched() == 1 && state->matched() == 1; }));
  auto missing = gw.unmatched(run);
  ASSERT_EQ(missing.size(), 2u);
  // The rogue controller is named as what it is: a controller under another name.
  EXPECT_EQ(missing[0].rfind("hil/actuator_command reader <- controller (not discovered; a writer on "
                             "hil/actuator_command in 'test' belongs to controller-rogue (host ",
                             0),
            0u)
      << missing[0];
  EXPECT_EQ(missing[1], "hil/actuator_state writer -> plant (not discovered)");
  // The real peers arrive, each with only some of its endpoints.
  Participant plant(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant ctl(private_cfg(domain.id()), as("controller", Role::kController));
  auto plant_state = plant.reader<hil::ActuatorState>();
  // Waits for both: the plant's reader matched and the controller discovered (under load
  // the one may come well before the other).
  const std::string named = "hil/actuator_command reader <- controller (controller (host ";
  EXPECT_TRUE(wait_until([&] {
    const auto m = gw.unmatched(run);
    return m.size() == 1 && m[0].rfind(named, 0) == 0;
  })) << gw.unmatched(run).size() << " missing; first: " << gw.unmatched(run)[0];
  auto ctl_cmd = ctl.writer<hil::ActuatorCommand>();
  EXPECT_TRUE(wait_until([&] { return gw.unmatched(run).empty(); })) << gw.unmatched(run)[0];
  // With a recorder in the run, the gateway also waits for the recorder's reader (it has it).
  EXPECT_TRUE(gw.unmatched({"plant", "controller", "gateway", "recorder"}).empty());
  EXPECT_EQ(gw.unmatched({"plant", "controller", "gateway", "recorder-2"}).size(), 1u);
}

TEST(ddsParticipant, TakeTimesOutInAboutTheTimeout) {
  TestDomain domain;
  Participant p(private_cfg(domain.id()), as("monitor-lonely", Role::kMonitor));
  auto r = p.reader<hil::PlantState>(Qos::kStream);
  hil::PlantState got;
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(r->take(got));  // zero timeout: returns at once
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 200ms);
  t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(r->take(got, 300ms));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 295ms);
  EXPECT_LT(waited, 1500ms);
  EXPECT_EQ(r->matched(), 0);
}

TEST(ddsParticipant, TakeReturnsASampleThatArrivesDuringTheWait) {
  TestDomain domain;
  Participant a(private_cfg(domain.id()), as("plant", Role::kPlant));
  Participant b(private_cfg(domain.id()), as("monitor", Role::kMonitor));
  auto w = a.writer<hil::PlantState>(Qos::kStream);
  auto r = b.reader<hil::PlantState>(Qos::kStream);
  ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }));
  std::thread writer([&] {
    std::this_thread::sleep_for(200ms);
    w->write(plant_sample(3));
  });
  hil::PlantState got;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = r->take(got, 5s);
  const auto waited = std::chrono::steady_clock::now() - t0;
  writer.join();
  ASSERT_TRUE(ok);
  EXPECT_EQ(got.header().step(), 3u);
  EXPECT_LT(waited, 3s) << "take() did not wake up on arrival";
}

}  // namespace
