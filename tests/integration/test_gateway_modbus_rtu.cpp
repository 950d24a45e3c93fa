// The gateway's modbus backend over Modbus RTU, without hardware: socat makes a virtual
// serial line (two ptys), hil-drive-sim serves RTU on one end, the gateway is the RTU
// master on the other: the lockstep P1 run through three processes, and function 23 in
// realtime with the backend in this process. A DDS domain from the tests' allocator, port
// 15132 (only to check nothing listens there).
#include "test_modbus_cycle.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/modbus/params.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>

namespace hil::test {
namespace {

constexpr double kMicrostepDeg = 1.8 / 256.0;

std::string find_socat() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(ss, d, ':');)
    if (!d.empty() && ::access((d + "/socat").c_str(), X_OK) == 0) return d + "/socat";
  return "";
}

bool tcp_port_open(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool open = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return open;
}

// A virtual serial line: a socat pty pair in `dir`, gateway.tty for the master, drives.tty
// for the emulator. Skips the test when socat is missing.
struct PtyLine {
  runner::Child socat;
  std::string master_end, drive_end;
  bool ok = false;
};

PtyLine open_line(const TempDir& dir) {
  PtyLine l;
  const std::string socat = find_socat();
  if (socat.empty()) return l;
  l.master_end = dir / "gateway.tty";
  l.drive_end = dir / "drives.tty";
  l.socat = start(dir, {socat, "-d", "-d", "pty,raw,echo=0,link=" + l.master_end, "pty,raw,echo=0,link=" + l.drive_end}, "socat");
  for (int i = 0; i < 500 && !(std::filesystem::exists(l.master_end) && std::filesystem::exists(l.drive_end)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  l.ok = std::filesystem::exists(l.master_end) && std::filesystem::exists(l.drive_end);
  EXPECT_TRUE(l.ok) << read_file(dir / "socat.err");
  return l;
}

void close_line(const TempDir& dir, PtyLine& l) {
  if (!runner::poll(l.socat)) ::kill(l.socat.pid, SIGTERM);
  wait(dir, l.socat, "socat", 10);
}

// hil-drive-sim on its end of the line; false when it did not come up.
bool serve_line(const TempDir& dir, const std::string& file, const PtyLine& l, runner::Child& drives,
                std::vector<std::string> more = {}) {
  std::vector<std::string> argv = {bin("hil-drive-sim"), "--config", file, "--rtu", l.drive_end, "--log", dir / "drives.csv"};
  argv.insert(argv.end(), more.begin(), more.end());
  drives = start(dir, argv, "drives");
  const std::string banner = "drives on modbus rtu " + l.drive_end + " 115200 8E1";
  for (int i = 0; i < 500 && read_file(dir / "drives.err").find(banner) == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_NE(read_file(dir / "drives.err").find(banner), std::string::npos) << read_file(dir / "drives.err");
  return read_file(dir / "drives.err").find(banner) != std::string::npos;
}

// The P1 GCMG case shortened to 2.5 s (200 steps of hold, then the start of the 90 deg
// roll at 2 s), lockstep, three processes, gateway on Modbus RTU drives at 115200 baud
// 8E1 (nominal on a pty): the sim backend's result within the stepper's microstep.
TEST(GatewayModbusRtu, P1OverModbusRtuOnAPtyPairReproducesTheSimBackend) {
  if (find_socat().empty()) GTEST_SKIP() << "socat is not installed (scripts/install-deps.sh installs it): no virtual serial line";
  TempDir dir;
  PtyLine line = open_line(dir);
  ASSERT_TRUE(line.ok);
  const std::string master_end = line.master_end;

  const auto file = modbus_scenario(dir, "rtu.yaml", 15132,
                                    {{"duration_s: 20.0", "duration_s: 2.5"},
                                     // Lockstep does not depend on time: a response timeout a loaded
                                     // host (ctest -j, a build) cannot hit, so no request is lost.
                                     {"timeout_s: 0.05", "timeout_s: 2.0"},
                                     {"    transport: tcp\n", "    transport: rtu\n    device: " + master_end +
                                                                  "\n    baud: 115200\n    parity: E\n    data_bits: 8\n    stop_bits: 1\n"}});
  const auto p = gateway_params_of(file);
  ASSERT_EQ(hil::gateway::modbus_params(p).transport, "rtu");

  // The emulator's line settings come from the file; it serves its own end of the line.
  runner::Child drives;
  ASSERT_TRUE(serve_line(dir, file, line, drives));
  // In RTU mode the emulator has no TCP listener: whatever reaches it came over the line.
  EXPECT_FALSE(tcp_port_open(15132));

  const auto t0 = std::chrono::steady_clock::now();
  TestDomain domain;
  const auto mb = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rtu"}, 60, "rtu");
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  close_line(dir, line);
  ASSERT_EQ(mb.code, 0) << mb.err << "\n" << ds.err;
  EXPECT_EQ(ds.code, 0) << ds.err;
  std::cout << "[ rtu run  ] 250 lockstep steps over the pty line in " << run_s << " s\n";

  const auto sim = run(dir, {bin("hil"), "run", source("scenarios/gcmg_roll90.yaml"), "--in-process", "--out", dir / "sim"}, 60, "sim");
  ASSERT_EQ(sim.code, 0) << sim.err;
  auto a = csv_columns(dir / "rtu/timeseries.csv"), b = csv_columns(dir / "sim/timeseries.csv");
  ASSERT_EQ(a["step"].size(), 251u);
  ASSERT_GE(b["step"].size(), 251u);
  auto max_diff = [&](const std::string& col) {
    double m = 0.0;
    for (std::size_t k = 0; k < a[col].size(); ++k) m = std::max(m, std::abs(a[col][k] - b[col][k]));
    return m;
  };
  for (std::size_t k = 0; k < a["step"].size(); ++k) ASSERT_EQ(a["step"][k], b["step"][k]) << k;
  // Over this span the run does move: the null motion turns the stepper and gimbals.
  EXPECT_GT(std::abs(b["theta_z_deg"].at(250) - b["theta_z_deg"].at(0)), 10 * kMicrostepDeg);
  EXPECT_LE(max_diff("theta_z_deg"), kMicrostepDeg * (1 + 1e-9));
  for (const char* c : {"roll_deg", "pitch_deg", "yaw_deg", "gimbal_1_deg", "gimbal_2_deg", "gimbal_3_deg", "gimbal_4_deg"})
    EXPECT_LT(max_diff(c), kMicrostepDeg) << c;

  // What reached the drives over RTU: one cycle write per step, every write accepted,
  // every gimbal velocity within the drive limit, to all five units of the line.
  const auto log = drive_log(dir / "drives.csv");
  std::size_t cycles = 0, velocities = 0, stepper = 0;
  for (const auto& w : log) {
    EXPECT_TRUE(w.accepted) << w.object << " " << w.value << " at cycle " << w.cycle;
    if (w.object == "cycle") ++cycles;
    if (w.object == "target_velocity" && w.unit == 5) ++stepper;
    if (w.object == "target_velocity" && w.unit >= 1 && w.unit <= 4) {
      ++velocities;
      const gateway::DriveMap m(p.drive(w.unit - 1).map);
      EXPECT_LE(std::abs(m.command_register_to_velocity(w.value)), p.drive(w.unit - 1).rate_max + 1e-6);
    }
  }
  EXPECT_EQ(cycles, 251u);  // steps 0..250: the final state is answered too
  EXPECT_GE(velocities, 4u * 251u);
  EXPECT_GE(stepper, 251u);
}

// Function 23 over RTU, in realtime: the emulator on its own clock, the modbus backend in
// this process on the process-data layout; one request per drive and cycle, what the
// drives do is read back (the stepper and gimbals move as commanded), every setpoint taken.
TEST(GatewayModbusRtu, Function23OnTheProcessDataLayoutIsOneRequestPerDrive) {
  if (find_socat().empty()) GTEST_SKIP() << "socat is not installed (scripts/install-deps.sh installs it): no virtual serial line";
  TempDir dir;
  PtyLine line = open_line(dir);
  ASSERT_TRUE(line.ok);
  const auto file = modbus_variant(dir, "rtu.yaml", "scenarios/gcmg_roll90_modbus.yaml", 15132, true, true, [&](YAML::Node doc) {
    YAML::Node m = doc["gateway"]["modbus"];
    m["transport"] = "rtu";
    m["device"] = line.master_end;
    m["baud"] = 115200;
    m["parity"] = "E";
  });
  runner::Child drives;
  ASSERT_TRUE(serve_line(dir, file, line, drives, {"--clock", "realtime"}));
  EXPECT_EQ(cycle_and_check_feedback(gateway_params_of(file)), 5.0);
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  close_line(dir, line);
  EXPECT_EQ(ds.code, 0) << ds.err;
  EXPECT_GE(accepted_setpoints(dir / "drives.csv"), 5u * 21u);
}

}  // namespace
}  // namespace hil::test
