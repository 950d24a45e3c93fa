// The gateway's safety across processes: command loss (a controller killed with
// SIGKILL), every kind of bad command checked at the emulated drives' registers,
// emergency stop, a 40 kHz flood. DDS domains from the tests' allocator, Modbus ports 15130-15139.
#include "test_gateway_helpers.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/modbus/params.hpp"

#include <cmath>
#include <set>

namespace hil::test {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double since(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Sample {
  Clock::time_point at;
  ActuatorStateData s;
};

// Realtime: the controller dies mid-manoeuvre. The gateway is SAFE within the watchdog
// plus one period, the gimbal rates ramp to zero no faster than the acceleration limit,
// and a restarted controller takes over after the hold-off.
TEST(GatewaySafety, KilledControllerMeansSafeRampToZeroAndARestartTakesOver) {
  TempDir dir;
  const double accel = 500.0 * kDeg, watchdog = 0.1, period = 0.01, holdoff = 0.2;
  const auto file = write_scenario(dir, "rt.yaml", {{"duration_s: 20.0", "duration_s: 60.0"},
                                                   {"- t_s: 2.0", "- t_s: 0.3"},
                                                   {"accel_max_deg_s2: 100000.0", "accel_max_deg_s2: 500.0"}});
  TestDomain test_domain;
  const int domain = test_domain.id();
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file, "--clock", "realtime"}, "pl");
  auto ct = start(dir, {bin("hil-controller"), "--config", file, "--clock", "realtime"}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--clock", "realtime"}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  dds::Participant part(FakeController::config(domain), {"monitor", dds::Role::kMonitor});
  auto states = part.reader<hil::ActuatorState>(dds::Qos::kLatest);
  dds::PeerTable peers(part);

  std::vector<Sample> log;
  auto collect_until = [&](const std::function<bool(const ActuatorStateData&)>& done, double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    hil::ActuatorState m;
    while (Clock::now() < end) {
      if (!states->take(m, std::chrono::milliseconds(2))) continue;
      ActuatorStateData a;
      if (!convert::from_idl(m, a)) continue;
      log.push_back({Clock::now(), a});
      if (done(a)) return true;
    }
    return false;
  };
  // Mid-manoeuvre: the gimbals well on their way.
  ASSERT_TRUE(collect_until([](const ActuatorStateData& a) { return a.gimbal_rate.cwiseAbs().maxCoeff() > 20 * kDeg; }, 30))
      << read_file(dir / "pl.err") << read_file(dir / "gw.err");
  ::kill(ct.pid, SIGKILL);
  const auto killed = Clock::now();
  wait(dir, ct, "ct", 5);
  const std::size_t at_kill = log.size();
  ASSERT_TRUE(collect_until([](const ActuatorStateData& a) { return a.safe; }, 5));
  const Sample first_safe = log.back();
  const double to_safe = since(killed, first_safe.at);
  std::printf("SAFE %.1f ms after SIGKILL (watchdog %.0f ms + period %.0f ms): %s\n", to_safe * 1e3, watchdog * 1e3,
              period * 1e3, first_safe.s.safe_reason.c_str());
  // The last command came before the kill; 20 ms covers delivery and scheduling here.
  EXPECT_LE(to_safe, watchdog + period + 0.02);
  EXPECT_TRUE(first_safe.s.fault_bits & kFaultWatchdog);
  EXPECT_NE(first_safe.s.safe_reason.find("watchdog"), std::string::npos) << first_safe.s.safe_reason;

  // Ramp to zero within the acceleration limit, and no faster than the drives allow.
  // The rates held the last command until SAFE: the ramp starts from there.
  const double rate0 = log[log.size() - 2].s.gimbal_rate.cwiseAbs().maxCoeff();
  ASSERT_TRUE(collect_until([](const ActuatorStateData& a) { return a.gimbal_rate.cwiseAbs().maxCoeff() == 0.0; }, 5));
  const double to_zero = since(first_safe.at, log.back().at);
  std::printf("gimbal rates %.1f deg/s -> 0 in %.0f ms (limit %.0f deg/s^2: %.0f ms)\n", rate0 / kDeg, to_zero * 1e3,
              accel / kDeg, rate0 / accel * 1e3);
  EXPECT_LE(to_zero, rate0 / accel + 2 * period + 0.02);
  for (std::size_t i = at_kill + 1; i < log.size(); ++i) {
    const double dv = (log[i].s.gimbal_rate - log[i - 1].s.gimbal_rate).cwiseAbs().maxCoeff();
    // Samples carry the mean over a period: at most accel * period per period passed.
    const int periods = std::max(1, static_cast<int>(std::lround(since(log[i - 1].at, log[i].at) / period)));
    EXPECT_LE(dv, accel * period * (periods + 1) * (1 + 1e-9)) << "sample " << i;
    if (log[i].s.safe) {
      EXPECT_EQ(log[i].s.stepper_rate, 0.0) << "stepper holds";
    }
  }
  hil::Heartbeat hb;
  EXPECT_TRUE(wait_for_heartbeat(peers, "gateway", message_holds("SAFE: watchdog"), 10, &hb))
      << "the gateway's last heartbeat: " << hb.message().to_string();
  EXPECT_TRUE(hb.fault_bits() & kFaultWatchdog);

  // A new controller: heard for the hold-off, then in command again.
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto ct2 = start(dir, {bin("hil-controller"), "--config", file, "--clock", "realtime"}, "ct2");
  ::unsetenv("HIL_DOMAIN_ID");
  const std::uint64_t accepted_before = log.back().s.commands_accepted;
  ASSERT_TRUE(collect_until([&](const ActuatorStateData& a) { return a.commands_accepted > accepted_before; }, 10));
  const auto heard = log.back().at;
  EXPECT_TRUE(log.back().s.safe);
  ASSERT_TRUE(collect_until([](const ActuatorStateData& a) { return !a.safe; }, 5));
  const double resumed = since(heard, log.back().at);
  std::printf("restarted controller in command %.0f ms after it was first heard (hold-off %.0f ms)\n", resumed * 1e3,
              holdoff * 1e3);
  EXPECT_GE(resumed, holdoff - 2 * period);
  EXPECT_FALSE(log.back().s.fault_bits & kFaultWatchdog);
  ASSERT_TRUE(collect_until([](const ActuatorStateData& a) { return a.gimbal_rate.cwiseAbs().maxCoeff() > 0.0; }, 5));

  for (auto* c : {&pl, &ct2, &gw}) ::kill(c->pid, SIGTERM);
  wait(dir, pl, "pl", 10);
  wait(dir, ct2, "ct2", 10);
  wait(dir, gw, "gw", 10);
}

// Lockstep, modbus drives: the test plays the controller and sends each kind of bad
// command, then pulls the emergency stop. Each is rejected and counted (in the state
// and on the health topic), and the emulator's registers prove that nothing but the
// accepted commands, or the ramp to zero, was ever written to a drive.
TEST(GatewaySafety, BadCommandsAndEmergencyStopNeverReachTheDrives) {
  TempDir dir;
  TestDomain test_domain;
  const int domain = test_domain.id();
  const auto file = modbus_scenario(dir, "bad.yaml", 15131, {{"duration_s: 20.0", "duration_s: 0.6"}});
  const auto p = [&] {
    const auto doc = config::Document::load(file);
    return gateway::loadGatewayParams(doc.root(), loadRunConfig(doc.root()));
  }();
  auto drives = start_drive_sim(dir, file);
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file, "--peers", FakeController::kPeers}, "pl");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--peers", FakeController::kPeers}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  FakeController ctl(domain);
  ASSERT_TRUE(ctl.ready()) << read_file(dir / "gw.err");

  const Eigen::Vector4d early(0.1, -0.05, 0.02, 0.0), late(0.2, 0.1, -0.1, 0.05);
  for (;;) {
    hil::PlantState m;
    ASSERT_TRUE(ctl.states->take(m, std::chrono::seconds(10))) << "plant stopped publishing";
    const std::uint64_t k = m.header().step();
    ActuatorCommandData c;
    c.step = k;
    c.t_s = m.header().sim_time_s();
    c.gimbal_rate_cmd = k < 5 ? early : late;
    c.stepper_rate_cmd = k < 5 ? 0.01 : -0.02;
    bool rogue = false;
    if (k == 5) c.gimbal_rate_cmd[1] = std::nan("");                 // not finite
    if (k == 6) c.gimbal_rate_cmd = Eigen::Vector3d(0.1, 0.1, 0.1);  // wrong size
    if (k == 7) c.gimbal_rate_cmd[0] = 2.0;                          // over the 60 deg/s drive limit
    if (k == 8) {                                                    // a stale copy of accepted step 4 first
      ActuatorCommandData stale = c;
      stale.step = 4;
      stale.gimbal_rate_cmd = Eigen::Vector4d(0.9, 0.9, 0.9, 0.9);
      ctl.send(stale);
    }
    if (k == 9) {  // not the run's controller, though its header says "controller"
      rogue = true;
      c.gimbal_rate_cmd = Eigen::Vector4d(-0.7, -0.7, -0.7, -0.7);
    }
    if (k == 12) {
      ctl.stop(true, "test pulled it");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the stop arrives before step 12's command
    }
    if (k == 14) {
      ctl.stop(false, "test released it");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (rogue) {
      ctl.send_rogue(c);
      // The run's controller answers step 9 after the rogue: with the commands it sent before.
      ActuatorCommandData real = c;
      real.gimbal_rate_cmd = late;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ctl.send(real);
    } else {
      ctl.send(c);
    }
    if (k == 10) {  // an exact duplicate of step 10
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ctl.send(c);
    }
    if (m.final_sample()) break;
  }
  const auto rp = wait(dir, pl, "pl", 20), rg = wait(dir, gw, "gw", 20);
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(rg.code, 0) << rg.err;
  // The health topic carries the rejection counts the answers below carry.
  const std::string counts = "not_finite 1, wrong_size 1, over_limit 1, stale 2, unexpected_source 1";
  hil::Heartbeat hb;
  EXPECT_TRUE(wait_for_heartbeat(*ctl.peers_table, "gateway", message_holds(counts), 10, &hb))
      << "the gateway's last heartbeat: " << hb.message().to_string();
  ::kill(drives.pid, SIGTERM);
  wait(dir, drives, "drives", 10);
  const auto got = ctl.drain();

  ASSERT_EQ(got.size(), 61u);  // steps 0..60, one answer each, none for the stale or duplicate copies
  const auto& last = got.rbegin()->second;
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kNotFinite)], 1u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kWrongSize)], 1u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kOverLimit)], 1u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kStale)], 2u);
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kUnexpectedSource)], 1u);
  EXPECT_EQ(last.commands_accepted, 58u);  // 61 steps, 5-7 rejected; the rogue's step 9 is answered by the controller

  // Emergency stop: SAFE at step 12 at once; after the release, the 0.2 s hold-off.
  for (std::uint64_t k = 0; k < 12; ++k) EXPECT_FALSE(got.at(k).safe) << "step " << k;
  EXPECT_TRUE(got.at(12).safe);
  EXPECT_TRUE(got.at(12).fault_bits & kFaultEstop);
  EXPECT_NE(got.at(12).safe_reason.find("emergency stop: test pulled it (operator)"), std::string::npos)
      << got.at(12).safe_reason;
  EXPECT_TRUE(got.at(33).safe);
  EXPECT_TRUE(got.at(33).fault_bits & kFaultAwaitRearm);
  EXPECT_FALSE(got.at(34).safe) << got.at(34).safe_reason;  // released at 14, 20 steps of commands

  // At the drives' registers: every gimbal velocity written is the register value of
  // an accepted command or zero (enable, SAFE); never one of the bad ones.
  std::map<int, std::set<long long>> allowed, bad;
  for (int i = 0; i < 4; ++i) {
    const gateway::DriveMap m(p.drive(i).map);
    allowed[i + 1] = {0, *m.velocity_to_register(early[i]), *m.velocity_to_register(late[i])};
    bad[i + 1] = {*m.velocity_to_register(0.9), *m.velocity_to_register(-0.7)};
    if (i == 0) bad[1].insert(*m.velocity_to_register(2.0));
  }
  const gateway::StepperMap sm(p.stepper);
  allowed[5] = {0, *sm.pulse_rate_to_register(sm.pulse_rate(0.01)), *sm.pulse_rate_to_register(sm.pulse_rate(-0.02))};
  std::size_t checked = 0;
  for (const auto& w : drive_log(dir / "drives.csv")) {
    if (w.object != "target_velocity") continue;
    ++checked;
    EXPECT_TRUE(w.accepted) << "unit " << w.unit << " value " << w.value;
    EXPECT_TRUE(allowed[w.unit].count(w.value)) << "unit " << w.unit << " got " << w.value << " at cycle " << w.cycle;
    EXPECT_FALSE(bad[w.unit].count(w.value)) << "unit " << w.unit << " got a bad value " << w.value;
  }
  EXPECT_GE(checked, 5u * 61u);
}


// Realtime, modbus drives, the real plant and controller: a rogue participant (not the
// run's controller, though its header says so) floods hil/actuator_command at 40 kHz for
// a second. Every one of its samples is read and counted as an unexpected source, the
// controller's commands keep being accepted (the reader keeps every sample; a flood cannot
// displace them), and none of the rogue's values reaches a drive register.
TEST(GatewaySafety, AFloodAt40kHzIsCountedAndDisplacesNothing) {
  TempDir dir;
  TestDomain test_domain;
  const int domain = test_domain.id();
  const auto file = modbus_scenario(dir, "flood.yaml", 15133, {{"duration_s: 20.0", "duration_s: 3.0"}});
  const auto p = [&] {
    const auto doc = config::Document::load(file);
    return gateway::loadGatewayParams(doc.root(), loadRunConfig(doc.root()));
  }();
  auto drives = start_drive_sim(dir, file, "realtime");
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file, "--clock", "realtime"}, "pl");
  auto ct = start(dir, {bin("hil-controller"), "--config", file, "--clock", "realtime"}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--clock", "realtime"}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  dds::Participant mon(FakeController::config(domain), {"monitor", dds::Role::kMonitor});
  // A realtime participant of the run's file: its writer offers the deadline the gateway requests.
  const RunConfig run = [&] {
    const auto doc = config::Document::load(file);
    RunConfig r = loadRunConfig(doc.root());
    r.clock = ClockMode::kRealtime;
    r.controller_period_s = r.gateway_period_s = r.dt_s;
    return r;
  }();
  dds::Participant rogue(FakeController::config(domain), {"controller-rogue", dds::Role::kController}, run);
  auto states = mon.reader<hil::ActuatorState>(dds::Qos::kLatest);
  // Keep-all: every sample it writes reaches the gateway's reader, so the count can be exact.
  auto flood = rogue.writer<hil::ActuatorCommand>(dds::Qos::kStream);
  ActuatorStateData last;
  auto drain = [&] {
    hil::ActuatorState m;
    while (states->take(m, std::chrono::milliseconds(0))) {
      ActuatorStateData a;
      if (convert::from_idl(m, a)) last = a;
    }
  };
  // Under way: the controller's commands accepted, the rogue matched with the gateway.
  const auto until = Clock::now() + std::chrono::seconds(30);
  while ((last.commands_accepted == 0 || flood->matched() < 2) && Clock::now() < until) {
    drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(last.commands_accepted, 0u) << read_file(dir / "gw.err");
  ASSERT_GE(flood->matched(), 2);  // the gateway and the plant read commands

  ActuatorCommandData bad;
  bad.gimbal_rate_cmd = Eigen::Vector4d(-0.7, -0.7, -0.7, -0.7);
  bad.stepper_rate_cmd = -0.02;
  const std::uint64_t accepted_at_flood_start = last.commands_accepted;
  const auto t0 = Clock::now();
  std::uint64_t sent = 0;
  for (auto next = t0; Clock::now() - t0 < std::chrono::seconds(1); next += std::chrono::microseconds(25)) {
    while (Clock::now() < next) {
    }
    bad.step = last.step + 1;
    bad.t_s = last.t_s;
    if (flood->write(convert::to_idl(bad, "controller"))) ++sent;
  }
  const double rate_hz = static_cast<double>(sent) / since(t0, Clock::now());
  ASSERT_TRUE(flood->wait_acked(std::chrono::seconds(10)));  // all in the gateway's reader
  const std::uint64_t accepted_at_flood_end = [&] {
    drain();
    return last.commands_accepted;
  }();
  const auto rp = wait(dir, pl, "pl", 20), rc = wait(dir, ct, "ct", 20), rg = wait(dir, gw, "gw", 20);
  drain();
  ::kill(drives.pid, SIGTERM);
  wait(dir, drives, "drives", 10);
  std::printf("flood: %llu samples at %.0f Hz; gateway: %llu unexpected_source, %llu commands accepted\n",
              static_cast<unsigned long long>(sent), rate_hz,
              static_cast<unsigned long long>(last.rejected[static_cast<int>(RejectReason::kUnexpectedSource)]),
              static_cast<unsigned long long>(last.commands_accepted));
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(rc.code, 0) << rc.err;
  EXPECT_EQ(rg.code, 0) << rg.err;
  EXPECT_GT(rate_hz, 20000.0) << "the test could not flood fast enough to mean anything";
  EXPECT_EQ(last.rejected[static_cast<int>(RejectReason::kUnexpectedSource)], sent);
  EXPECT_FALSE(last.safe) << last.safe_reason;
  // The controller kept commanding through the flood: about one command per 10 ms period
  // (100 in the flood's second; displaced commands would leave almost none).
  EXPECT_GT(accepted_at_flood_end - accepted_at_flood_start, 50u);
  EXPECT_GT(last.commands_accepted, 200u);  // of 300 plant steps
  std::size_t checked = 0;
  for (const auto& w : drive_log(dir / "drives.csv")) {
    if (w.object != "target_velocity" || w.unit > 4) continue;
    ++checked;
    const gateway::DriveMap dm(p.drive(w.unit - 1).map);
    EXPECT_NE(w.value, *dm.velocity_to_register(-0.7)) << "the rogue's value reached unit " << w.unit << " at cycle " << w.cycle;
  }
  EXPECT_GT(checked, 100u);
}

}  // namespace
}  // namespace hil::test
