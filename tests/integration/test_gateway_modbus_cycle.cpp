// The modbus backend's realtime cycle, in this process, against hil-drive-sim on its own
// clock on 127.0.0.1 (no DDS): the requests one cycle takes with the CiA 402 objects at
// their index and in the process-data layout of scenarios/p2_example1_modbus.yaml, with
// functions 3/16 and with function 23 (gateway.modbus.read_write_multiple); that what the
// drives report is what is read, every setpoint accepted; and drives without function 23
// a fault that names the key, with nothing but the enable's zeros written. Counts, never
// timings. Ports 15152-15153.
#include "test_modbus_cycle.hpp"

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
    ::kill(drives.pid, SIGTERM);
    const auto ds = wait(dir, drives, "drives", 10);
    EXPECT_EQ(ds.code, 0) << ds.err;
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
    gateway::DriveSetpoints sp;
    sp.gimbal_rate = Eigen::VectorXd::Constant(p.count, 0.2);
    sp.stepper_rate = 0.2;
    b.write(sp);
    b.cycle(p.period_s);
    EXPECT_TRUE(b.read().error);
    EXPECT_NE(b.read().fault_bits & kFaultBackend, 0u);
    EXPECT_EQ(b.read().fault,
              "gimbal drive 1 (unit 1): writing target_velocity at 0x60FF and reading 6 registers at 0x5100 (function "
              "23): Illegal function: the drive does not take function 23 (gateway.modbus.read_write_multiple: false)");
  }
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  EXPECT_EQ(ds.code, 0) << ds.err;
  std::size_t zeros = 0;
  for (const auto& w : drive_log(dir / "drives.csv"))
    if (w.object == "target_velocity") {
      EXPECT_EQ(w.value, 0) << "unit " << w.unit << ": a setpoint through a refused request";
      ++zeros;
    }
  EXPECT_GE(zeros, 5u);  // enable's zero target, and the parking's
}

}  // namespace
}  // namespace hil::test
