// Helpers of the gateway's multi-process tests: hil-drive-sim on a test port of
// 127.0.0.1, its write log, scenario copies, and the test playing the controller.
#pragma once

#include "bus_probe.hpp"
#include "harness.hpp"

#include "hil/config/config.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/health.hpp"
#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"
#include "hil/gateway/backends.hpp"

#include <functional>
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

/// `base` in realtime on `port`, written to dir/NAME: in the process-data layout of
/// scenarios/p2_example1_modbus.yaml (the feedback objects adjacent from 0x5100) or with the
/// objects at their index (the defaults), with or without function 23, response timeout 2 s
/// and drive watchdog 5 s; `edit` changes more.
inline std::string modbus_variant(const TempDir& dir, const std::string& name, const std::string& base, int port,
                                  bool process_data, bool fc23, const std::function<void(YAML::Node)>& edit = {}) {
  YAML::Node doc = YAML::LoadFile(source(base));
  doc["run"]["clock"] = "realtime";
  YAML::Node m = doc["gateway"]["modbus"];
  m["port"] = port;
  m["read_write_multiple"] = fc23;
  // Neither a response timeout nor the drives' watchdog that a loaded host could hit: these
  // variants count requests and read motion, they do not time anything.
  m["timeout_s"] = 2.0;
  m["drive_watchdog_s"] = 5.0;
  if (process_data)
    m["layout"] = YAML::Clone(YAML::LoadFile(source("scenarios/p2_example1_modbus.yaml"))["gateway"]["modbus"]["layout"]);
  else
    m.remove("layout");
  if (edit) edit(doc);
  const std::string file = dir / name;
  std::ofstream(file) << doc << "\n";
  return file;
}

/// The gateway's parameters of a scenario file, as hil-gateway loads them.
inline gateway::GatewayParams gateway_params_of(const std::string& file) {
  const auto doc = config::Document::load(file);
  return gateway::loadGatewayParams(doc.root(), loadRunConfig(doc.root()));
}

/// P2's five drives (units 1-5) each on a Modbus TCP server of its own, 127.0.0.1:port+unit
/// (gateway.modbus.connections), polled at once in realtime or in turn (parallel_connections).
inline YAML::Node own_servers(YAML::Node doc, int port, bool parallel) {
  YAML::Node m = doc["gateway"]["modbus"];
  m["parallel_connections"] = parallel;
  for (int unit = 1; unit <= 5; ++unit) {
    YAML::Node c;
    c["host"] = "127.0.0.1";
    c["port"] = port + unit;
    c["units"].push_back(unit);
    m["connections"].push_back(c);
  }
  return doc;
}

/// hil-drive-sim started on `file` with its write log at dir/TAG.csv (stderr dir/TAG.err)
/// and `more` arguments; returns once it listens.
inline runner::Child start_drive_sim(const TempDir& dir, const std::string& file, const std::string& clock = "",
                                     const std::string& tag = "drives", const std::vector<std::string>& more = {}) {
  std::vector<std::string> argv = {bin("hil-drive-sim"), "--config", file, "--log", dir / (tag + ".csv")};
  if (!clock.empty()) argv.insert(argv.end(), {"--clock", clock});
  argv.insert(argv.end(), more.begin(), more.end());
  auto c = start(dir, argv, tag);
  for (int i = 0; i < 500; ++i) {
    if (read_file(dir / (tag + ".err")).find("drives on 127.0.0.1") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(read_file(dir / (tag + ".err")).find("drives on 127.0.0.1"), std::string::npos) << read_file(dir / (tag + ".err"));
  return c;
}

/// hil-drive-sim `c` (started as TAG) asked to stop: it must exit 0 (its stderr in the failure).
inline void stop_drive_sim(const TempDir& dir, runner::Child& c, const std::string& tag = "drives") {
  ::kill(c.pid, SIGTERM);
  const auto r = wait(dir, c, tag, 10);
  EXPECT_EQ(r.code, 0) << tag << ": " << r.err;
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

/// A CSV file (timeseries.csv) by column name, as numbers (an empty cell: 0).
inline std::map<std::string, std::vector<double>> csv_columns(const std::string& path) {
  std::map<std::string, std::vector<double>> out;
  for (const auto& [name, cells] : csv_text_columns(path))
    for (const auto& cell : cells) out[name].push_back(cell.empty() ? 0.0 : std::stod(cell));
  return out;
}

/// The test as the controller of a lockstep run: reads plant states and writes commands
/// (as "controller"), reads the gateway's states (as "recorder") and pulls the
/// emergency stop (as "operator"). The processes must be started with `--peers` kPeers
/// so they wait for the recorder's reader too.
// A heartbeat whose message holds `text` (for wait_for_heartbeat).
inline auto message_holds(std::string text) {
  return [text](const hil::Heartbeat& h) { return h.message().to_string().find(text) != std::string::npos; };
}

struct FakeController {
  static constexpr const char* kPeers = "plant,controller,gateway,recorder";

  explicit FakeController(int domain)
      : part(config(domain), {"controller", dds::Role::kController}),
        rec(config(domain), {"recorder", dds::Role::kRecorder}),
        ops(config(domain), {"operator", dds::Role::kOperator}),
        rogue(config(domain), {"controller-rogue", dds::Role::kController}) {
    states = part.reader<hil::PlantState>(dds::Qos::kStream);
    commands = part.writer<hil::ActuatorCommand>(dds::Qos::kStream);
    actuators = rec.reader<hil::ActuatorState>(dds::Qos::kStream);
    // A recorder in the handshake reads every stream its role reads.
    recorded_states = rec.reader<hil::PlantState>(dds::Qos::kStream);
    recorded_commands = rec.reader<hil::ActuatorCommand>(dds::Qos::kStream);
    estop = ops.writer<hil::EmergencyStop>(dds::Qos::kCommand);
    rogue_commands = rogue.writer<hil::ActuatorCommand>(dds::Qos::kStream);
    RunConfig run;
    run.start_timeout_s = 20.0;
    const std::vector<std::string> peers = {"plant", "controller", "gateway", "recorder"};
    ctl_svc = std::make_unique<dds::Service>(part, run, peers);
    rec_svc = std::make_unique<dds::Service>(rec, run, peers);
    peers_table = &ctl_svc->peer_table();
  }
  static dds::DdsConfig config(int domain) {
    dds::DdsConfig c;
    c.domain_id = domain;
    c.partition = "bench0";
    return c;
  }
  /// The start handshake of both test participants: their endpoints matched with
  /// hil-plant and hil-gateway (by identity); the plant then starts step 0.
  /// The rogue (a controller that is not the run's) is matched with the plant, the
  /// gateway and the recorder too, so what it sends arrives.
  bool ready() {
    if (ctl_svc->handshake(false) != 0 || rec_svc->handshake(false) != 0) return false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (rogue_commands->matched() < 3)
      if (std::chrono::steady_clock::now() > deadline) return false;
      else std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return true;
  }
  void send(const ActuatorCommandData& c, const std::string& source = "controller") {
    commands->write(convert::to_idl(c, source));
  }
  /// A command from another participant that claims to be the controller in its header.
  void send_rogue(const ActuatorCommandData& c) { rogue_commands->write(convert::to_idl(c, "controller")); }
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

  dds::Participant part, rec, ops, rogue;
  std::unique_ptr<dds::Reader<hil::PlantState>> states;
  std::unique_ptr<dds::Writer<hil::ActuatorCommand>> commands;
  std::unique_ptr<dds::Reader<hil::ActuatorState>> actuators;
  std::unique_ptr<dds::Reader<hil::PlantState>> recorded_states;
  std::unique_ptr<dds::Reader<hil::ActuatorCommand>> recorded_commands;
  std::unique_ptr<dds::Writer<hil::EmergencyStop>> estop;
  std::unique_ptr<dds::Writer<hil::ActuatorCommand>> rogue_commands;
  std::unique_ptr<dds::Service> ctl_svc, rec_svc;
  dds::PeerTable* peers_table = nullptr;
};

}  // namespace hil::test
