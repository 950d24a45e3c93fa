// The gateway's modbus backend over Modbus RTU, without hardware: socat makes a virtual
// serial line (two ptys), hil-drive-sim serves RTU on one end, the gateway is the RTU
// master on the other. A DDS domain from the tests' allocator, port 15132 (only to check
// nothing listens there).
#include "test_gateway_helpers.hpp"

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

// The P1 GCMG case shortened to 2.5 s (200 steps of hold, then the start of the 90 deg
// roll at 2 s), lockstep, three processes, gateway on Modbus RTU drives at 115200 baud
// 8E1 (nominal on a pty): the sim backend's result within the stepper's microstep.
TEST(GatewayModbusRtu, P1OverModbusRtuOnAPtyPairReproducesTheSimBackend) {
  const std::string socat = find_socat();
  if (socat.empty()) GTEST_SKIP() << "socat is not installed (scripts/install-deps.sh installs it): no virtual serial line";
  TempDir dir;
  const std::string master_end = dir / "gateway.tty", drive_end = dir / "drives.tty";
  auto line = start(dir, {socat, "-d", "-d", "pty,raw,echo=0,link=" + master_end, "pty,raw,echo=0,link=" + drive_end}, "socat");
  for (int i = 0; i < 500 && !(std::filesystem::exists(master_end) && std::filesystem::exists(drive_end)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(std::filesystem::exists(master_end) && std::filesystem::exists(drive_end)) << read_file(dir / "socat.err");

  const auto file = modbus_scenario(dir, "rtu.yaml", 15132,
                                    {{"duration_s: 20.0", "duration_s: 2.5"},
                                     // Lockstep does not depend on time: a response timeout a loaded
                                     // host (ctest -j, a build) cannot hit, so no request is lost.
                                     {"timeout_s: 0.05", "timeout_s: 2.0"},
                                     {"    transport: tcp\n", "    transport: rtu\n    device: " + master_end +
                                                                  "\n    baud: 115200\n    parity: E\n    data_bits: 8\n    stop_bits: 1\n"}});
  const auto p = [&] {
    const auto doc = config::Document::load(file);
    return gateway::loadGatewayParams(doc.root(), loadRunConfig(doc.root()));
  }();
  ASSERT_EQ(hil::gateway::modbus_params(p).transport, "rtu");

  // The emulator's line settings come from the file; it serves its own end of the line.
  auto drives = start(dir, {bin("hil-drive-sim"), "--config", file, "--rtu", drive_end, "--log", dir / "drives.csv"}, "drives");
  const std::string banner = "drives on modbus rtu " + drive_end + " 115200 8E1";
  for (int i = 0; i < 500 && read_file(dir / "drives.err").find(banner) == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_NE(read_file(dir / "drives.err").find(banner), std::string::npos) << read_file(dir / "drives.err");
  // In RTU mode the emulator has no TCP listener: whatever reaches it came over the line.
  EXPECT_FALSE(tcp_port_open(15132));

  const auto t0 = std::chrono::steady_clock::now();
  TestDomain domain;
  const auto mb = run(dir, {bin("hil"), "run", file, "--domain", domain.str(), "--out", dir / "rtu"}, 60, "rtu");
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::kill(drives.pid, SIGTERM);
  const auto ds = wait(dir, drives, "drives", 10);
  if (!runner::poll(line)) ::kill(line.pid, SIGTERM);
  wait(dir, line, "socat", 10);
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

}  // namespace
}  // namespace hil::test
