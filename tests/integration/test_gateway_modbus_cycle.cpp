// The modbus backend's realtime cycle, in this process, against hil-drive-sim on its own
// clock on 127.0.0.1 (no DDS): the requests one cycle takes with the CiA 402 objects at
// their index and in the process-data layout of scenarios/p2_example1_modbus.yaml, with
// functions 3/16 and with function 23 (gateway.modbus.read_write_multiple); that what the
// drives report is what is read, every setpoint accepted; and drives without function 23
// a fault that names the key, with nothing but the enable's zeros written; drives on
// servers of their own exchanged at once. Counts, never timings. Ports 15152-15153,
// 15157-15158, 15180-15191.
#include "test_modbus_cycle.hpp"

#include "hil/cli/exit_codes.hpp"

#include <cmath>

namespace hil::test {
namespace {

struct Case {
  const char* base;
  bool process_data, fc23;
  double requests;  // per cycle, five drives
};

// P1: four velocity gimbals and the stepper. At their index a gimbal reads error code +
// controlword + statusword (one run: the controlword is the layout's), position, velocity:
// 3 reads and the write; the stepper's demand and position are adjacent: 3 reads too. In
// the process-data layout every read is one run. Function 23 takes the write along.
// P2: torque gimbals also read the actual torque (0x6077, one more run at their index).
const Case kCases[] = {
    {"scenarios/gcmg_roll90_modbus.yaml", false, false, 20}, {"scenarios/gcmg_roll90_modbus.yaml", false, true, 15},
    {"scenarios/gcmg_roll90_modbus.yaml", true, false, 10},  {"scenarios/gcmg_roll90_modbus.yaml", true, true, 5},
    {"scenarios/p2_example1_modbus.yaml", false, false, 24}, {"scenarios/p2_example1_modbus.yaml", false, true, 19},
    {"scenarios/p2_example1_modbus.yaml", true, false, 10},  {"scenarios/p2_example1_modbus.yaml", true, true, 5},
};

TEST(GatewayModbusCycle, RequestsPerCycleFollowTheLayoutAndFunction23) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.base) + (c.process_data ? ", process data" : ", index") + (c.fc23 ? ", function 23" : ", 3/16"));
    TempDir dir;
    const auto file = modbus_variant(dir, "rt.yaml", c.base, 15152, c.process_data, c.fc23);
    auto drives = start_drive_sim(dir, file, "realtime");
    EXPECT_EQ(cycle_and_check_feedback(gateway_params_of(file)), c.requests);
    stop_drive_sim(dir, drives);
    // Every setpoint reached a drive and was taken.
    EXPECT_GE(accepted_setpoints(dir / "drives.csv"), 5u * 21u);
  }
}

// Drives that do not take function 23 answer "illegal function": a bus fault in the
// readout that names the drive, the request and the key to change; the refused requests
// wrote nothing (only enable's zero targets reached the drives).
TEST(GatewayModbusCycle, DrivesWithoutFunction23AreAFaultThatNamesTheKey) {
  TempDir dir;
  const auto file = modbus_variant(dir, "rt.yaml", "scenarios/gcmg_roll90_modbus.yaml", 15153, true, true);
  auto drives = start_drive_sim(dir, file, "realtime", "drives", {"--no-read-write-multiple"});
  const auto p = gateway_params_of(file);
  {
    gateway::modbus::ModbusDriveBackend b(p);
    b.write(test_setpoints(p));
    b.cycle(p.period_s);
    EXPECT_TRUE(b.read().error);
    EXPECT_NE(b.read().fault_bits & kFaultBackend, 0u);
    EXPECT_EQ(b.read().fault, "gimbal drive 1 (unit 1): function 23 refused: set gateway.modbus.read_write_multiple: false");
    EXPECT_LE(b.read().fault.size(), 96u) << "ActuatorState.safe_reason keeps 96 characters";
  }
  stop_drive_sim(dir, drives);
  std::size_t zeros = 0;
  for (const auto& w : drive_log(dir / "drives.csv"))
    if (w.object == "target_velocity") {
      EXPECT_EQ(w.value, 0) << "unit " << w.unit << ": a setpoint through a refused request";
      ++zeros;
    }
  EXPECT_GE(zeros, 5u);  // enable's zero target, and the parking's
}

// One connection down (gateway.modbus.connections: the stepper on a server nobody runs):
// a bus fault naming that server, the stepper unread; the drives on the other server are
// enabled, written and read as before. Over two connections a cycle is still one request
// per drive (function 23, process data).
TEST(GatewayModbusCycle, AConnectionThatIsDownFaultsItsDrivesOnly) {
  TempDir dir;
  const auto served = modbus_variant(dir, "emu.yaml", "scenarios/gcmg_roll90_modbus.yaml", 15157, true, true);
  auto drives = start_drive_sim(dir, served, "realtime");
  const auto two = modbus_variant(dir, "two.yaml", "scenarios/gcmg_roll90_modbus.yaml", 15157, true, true, [](YAML::Node doc) {
    YAML::Node c;
    c["host"] = "127.0.0.1";
    c["port"] = 15158;  // nobody listens
    c["units"].push_back(5);
    doc["gateway"]["modbus"]["connections"].push_back(c);
  });
  const auto p = gateway_params_of(two);
  {
    gateway::modbus::ModbusDriveBackend b(p);
    b.write(test_setpoints(p));
    const std::uint64_t before = b.requests();
    b.cycle(p.period_s);  // enables the gimbal drives
    const std::uint64_t enabling = b.requests() - before;
    b.cycle(p.period_s);
    EXPECT_EQ(b.requests() - before - enabling, 4u) << "one request per gimbal drive, none to the stepper";
    EXPECT_TRUE(b.read().error);
    EXPECT_NE(b.read().fault_bits & kFaultBackend, 0u);
    EXPECT_EQ(b.read().fault, "modbus tcp 127.0.0.1:15158: cannot connect: Connection refused");
    EXPECT_FALSE(b.read().stepper_measured);
    for (int i = 0; i < p.count; ++i) EXPECT_TRUE(b.read().gimbal_measured[static_cast<std::size_t>(i)]) << i;
  }
  stop_drive_sim(dir, drives);
  std::map<int, std::size_t> velocities;
  for (const auto& w : drive_log(dir / "drives.csv"))
    if (w.object == "target_velocity" && w.value != 0) ++velocities[w.unit];
  for (int unit = 1; unit <= 4; ++unit) EXPECT_GE(velocities[unit], 1u) << "unit " << unit;
  EXPECT_EQ(velocities[5], 0u) << "the stepper on the server that is down got nothing";
}


// Every drive on a server of its own (P2's five on five connections): polled at once
// (parallel_connections, the default) or in turn, a cycle is one request per drive, what
// each drive reports is read and every setpoint taken.
TEST(GatewayModbusCycle, DrivesOnServersOfTheirOwnExchangeAtOnce) {
  for (const bool parallel : {true, false}) {
    SCOPED_TRACE(parallel ? "at once" : "in turn");
    TempDir dir;
    const auto file = modbus_variant(dir, "rt.yaml", "scenarios/p2_example1_modbus.yaml", 15180, true, true,
                                     [&](YAML::Node doc) { own_servers(doc, 15180, parallel); });
    auto drives = start_drive_sim(dir, file, "realtime");
    EXPECT_NE(read_file(dir / "drives.err").find("127.0.0.1:15180, 127.0.0.1:15181"), std::string::npos)
        << read_file(dir / "drives.err");
    EXPECT_EQ(cycle_and_check_feedback(gateway_params_of(file)), 5.0);
    const std::string said = gateway::modbus::ModbusDriveBackend(gateway_params_of(file)).describe();
    EXPECT_EQ(said.find("modbus tcp 127.0.0.1:15180"), std::string::npos) << "no drive on host:port: " << said;
    EXPECT_NE(said.find("modbus tcp 127.0.0.1:15185 (unit 5); "), std::string::npos) << said;
    EXPECT_TRUE(said.size() > 8 && said.substr(said.size() - 9) == (parallel ? "; at once" : "; in turn")) << said;
    stop_drive_sim(dir, drives);
    EXPECT_GE(accepted_setpoints(dir / "drives.csv"), 5u * 21u);
  }
}

// One server of a bench (--connection) runs on its own clock only: in lockstep the cycle
// registers on host:port step every drive. A connection the file does not have is refused.
TEST(GatewayModbusCycle, ADriveSimulatorAsOneServerIsRealtimeAndOfTheFilesConnections) {
  TempDir dir;
  const auto file = modbus_variant(dir, "rt.yaml", "scenarios/p2_example1_modbus.yaml", 15186, true, true,
                                   [](YAML::Node doc) { own_servers(doc, 15186, true); });
  const auto ls = run(dir, {bin("hil-drive-sim"), "--config", file, "--clock", "lockstep", "--connection", "1"}, 10, "ls");
  EXPECT_EQ(ls.code, cli::kUsage);
  EXPECT_NE(ls.err.find("--connection: expected --clock realtime"), std::string::npos) << ls.err;
  const auto far = run(dir, {bin("hil-drive-sim"), "--config", file, "--connection", "6"}, 10, "far");
  EXPECT_EQ(far.code, cli::kUsage);
  EXPECT_NE(far.err.find("--connection: expected 0..5 (gateway.modbus.connections of"), std::string::npos) << far.err;
  EXPECT_NE(far.err.find("found 6"), std::string::npos) << far.err;
}

// When every drive fails at once (none takes function 23), the readout names the first
// drive, though its server answers last (each server a hil-drive-sim of its own, drive 1's
// answering 20 ms late, none at host:port): the buses' results go into the readout in the
// drives' order, not in the order they came.
TEST(GatewayModbusCycle, FaultsOfServersPolledAtOnceAreNamedInTheDrivesOrder) {
  TempDir dir;
  const auto file = modbus_variant(dir, "rt.yaml", "scenarios/p2_example1_modbus.yaml", 15186, true, true,
                                   [](YAML::Node doc) { own_servers(doc, 15186, true); });
  std::vector<runner::Child> servers;  // none at host:port: no drive is on it
  for (int k = 1; k <= 5; ++k) {
    std::vector<std::string> more = {"--no-read-write-multiple", "--connection", std::to_string(k)};
    if (k == 1) more.insert(more.end(), {"--reply-delay-us", "20000"});
    servers.push_back(start_drive_sim(dir, file, "realtime", "drives" + std::to_string(k), more));
  }
  const auto p = gateway_params_of(file);
  {
    gateway::modbus::ModbusDriveBackend b(p);
    b.write(test_setpoints(p));
    for (int i = 0; i < 10; ++i) {
      b.cycle(p.period_s);
      ASSERT_EQ(b.read().fault, "gimbal drive 1 (unit 1): function 23 refused: set gateway.modbus.read_write_multiple: false")
          << "cycle " << i;
      EXPECT_TRUE(b.read().error);
    }
  }
  for (std::size_t k = 0; k < servers.size(); ++k) stop_drive_sim(dir, servers[k], "drives" + std::to_string(k + 1));
}

}  // namespace
}  // namespace hil::test
