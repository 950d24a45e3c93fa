// Realtime: a restarted plant rejoins a running bench (docs/interface.md#rejoin). The
// plant is killed mid-manoeuvre: the gateway goes SAFE on its watchdog, the controller
// commands nothing, both stay up and say on their heartbeat that they wait; a plant
// started again with the same command line continues the bench's steps from the drives'
// angles and the loop runs again. A plant that never comes back ends the run within
// run.rejoin_timeout_s, named. Alone (RUN_SERIAL): realtime.
#include "test_gateway_helpers.hpp"

#include "hil/cli/exit_codes.hpp"

#include <cmath>
#include <functional>
#include <regex>
#include <sstream>

namespace hil::test {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double since(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// What a monitor on the bench sees: actuator and plant states, commands, heartbeats.
struct Monitor {
  explicit Monitor(int domain)
      : part(FakeController::config(domain), {"monitor", dds::Role::kMonitor}),
        actuators(part.reader<hil::ActuatorState>(dds::Qos::kLatest)),
        states(part.reader<hil::PlantState>(dds::Qos::kLatest)),
        commands(part.reader<hil::ActuatorCommand>(dds::Qos::kLatest)),
        peers(part) {}

  // Takes what came; true once `done` holds for an actuator state, false after `timeout_s`.
  bool until(const std::function<bool(const ActuatorStateData&)>& done, double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      take_states();
      hil::ActuatorState m;
      if (!actuators->take(m, std::chrono::milliseconds(2))) continue;
      ActuatorStateData a;
      if (!convert::from_idl(m, a)) continue;
      last = a;
      if (done(a)) return true;
    }
    return false;
  }
  void take_states() {
    hil::PlantState m;
    while (states->take(m)) {
      PlantStateData s;
      if (!convert::from_idl(m, s)) continue;
      if (!have_state) first_state = s;
      have_state = true;
      last_state = s;
    }
    hil::ActuatorCommand c;
    while (commands->take(c)) ++commands_seen;
  }
  // The heartbeat message of `who` once it contains `text`; "" after `timeout_s`.
  std::string message(const std::string& who, const std::string& text, double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      until([](const ActuatorStateData&) { return false; }, 0.05);
      peers.poll();
      hil::Heartbeat hb;
      if (peers.get(who, hb) && hb.message().to_string().find(text) != std::string::npos) return hb.message().to_string();
    }
    return "";
  }
  // Forgets the plant states seen so far: the next one is the first again.
  void restart_states() { have_state = false; }

  dds::Participant part;
  std::unique_ptr<dds::Reader<hil::ActuatorState>> actuators;
  std::unique_ptr<dds::Reader<hil::PlantState>> states;
  std::unique_ptr<dds::Reader<hil::ActuatorCommand>> commands;
  dds::PeerTable peers;
  ActuatorStateData last;
  PlantStateData first_state, last_state;
  bool have_state = false;
  std::uint64_t commands_seen = 0;
};

std::vector<std::string> argv_of(const std::string& exe, const std::string& file) {
  return {bin(exe), "--config", file, "--clock", "realtime"};
}

// `time_scale`: the run's run.time_scale (not 1: the controller and gateway follow the
// plant's clock, which stops while no plant runs).
void kill_and_rejoin(const std::string& time_scale) {
  TempDir dir;
  // A plant silent for 3 s (max(3 s, step_timeout_s)) is gone; the bench waits up to 60 s.
  // Over UDP: a process restarted after a SIGKILL on the same host may take the dead one's
  // shared-memory port, and its peers' data then did not reach it (docs/fastdds.md#shm-restart).
  const auto file = write_scenario(dir, "rt.yaml", {{"duration_s: 20.0", "duration_s: 120.0"},
                                                   {"step_timeout_s: 5.0", "step_timeout_s: 1.0\n  rejoin_timeout_s: 60.0\n  time_scale: " + time_scale},
                                                   {"- t_s: 2.0", "- t_s: 0.3"},
                                                   {"transport: loopback ", "transport: udp_loopback "}});
  TestDomain test_domain;
  const int domain = test_domain.id();
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, argv_of("hil-plant", file), "pl");
  auto ct = start(dir, argv_of("hil-controller", file), "ct");
  auto gw = start(dir, argv_of("hil-gateway", file), "gw");
  Monitor mon(domain);

  // Mid-manoeuvre: 1.2 s into it, the gimbals moving and well away from where they started.
  ASSERT_TRUE(mon.until([](const ActuatorStateData& a) { return a.step >= 150 && a.gimbal_rate.cwiseAbs().maxCoeff() > 0.0; }, 40))
      << read_file(dir / "pl.err") << read_file(dir / "ct.err") << read_file(dir / "gw.err");
  ::kill(pl.pid, SIGKILL);
  const auto killed = Clock::now();
  wait(dir, pl, "pl", 5);

  // The gateway: SAFE on its watchdog, the drives ramped to a stop.
  ASSERT_TRUE(mon.until([](const ActuatorStateData& a) { return a.safe; }, 10));
  const double to_safe = since(killed, Clock::now());
  std::printf("gateway SAFE %.0f ms after the plant's SIGKILL: %s\n", to_safe * 1e3, mon.last.safe_reason.c_str());
  EXPECT_TRUE(mon.last.fault_bits & kFaultWatchdog);
  EXPECT_NE(mon.last.safe_reason.find("watchdog"), std::string::npos) << mon.last.safe_reason;
  ASSERT_TRUE(mon.until([](const ActuatorStateData& a) { return a.gimbal_rate.cwiseAbs().maxCoeff() == 0.0; }, 10));
  const std::uint64_t commands_at_safe = mon.commands_seen;  // the last ones came before the watchdog tripped

  // Both stay up and say that they wait; the controller commands nothing meanwhile.
  const std::string ct_waits = mon.message("controller", "waiting for plant to rejoin", 30);
  const std::string gw_waits = mon.message("gateway", "waiting for plant to rejoin", 30);
  std::printf("waiting: controller '%s', gateway '%s' (%.1f s after the kill)\n", ct_waits.c_str(), gw_waits.c_str(),
              since(killed, Clock::now()));
  ASSERT_FALSE(ct_waits.empty()) << read_file(dir / "ct.err");
  ASSERT_FALSE(gw_waits.empty()) << read_file(dir / "gw.err");
  EXPECT_FALSE(runner::poll(ct)) << read_file(dir / "ct.err");
  EXPECT_FALSE(runner::poll(gw)) << read_file(dir / "gw.err");
  mon.until([](const ActuatorStateData&) { return false; }, 0.2);
  EXPECT_EQ(mon.commands_seen, commands_at_safe) << "the controller commanded without a plant";
  const ActuatorStateData before = mon.last;
  const PlantStateData last_before = mon.last_state;
  EXPECT_TRUE(before.safe);
  // The drives moved: a plant that started from the scenario's angles would be seen.
  const Eigen::Vector4d initial(-70.0 * kDeg, 0.0, 75.0 * kDeg, 0.0);
  ASSERT_EQ(before.gimbal_angle.size(), 4);
  EXPECT_GT((before.gimbal_angle - initial).cwiseAbs().maxCoeff(), 5 * kDeg);

  // A plant again, the same command line.
  mon.restart_states();
  auto pl2 = start(dir, argv_of("hil-plant", file), "pl2");
  const auto restarted = Clock::now();
  ASSERT_TRUE(mon.until([&](const ActuatorStateData&) { return mon.have_state; }, 40)) << read_file(dir / "pl2.err");
  const PlantStateData first = mon.first_state;
  const double to_state = since(restarted, Clock::now());
  // Where it started, from its own line: the monitor's reader may match its writer a few
  // steps late (the plant's start handshake is with the controller and the gateway only).
  const std::string err = read_file(dir / "pl2.err");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m,
                                std::regex("rejoining a running bench at step ([0-9]+) \\(t = ([0-9.]+) s\\): actuators from "
                                           "gateway's state of step ([0-9]+) \\(gimbals \\[([^\\]]*)\\] deg, stepper "
                                           "([-0-9.]+) deg\\), body from the scenario's initial conditions")))
      << err;
  const std::uint64_t k0 = std::stoull(m[1]);
  std::vector<double> g0;
  {
    std::stringstream ss(m[4].str());
    for (std::string x; std::getline(ss, x, ',');) g0.push_back(std::stod(x) * kDeg);
  }
  std::printf("restarted plant: first state seen %.1f s after its start; it started at step %llu (t = %s s; before the "
              "kill: %llu, gateway at %llu), gimbals [%s] deg (gateway [%.2f, %.2f, %.2f, %.2f])\n",
              to_state, static_cast<unsigned long long>(k0), m[2].str().c_str(),
              static_cast<unsigned long long>(last_before.step), static_cast<unsigned long long>(before.step),
              m[4].str().c_str(), before.gimbal_angle[0] / kDeg, before.gimbal_angle[1] / kDeg,
              before.gimbal_angle[2] / kDeg, before.gimbal_angle[3] / kDeg);
  EXPECT_GT(k0, last_before.step);
  EXPECT_GT(k0, before.step);
  EXPECT_EQ(std::stoull(m[3]), before.step);
  EXPECT_NEAR(std::stod(m[2]), static_cast<double>(k0) * 0.01, 0.006);
  ASSERT_EQ(g0.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(g0[i], before.gimbal_angle[i], 0.006 * kDeg) << "gimbal " << i;
  EXPECT_NEAR(std::stod(m[5]) * kDeg, before.stepper_angle, 0.006 * kDeg);
  // What the bench sees continues from there.
  EXPECT_GE(first.step, k0);
  EXPECT_NEAR(first.t_s, static_cast<double>(first.step) * 0.01, 1e-9);
  if (first.step == k0) {  // seen from its first state: the gateway's angles exactly
    EXPECT_LT((first.gimbal_angle - before.gimbal_angle).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(first.stepper_angle, before.stepper_angle, 1e-9);
  }

  // The gateway takes the new plant's commands and leaves SAFE after its hold-off; the loop runs.
  ASSERT_TRUE(mon.until([](const ActuatorStateData& a) { return !a.safe; }, 20)) << read_file(dir / "gw.err");
  const double to_resume = since(restarted, Clock::now()), outage = since(killed, restarted);
  std::printf("gateway out of SAFE %.1f s after the plant's restart (away %.1f s), at step %llu\n", to_resume, outage,
              static_cast<unsigned long long>(mon.last.step));
  // Its hold-off runs from the new plant's first commands, whatever time the drives' clock
  // ran on meanwhile (scaled: it does not wait for the new plant's clock to catch up).
  EXPECT_LT(to_resume, outage) << "the gateway waited for the plant's clock to catch up with the outage";
  EXPECT_GT(mon.last.step, before.step);
  EXPECT_GT(mon.last.commands_accepted, before.commands_accepted);
  ASSERT_TRUE(mon.until([](const ActuatorStateData& a) { return a.gimbal_rate.cwiseAbs().maxCoeff() > 0.0; }, 10));
  const std::uint64_t steps_at = mon.last_state.step;
  ASSERT_TRUE(mon.until([&](const ActuatorStateData&) { return mon.last_state.step > steps_at + 50; }, 20));
  EXPECT_NE(read_file(dir / "ct.err").find("plant heard again"), std::string::npos) << read_file(dir / "ct.err");

  for (auto* c : {&pl2, &ct, &gw}) ::kill(c->pid, SIGTERM);
  const auto rp = wait(dir, pl2, "pl2", 10), rc = wait(dir, ct, "ct", 10), rg = wait(dir, gw, "gw", 10);
  ::unsetenv("HIL_DOMAIN_ID");
  EXPECT_EQ(rp.code, cli::kInterrupted) << rp.err;
  EXPECT_EQ(rc.code, cli::kInterrupted) << rc.err;
  EXPECT_EQ(rg.code, cli::kInterrupted) << rg.err;
}

TEST(Rejoin, AKilledPlantMeansSafeAWaitingBenchAndARestartResumesFromTheDrives) { kill_and_rejoin("1"); }

// At twice the wall clock the controller and the gateway follow the plant's clock: it
// stops with the plant and comes back behind the gateway's, which goes on from where it was.
TEST(Rejoin, AtTwiceTheWallClockTheRestartResumesLikewise) { kill_and_rejoin("2"); }

TEST(Rejoin, APlantThatNeverComesBackEndsTheRunNamedWithinTheRejoinTimeout) {
  TempDir dir;
  const double rejoin_s = 6.0;
  const auto file = write_scenario(dir, "rt.yaml", {{"duration_s: 20.0", "duration_s: 120.0"},
                                                   {"step_timeout_s: 5.0", "step_timeout_s: 1.0\n  rejoin_timeout_s: 6.0"}});
  TestDomain test_domain;
  const int domain = test_domain.id();
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, argv_of("hil-plant", file), "pl");
  auto ct = start(dir, argv_of("hil-controller", file), "ct");
  auto gw = start(dir, argv_of("hil-gateway", file), "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  Monitor mon(domain);
  ASSERT_TRUE(mon.until([](const ActuatorStateData& a) { return a.commands_accepted > 50; }, 40))
      << read_file(dir / "pl.err") << read_file(dir / "gw.err");
  ::kill(pl.pid, SIGKILL);
  const auto killed = Clock::now();
  wait(dir, pl, "pl", 5);
  EXPECT_FALSE(mon.message("controller", "waiting for plant to rejoin", 30).empty()) << read_file(dir / "ct.err");

  const auto rc = wait(dir, ct, "ct", 60), rg = wait(dir, gw, "gw", 60);
  const double ended = since(killed, Clock::now());
  std::printf("controller and gateway gave up %.1f s after the plant's SIGKILL (run.rejoin_timeout_s %.0f s)\n", ended,
              rejoin_s);
  ASSERT_FALSE(rc.timed_out);
  ASSERT_FALSE(rg.timed_out);
  for (const Result* r : {&rc, &rg}) {
    EXPECT_EQ(r->code, cli::kProcessFailed) << r->err;
    EXPECT_NE(r->err.find(": plant silent for "), std::string::npos) << r->err;
    EXPECT_NE(r->err.find("no plant rejoined within run.rejoin_timeout_s (6 s)"), std::string::npos) << r->err;
  }
  // They waited: the plant was last heard at most one heartbeat (0.5 s) before the kill.
  EXPECT_GE(ended, rejoin_s - 0.5 - 0.1);
}

}  // namespace
}  // namespace hil::test
