// Helpers of the gateway's multi-process tests: hil-drive-sim on a test port of
// 127.0.0.1, its write log, scenario copies, and the test playing the controller.
#pragma once

#include "harness.hpp"

#include "hil/convert/convert.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/dds/topics.hpp"

#include <map>

namespace hil::test {

/// The modbus P1 scenario (or `base`) on `port`, with text replacements applied.
inline std::string modbus_scenario(const TempDir& dir, const std::string& name, int port,
                                   std::vector<std::pair<std::string, std::string>> edits = {},
                                   const std::string& base = "scenarios/gcmg_roll90_modbus.yaml") {
  std::string text = read_file(source(base));
  edits.insert(edits.begin(), {"port: 1502", "port: " + std::to_string(port)});
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "scenario has no '" << from << "'";
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string file = dir / name;
  std::ofstream(file) << text;
  return file;
}

/// hil-drive-sim started on `file` with its write log at dir/TAG.csv (stderr dir/TAG.err);
/// returns once it listens.
inline runner::Child start_drive_sim(const TempDir& dir, const std::string& file, const std::string& clock = "",
                                     const std::string& tag = "drives") {
  std::vector<std::string> argv = {bin("hil-drive-sim"), "--config", file, "--log", dir / (tag + ".csv")};
  if (!clock.empty()) argv.insert(argv.end(), {"--clock", clock});
  auto c = start(dir, argv, tag);
  for (int i = 0; i < 500; ++i) {
    if (read_file(dir / (tag + ".err")).find("drives on 127.0.0.1") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(read_file(dir / (tag + ".err")).find("drives on 127.0.0.1"), std::string::npos) << read_file(dir / (tag + ".err"));
  return c;
}

/// One line of hil-drive-sim's write log.
struct DriveWrite {
  long cycle;
  int unit;
  std::string object;
  long long value;
  bool accepted;
};

inline std::vector<DriveWrite> drive_log(const std::string& path) {
  std::vector<DriveWrite> out;
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f[5];
    for (auto& x : f) std::getline(ss, x, ',');
    out.push_back({std::stol(f[0]), std::stoi(f[1]), f[2], std::stoll(f[3]), f[4] == "1"});
  }
  return out;
}

/// A CSV file (timeseries.csv) by column name.
inline std::map<std::string, std::vector<double>> csv_columns(const std::string& path) {
  std::map<std::string, std::vector<double>> out;
  std::istringstream in(read_file(path));
  std::string line, cell;
  std::vector<std::string> names;
  std::getline(in, line);
  for (std::stringstream ss(line); std::getline(ss, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    for (std::size_t i = 0; i < names.size() && std::getline(ss, cell, ','); ++i)
      out[names[i]].push_back(cell.empty() ? 0.0 : std::stod(cell));
  }
  return out;
}

/// The test as the controller of a lockstep run: reads plant states, writes commands,
/// reads the gateway's states and heartbeats.
struct FakeController {
  explicit FakeController(int domain) : part(config(domain), "controller") {
    states = part.reader<hil::PlantState>(dds::Qos::kStream);
    commands = part.writer<hil::ActuatorCommand>(dds::Qos::kStream);
    actuators = part.reader<hil::ActuatorState>(dds::Qos::kStream);
    estop = part.writer<hil::EmergencyStop>(dds::Qos::kCommand);
    health = std::make_unique<dds::Health>(part, "controller");
    peers = std::make_unique<dds::PeerTable>(part);
  }
  static dds::DdsConfig config(int domain) {
    dds::DdsConfig c;
    c.domain_id = domain;
    c.partition = "bench0";
    return c;
  }
  /// Waits for hil-plant and hil-gateway, then announces itself ready.
  bool ready() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!(states->matched() >= 1 && commands->matched() >= 2 && actuators->matched() >= 1)) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // writer-side matching of our readers
    health->set_matched(true);
    health->set_state(dds::ProcessState::kReady);
    return true;
  }
  void send(const ActuatorCommandData& c, const std::string& source = "controller") {
    commands->write(convert::to_idl(c, source));
  }
  void stop(bool engaged, const std::string& reason) {
    hil::EmergencyStop e;
    e.header(convert::header(0, 0.0, "operator"));
    e.engaged(engaged);
    e.reason(reason);
    estop->write(e);
  }
  /// Every actuator state received so far, by step (the last one of a step wins).
  std::map<std::uint64_t, ActuatorStateData> drain(std::chrono::milliseconds wait = std::chrono::milliseconds(200)) {
    std::map<std::uint64_t, ActuatorStateData> got;
    hil::ActuatorState m;
    while (actuators->take(m, wait)) {
      ActuatorStateData a;
      if (convert::from_idl(m, a)) got[a.step] = a;
    }
    return got;
  }

  dds::Participant part;
  std::unique_ptr<dds::Reader<hil::PlantState>> states;
  std::unique_ptr<dds::Writer<hil::ActuatorCommand>> commands;
  std::unique_ptr<dds::Reader<hil::ActuatorState>> actuators;
  std::unique_ptr<dds::Writer<hil::EmergencyStop>> estop;
  std::unique_ptr<dds::Health> health;
  std::unique_ptr<dds::PeerTable> peers;
};

}  // namespace hil::test
