// Faults injected at the drives, across processes, against hil-drive-sim over Modbus TCP
// on 127.0.0.1: a SIGKILLed gateway (the drives' own watchdog stops them), an emulator
// killed and restarted mid-run (a position jump: SAFE until re-armed), a wrong unit id
// and an absent emulator (faults naming the unit and the bus). Each case also reads the
// emulator's write log: no bad value ever reached a drive register.
// DDS domains from the tests' allocator; Modbus ports 15140-15143 and 15145-15147 (15144:
// test_gateway_modbus_realtime). Runs alone (RUN_SERIAL): the first case is realtime.
#include "test_gateway_helpers.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/modbus/params.hpp"
#include "hil/run/run_config.hpp"

#include <modbus/modbus.h>

#include <cmath>
#include <optional>
#include <regex>

namespace hil::test {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }


std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Waits (bounded) until `file` holds `what` at least `n` times; true when it does.
bool wait_for_lines(const std::string& file, const std::string& what, std::size_t n, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (count(read_file(file), what) < n) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// What reached the drives: only accepted writes, only to the bench's units, every target
// velocity within its drive's limit. Returns the target velocities written, in order.
std::vector<DriveWrite> expect_no_bad_value(const std::string& log_file, const gateway::GatewayParams& p) {
  std::vector<DriveWrite> targets;
  for (const auto& w : drive_log(log_file)) {
    EXPECT_TRUE(w.accepted) << log_file << ": " << w.object << " " << w.value << " at cycle " << w.cycle;
    EXPECT_TRUE((w.unit >= 1 && w.unit <= 5) || (w.unit == 247 && w.object == "cycle")) << "unit " << w.unit;
    if (w.object != "target_velocity") continue;
    targets.push_back(w);
    if (w.unit >= 1 && w.unit <= 4) {
      const gateway::DriveMap m(p.drive(w.unit - 1).map);
      EXPECT_LE(std::abs(m.command_register_to_velocity(w.value)), p.drive(w.unit - 1).rate_max + 1e-6)
          << "unit " << w.unit << " value " << w.value;
    }
  }
  return targets;
}

// The test as the controller of a lockstep run: one command per plant state, and the
// gateway's answer to it.
struct Lockstep {
  explicit Lockstep(int domain) : ctl(domain) {}
  std::optional<ActuatorStateData> step(const Eigen::Vector4d& gimbal_rate) {
    hil::PlantState m;
    if (!ctl.states->take(m, std::chrono::seconds(10))) return std::nullopt;
    ActuatorCommandData c;
    c.step = m.header().step();
    c.t_s = m.header().sim_time_s();
    c.gimbal_rate_cmd = gimbal_rate;
    ctl.send(c);
    hil::ActuatorState a;
    const auto end = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < end) {
      if (!ctl.actuators->take(a, std::chrono::milliseconds(100))) continue;
      ActuatorStateData s;
      if (convert::from_idl(a, s) && s.step == c.step) return s;
    }
    return std::nullopt;
  }
  FakeController ctl;
};

// Realtime: the gateway dies with SIGKILL mid-manoeuvre, the drives turning. Each
// emulated drive quick-stops on its own within the drive watchdog (10 gateway periods,
// written by the gateway at enable) and then faults with 0x8130, as the emulator's log
// and its registers, read by the test as a Modbus master, show.
TEST(GatewayFaults, AKilledGatewayLeavesTheDrivesQuickStoppedWithinTheWatchdog) {
  TempDir dir;
  TestDomain test_domain;
  const int domain = test_domain.id(), port = 15140;
  const auto file = modbus_scenario(dir, "rt.yaml", port, {{"duration_s: 20.0", "duration_s: 60.0"},
                                                           {"clock: lockstep", "clock: realtime"}});
  const auto p = gateway_params_of(file);
  const double watchdog = gateway::modbus::drive_watchdog(gateway::modbus_params(p), p);
  ASSERT_DOUBLE_EQ(watchdog, 0.1);
  auto drives = start_drive_sim(dir, file, "realtime");
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file}, "pl");
  auto ct = start(dir, {bin("hil-controller"), "--config", file}, "ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  dds::Participant part(FakeController::config(domain), {"monitor", dds::Role::kMonitor});
  auto states = part.reader<hil::ActuatorState>(dds::Qos::kLatest);

  // Mid-manoeuvre: the gimbals well on their way (the 90 deg roll starts at 2 s).
  double rate = 0.0;
  const auto t0 = Clock::now();
  while (rate < 20 * kDeg && since(t0) < 30) {
    hil::ActuatorState m;
    ActuatorStateData a;
    if (states->take(m, std::chrono::milliseconds(10)) && convert::from_idl(m, a) && !a.safe)
      rate = a.gimbal_rate.cwiseAbs().maxCoeff();
  }
  ASSERT_GE(rate, 20 * kDeg) << read_file(dir / "gw.err") << read_file(dir / "drives.err");
  ::kill(gw.pid, SIGKILL);
  const auto killed = Clock::now();
  EXPECT_EQ(count(read_file(dir / "drives.err"), "quick stop"), 0u) << "tripped before the kill";

  // The emulator's own account: every drive trips, then faults once at standstill.
  const std::string err = dir / "drives.err";
  ASSERT_TRUE(wait_for_lines(err, "quick stop, then fault", 5, 5.0)) << read_file(err);
  const double tripped = since(killed);
  ASSERT_TRUE(wait_for_lines(err, "stopped: fault, error code 0x8130", 5, 5.0)) << read_file(err);
  const double stopped = since(killed);
  std::printf("gimbal rate %.1f deg/s at the kill; every drive quick-stopped %.0f ms and faulted %.0f ms after it "
              "(watchdog %.0f ms)\n", rate / kDeg, tripped * 1e3, stopped * 1e3, watchdog * 1e3);
  // Seen by polling the emulator's stderr; the watchdog's own figure is exact (below).
  EXPECT_LE(tripped, watchdog + 0.2);
  const std::string text = read_file(err);
  const std::regex silent("no valid write for ([0-9.]+) s");
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), silent); it != std::sregex_iterator(); ++it, ++n) {
    const double s = std::stod((*it)[1]);
    EXPECT_GE(s, watchdog - 1e-6);
    EXPECT_LE(s, watchdog + 0.02 + 1e-6) << "one emulator period of resolution";
  }
  EXPECT_EQ(n, 5u);

  // The registers, as any Modbus master reads them: fault 0x8130, standing still.
  modbus_t* mb = modbus_new_tcp("127.0.0.1", port);
  ASSERT_NE(mb, nullptr);
  modbus_set_response_timeout(mb, 1, 0);
  ASSERT_EQ(modbus_connect(mb), 0) << modbus_strerror(errno);
  // The velocity is a step mean: zero from the step after standstill on.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  for (int unit = 1; unit <= 5; ++unit) {
    modbus_set_slave(mb, unit);
    std::uint16_t sw = 0, code = 0, vel[2] = {1, 1};
    ASSERT_EQ(modbus_read_registers(mb, 0x6041, 1, &sw), 1) << "unit " << unit << ": " << modbus_strerror(errno);
    ASSERT_EQ(modbus_read_registers(mb, 0x603F, 1, &code), 1);
    ASSERT_EQ(modbus_read_registers(mb, 0x606C, 2, vel), 2);
    EXPECT_TRUE(sw & 0x0008) << "unit " << unit << " statusword " << sw;
    EXPECT_FALSE(cia402::operation_enabled(sw)) << "unit " << unit;
    EXPECT_EQ(code, 0x8130) << "unit " << unit;
    EXPECT_EQ(vel[0], 0) << "unit " << unit;
    EXPECT_EQ(vel[1], 0) << "unit " << unit;
  }
  modbus_close(mb);
  modbus_free(mb);

  for (auto* c : {&pl, &ct, &drives}) ::kill(c->pid, SIGTERM);
  wait(dir, pl, "pl", 10);
  wait(dir, ct, "ct", 10);
  wait(dir, drives, "drives", 10);
  const auto targets = expect_no_bad_value(dir / "drives.csv", p);
  EXPECT_GT(targets.size(), 100u);
}

// Lockstep: the emulator is SIGKILLed mid-run and restarted, its drives back at the
// file's initial positions. The gateway is SAFE while the bus is gone, then SAFE with
// the position jump of gimbal drive 1 named; valid commands and the hold-off do not end
// it, only an EmergencyStop release does. Until then only zero velocities reach the
// restarted drives.
TEST(GatewayFaults, ARestartedEmulatorIsAPositionJumpAndStaysSafeUntilReArmed) {
  TempDir dir;
  TestDomain test_domain;
  const int domain = test_domain.id(), port = 15141;
  // The bus is tried again 10 ms after each failure (the test steps faster than real time).
  const auto file = modbus_scenario(dir, "mb.yaml", port,
                                    {{"duration_s: 20.0", "duration_s: 5.0"},
                                     {"    timeout_s: 0.05", "    timeout_s: 0.05\n    retry_interval_s: 0.01"}});
  const auto p = gateway_params_of(file);
  auto drives = start_drive_sim(dir, file);
  ::setenv("HIL_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  auto pl = start(dir, {bin("hil-plant"), "--config", file, "--peers", FakeController::kPeers}, "pl");
  auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--peers", FakeController::kPeers}, "gw");
  ::unsetenv("HIL_DOMAIN_ID");
  Lockstep run(domain);
  ASSERT_TRUE(run.ctl.ready()) << read_file(dir / "gw.err");

  const Eigen::Vector4d moving(0.5, 0.5, 0.0, 0.0);  // 28.6 deg/s on gimbals 1 and 2
  std::optional<ActuatorStateData> s;
  for (int k = 0; k < 30; ++k) {
    s = run.step(moving);
    ASSERT_TRUE(s) << "step " << k;
    ASSERT_FALSE(s->safe) << s->safe_reason;
  }
  const double moved = (s->gimbal_angle(0) - p.gimbal_angle_init(0)) / kDeg;
  EXPECT_GT(moved, 8.0);  // 0.3 s at 28.6 deg/s

  ::kill(drives.pid, SIGKILL);
  wait(dir, drives, "drives", 5);
  for (int k = 0; k < 10; ++k) {
    s = run.step(moving);
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->safe);
    EXPECT_TRUE(s->fault_bits & kFaultBackend) << s->safe_reason;  // reset by peer, then cannot connect
  }

  auto drives2 = start_drive_sim(dir, file, "", "drives2");
  int steps2 = 0;  // steps (cycles of the restarted emulator) before the release
  // The gateway tries the bus again every retry_interval_s: step until it has.
  for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
       std::chrono::steady_clock::now() < until; ++steps2) {
    s = run.step(moving);
    ASSERT_TRUE(s) << "step " << steps2 << " after the restart: " << read_file(dir / "gw.err") << read_file(dir / "pl.err");
    if (s->fault_bits & kFaultPositionJump) break;
  }
  ASSERT_TRUE(s->fault_bits & kFaultPositionJump) << s->safe_reason;
  std::printf("after the restart: %s\n", s->safe_reason.c_str());
  EXPECT_TRUE(s->safe);
  EXPECT_NE(s->safe_reason.find("position jump: gimbal drive 1 moved -" + std::to_string(static_cast<int>(moved))),
            std::string::npos)
      << s->safe_reason;
  EXPECT_NE(s->safe_reason.find("tolerance 2 deg + 0.6 deg motion; needs re-arm"), std::string::npos) << s->safe_reason;
  EXPECT_NEAR(s->gimbal_angle(0), p.gimbal_angle_init(0), 1e-4) << "the restarted drive's position is reported";
  // The bus is back and clean, commands keep coming, the hold-off (0.2 s) passes: SAFE.
  for (int k = 0; k < 50; ++k, ++steps2) {
    s = run.step(moving);
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->safe) << "step " << k << " after the jump";
    EXPECT_TRUE(s->fault_bits & kFaultAwaitRearm);
    EXPECT_TRUE(s->fault_bits & kFaultPositionJump);
    EXPECT_NE(s->safe_reason.find("position jump"), std::string::npos) << s->safe_reason;
  }
  hil::Heartbeat hb;
  EXPECT_TRUE(wait_for_heartbeat(*run.ctl.peers_table, "gateway", message_holds("SAFE: position jump: gimbal drive 1"), 10,
                                 &hb))
      << "the gateway's last heartbeat: " << hb.message().to_string();

  // The operator re-arms: in command again within a few steps (the release and the
  // commands travel on different topics).
  run.ctl.stop(false, "operator checked the bench");
  int resumed = -1;
  for (int k = 0; k < 30 && resumed < 0; ++k) {
    s = run.step(moving);
    ASSERT_TRUE(s);
    if (!s->safe) resumed = k;
  }
  ASSERT_GE(resumed, 0) << s->safe_reason;
  EXPECT_FALSE(s->fault_bits & kFaultPositionJump);
  for (int k = 0; k < 5; ++k) s = run.step(moving);
  EXPECT_GT(s->gimbal_rate(0), 0.4);

  for (auto* c : {&pl, &gw, &drives2}) ::kill(c->pid, SIGTERM);
  wait(dir, pl, "pl", 10);
  wait(dir, gw, "gw", 10);
  wait(dir, drives2, "drives2", 10);
  expect_no_bad_value(dir / "drives.csv", p);
  // The restarted drives got only zero velocities until the release was sent.
  const auto targets = expect_no_bad_value(dir / "drives2.csv", p);
  std::size_t before = 0, after = 0;
  for (const auto& w : targets) {
    if (w.cycle < steps2) {
      ++before;
      EXPECT_EQ(w.value, 0) << "unit " << w.unit << " at cycle " << w.cycle << ", before the re-arm";
    } else if (w.value != 0) {
      ++after;
    }
  }
  EXPECT_GE(before, 5u * 50u);
  EXPECT_GT(after, 0u) << "moving again after the re-arm";
}

// A wrong unit id (the gateway looks for unit 7, the drives are 1..4) and an emulator
// that is not there: SAFE from the first step, the reason naming the unit or the bus,
// and nothing but zeros ever written.
TEST(GatewayFaults, AWrongUnitIdAndAnAbsentEmulatorAreFaultsNamingTheUnitAndTheBus) {
  struct Case {
    const char* name;
    bool emulator;
    std::vector<std::pair<std::string, std::string>> edits;
    std::vector<std::string> expect;
    int port;
  };
  const std::vector<Case> cases = {
      {"wrong unit", true, {{"    unit_id: 1 ", "    unit_id: 7 "}},
       {"gimbal drive 1 (unit 7): reading", "Connection timed out"}, 15142},
      {"absent", false, {}, {"modbus tcp 127.0.0.1:15143: cannot connect: Connection refused"}, 15143},
  };
  for (const auto& c : cases) {
    TempDir dir;
    TestDomain domain;
    const auto file = modbus_scenario(dir, "mb.yaml", c.port, c.edits);
    const auto p = gateway_params_of(file);
    std::optional<runner::Child> drives;
    if (c.emulator) drives = start_drive_sim(dir, modbus_scenario(dir, "emu.yaml", c.port));  // the bench as it is
    ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
    auto pl = start(dir, {bin("hil-plant"), "--config", file, "--peers", FakeController::kPeers}, "pl");
    auto gw = start(dir, {bin("hil-gateway"), "--config", file, "--peers", FakeController::kPeers}, "gw");
    ::unsetenv("HIL_DOMAIN_ID");
    Lockstep run(domain.id());
    ASSERT_TRUE(run.ctl.ready()) << c.name << ": " << read_file(dir / "gw.err");
    for (int k = 0; k < 20; ++k) {
      const auto s = run.step(Eigen::Vector4d(0.1, 0.1, 0.1, 0.1));
      ASSERT_TRUE(s) << c.name << " step " << k;
      EXPECT_TRUE(s->safe) << c.name << " step " << k;
      EXPECT_TRUE(s->fault_bits & kFaultBackend) << c.name;
      for (const auto& e : c.expect) EXPECT_NE(s->safe_reason.find(e), std::string::npos) << c.name << ": " << s->safe_reason;
    }
    hil::Heartbeat hb;
    EXPECT_TRUE(wait_for_heartbeat(*run.ctl.peers_table, "gateway", message_holds("SAFE: " + c.expect.front()), 10, &hb))
        << c.name << ": the gateway's last heartbeat: " << hb.message().to_string();
    ::kill(pl.pid, SIGTERM);
    ::kill(gw.pid, SIGTERM);
    wait(dir, pl, "pl", 10);
    wait(dir, gw, "gw", 10);
    if (drives) {
      ::kill(drives->pid, SIGTERM);
      wait(dir, *drives, "drives", 10);
      for (const auto& w : expect_no_bad_value(dir / "drives.csv", p)) EXPECT_EQ(w.value, 0) << c.name;
    }
  }
}


// The same faults seen by the lab user, through `hil run`: an absent emulator, a wrong
// unit id and an emulator killed mid-run each end with exit 4 (unhealthy) and a reason
// naming the bus or the unit, within a bound (a drive that never answers costs one
// timeout per retry interval, not one per step: 2 s here, not 100 s), with the whole
// run kept (every row, SAFE in timeseries.csv and in summary.json's episodes and verdict),
// and nothing but zero or the accepted commands at the drives.
TEST(GatewayFaults, ThroughHilRunEachDriveFaultIsAnUnhealthyRunNamingTheBus) {
  struct Case {
    const char* name;
    int port;
    bool emulator, kill_mid_run;
    std::vector<std::pair<std::string, std::string>> edits;
    std::vector<std::string> reasons;  // one of them
  };
  const std::vector<Case> cases = {
      {"absent", 15145, false, false, {}, {"modbus tcp 127.0.0.1:15145: cannot connect: Connection refused"}},
      {"wrong unit", 15146, true, false, {{"    unit_id: 1 ", "    unit_id: 7 "}},
       // Error code, controlword and statusword: one read (the controlword is the layout's).
       {"gimbal drive 1 (unit 7): reading 3 registers at 0x603F: Connection timed out"}},
      // A killed peer: the drive or the bus named, whichever request noticed first (the
      // reason is cut at the 96 characters of ActuatorState.safe_reason).
      {"killed mid-run", 15147, true, true, {}, {"modbus tcp 127.0.0.1:15147", " (unit "}},
  };
  auto named = [](const std::string& text, const std::vector<std::string>& reasons) {
    for (const auto& r : reasons)
      if (text.find(r) != std::string::npos) return true;
    return false;
  };
  for (const auto& c : cases) {
    TempDir dir;
    TestDomain domain;
    const auto file = modbus_scenario(dir, "mb.yaml", c.port, c.edits);
    const auto p = gateway_params_of(file);
    std::optional<runner::Child> drives;
    if (c.emulator) drives = start_drive_sim(dir, modbus_scenario(dir, "emu.yaml", c.port));  // the bench as it is
    const auto t0 = Clock::now();
    auto run = start(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "out"}, "run");
    if (c.kill_mid_run) {
      // Rows are written as the run goes: kill the drives a quarter of the way in.
      const auto until = Clock::now() + std::chrono::seconds(30);
      while (csv_rows(dir / "out/timeseries.csv") < 500 && Clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      ASSERT_GE(csv_rows(dir / "out/timeseries.csv"), 500u) << c.name << ": " << read_file(dir / "run.err");
      ::kill(drives->pid, SIGKILL);
      wait(dir, *drives, "drives", 5);
    }
    const auto r = wait(dir, run, "run", 60);
    const double wall = since(t0);
    std::printf("%s: exit %d after %.1f s\n", c.name, r.code, wall);
    EXPECT_EQ(r.code, 4) << c.name << ": " << r.err;
    EXPECT_LT(wall, 30.0) << c.name;
    EXPECT_NE(r.err.find("hil run: unhealthy: the gateway was SAFE from "), std::string::npos) << c.name << ": " << r.err;
    EXPECT_TRUE(named(r.err, c.reasons)) << c.name << ": " << r.err;
    // Kept: every row, with the SAFE column; the episode and the verdict in summary.json.
    EXPECT_EQ(csv_rows(dir / "out/timeseries.csv"), 2001u) << c.name;
    const auto cols = csv_columns(dir / "out/timeseries.csv");
    ASSERT_TRUE(cols.count("safe")) << c.name;
    // The last row is the final plant state, which no command answers: its actuator cells are empty.
    EXPECT_EQ(cols.at("safe").at(1999), 1.0) << c.name;
    if (c.kill_mid_run) {
      EXPECT_EQ(cols.at("safe").at(100), 0.0) << "SAFE before the drives died";
    }
    const auto sum = summary(dir / "out");
    ASSERT_GE(sum["health"]["safe_episodes"].size(), 1u) << c.name;
    EXPECT_TRUE(named(sum["health"]["safe_episodes"][0]["reason"].as<std::string>(), c.reasons)) << c.name;
    EXPECT_EQ(sum["verdict"]["exit_code"].as<int>(), 4) << c.name;
    if (drives) {
      if (!c.kill_mid_run) {
        ::kill(drives->pid, SIGTERM);
        wait(dir, *drives, "drives", 10);
      }
      // Commands went to units 1..4 at 1 + i; with unit 7, nothing answered but units 8..
      for (const auto& w : expect_no_bad_value(dir / "drives.csv", p)) {
        if (std::string(c.name) == "wrong unit") {
          EXPECT_EQ(w.value, 0) << c.name;
        }
      }
    }
  }
}

}  // namespace
}  // namespace hil::test
