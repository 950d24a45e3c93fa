#include "hil/gateway/modbus/params.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/modbus/modbus_backend.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace hil::gateway::modbus {

namespace {

using detail::kDeg;

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

inline constexpr config::Named<cia402::AbortConnection> kAbortTable[] = {
    {cia402::AbortConnection::kFault, "fault"},
    {cia402::AbortConnection::kDisableVoltage, "disable_voltage"},
    {cia402::AbortConnection::kQuickStop, "quick_stop"}};
constexpr config::Names<cia402::AbortConnection> kAbortConnections{kAbortTable};
inline constexpr config::Named<WordOrder> kWordOrderTable[] = {{WordOrder::kHighFirst, "high_first"},
                                                               {WordOrder::kLowFirst, "low_first"}};
constexpr config::Names<WordOrder> kWordOrders{kWordOrderTable};

// A register address: decimal or 0x hex (CiA 402 objects are written in hex), -1 = none.
void address(config::Visitor& v, const char* key, int& a, const char* meaning) {
  v.integer(key, a, {-1, 0xFFFF}, meaning, config::Opt::hex_or_decimal());
}

void visit(config::Visitor& v, GatewayParams& p) {
  ModbusParams& m = modbus_params(p);
  v.choice("transport", m.transport, {"tcp", "rtu"}, "tcp: Modbus TCP to host:port; rtu: a serial line");
  v.text("host", m.host, "TCP: address of the drives' Modbus server (a lab sets its bench's)");
  v.integer("port", m.port, {1, 65535}, "TCP port");
  v.list<ModbusConnection>("connections", m.connections, config::Size::between(1, 16).or_empty(),
                           "TCP: drives on Modbus servers of their own (one IP address per drive); the others are at "
                           "host:port",
                           [&](ModbusConnection& c) {
                             v.text("host", c.host, "address of these drives' Modbus TCP server");
                             v.integer("port", c.port, {1, 65535}, "TCP port");
                             v.vector("units", c.units, config::Size::between(1, 247).or_empty(), {1, 247}, "-",
                                      "unit ids of the drives it serves");
                           });
  v.text("device", m.device, "RTU: serial device");
  v.integer("baud", m.baud, {300, 4e6}, "RTU: baud rate");
  v.choice("parity", m.parity, {"N", "E", "O"}, "RTU: parity");
  v.integer("data_bits", m.data_bits, {5, 8}, "RTU: data bits");
  v.integer("stop_bits", m.stop_bits, {1, 2}, "RTU: stop bits");
  v.number("timeout_s", m.timeout_s, {1e-4, 60.0}, "s", "response timeout of one request; a timeout is a fault, never silent");
  v.number("retry_interval_s", m.retry_interval_s, {0.0, 60.0}, "s",
           "after a bus failure (no connection, a timeout) the bus is left alone this long, SAFE with its reason, "
           "before the next try");
  v.boolean("read_write_multiple", m.read_write_multiple,
            "realtime: each drive's setpoint and feedback in one request (function 23, read/write multiple "
            "registers), where the drives take it");
  v.boolean("parallel_connections", m.parallel_connections,
            "realtime: the connections exchange at once, one thread each (a cycle costs the slowest server's "
            "requests, not their sum); false: in turn");
  v.integer("sync_unit_id", m.sync_unit_id, {1, 247},
            "lockstep: unit id of the emulator's cycle registers (hil-drive-sim)");
  address(v, "sync_address", m.sync_address,
          "lockstep: address of the cycle registers [dt_us hi, lo, cycle hi, lo]; writing them steps every emulated drive");
  v.number("drive_watchdog_s", m.drive_watchdog_s, {0.0, 65.535}, "s",
           "the drives' own communication watchdog, written at enable (layout.comm_timeout, ms): none = 10 gateway "
           "periods; 0 = off; at least two gateway periods");
  v.choice("abort_connection", m.abort_connection, kAbortConnections,
           "the drives' reaction to a silent gateway (0x6007), written with the watchdog");
  v.optional_section("layout", "where the drives keep each CiA 402 object as holding registers", [&] {
    v.choice("word_order", m.layout.word_order, kWordOrders,
             "high_first: the high word of a 32-bit object at the lower address; low_first the other way");
    for (const auto& o : objects(RegisterLayout{})) {
      RegisterObject& r = find(m.layout, o.object);
      const std::string what = std::string(o.name()) + " (CiA 402 " + cia402::to_string(o.object) + ")";
      const std::string where = "first holding register of " + what + "; -1 = the drive has none";
      const std::string words = "registers of " + what + ": 1 (16 bit) or 2 (32 bit)";
      const std::string sign = "whether " + what + " is signed";
      v.optional_section(o.name(), what.c_str(), [&] {
        address(v, "address", r.address, where.c_str());
        v.integer("words", r.words, {1, 2}, words.c_str());
        v.boolean("signed", r.is_signed, sign.c_str());
      });
    }
  });
}

// A rate or a torque goes both ways: its limit is the signed range of the register's width.
RegisterObject signed_of(RegisterObject o) {
  o.is_signed = true;
  return o;
}

// What a drive on a register bus needs of a shared mapping (gateway.gimbal*, gateway.wheels).
void check_map(const DriveMapParams& m, const std::string& key, std::vector<config::Issue>& out) {
  auto bad = [&](const std::string& k, const std::string& e, const std::string& f) {
    out.push_back({"", key + "." + k, e, f});
  };
  // Registers hold integers: the drive needs a resolution and an encoder.
  if (m.command_lsb <= 0.0) bad("command_lsb", "command_lsb > 0 with backend modbus", num(m.command_lsb));
  if (m.feedback_lsb <= 0.0) bad("feedback_lsb", "feedback_lsb > 0 with backend modbus", num(m.feedback_lsb));
  if (m.encoder_counts_per_rev <= 0)
    bad("encoder_counts_per_rev", "encoder_counts_per_rev > 0 with backend modbus", std::to_string(m.encoder_counts_per_rev));
  if (m.unit_id < 1 || m.unit_id > 247) bad("unit_id", "unit_id in [1, 247]", std::to_string(m.unit_id));
}

// Torque mode on a register bus: torques are per mille of the motor's rated torque, so it
// must be known, and the largest accepted torque must fit the target-torque register.
void check_torque(const GimbalDriveParams& g, const std::string& key, const RegisterLayout& l,
                  std::vector<config::Issue>& out) {
  const double rated = g.map.rated_torque;
  if (!(rated > 0.0 && std::isfinite(rated))) {
    out.push_back({"", key + ".rated_torque_Nm",
                   "the motor's rated torque > 0 N m with gimbal.mode torque and backend modbus (CiA 402 0x6076)",
                   num(rated)});
    return;
  }
  // The drive holds its rated torque in whole mN m (0x6076), and the gateway compares it
  // exactly: a value between two mN m, or beyond the register, could never match.
  const double mNm = rated * 1e3;
  const double held = static_cast<double>(l.rated_torque.address >= 0 ? max_value(l.rated_torque)
                                                                      : cia402::max_of(cia402::obj::kMotorRatedTorque.type));
  if (std::abs(mNm - std::round(mNm)) > 1e-6 || std::round(mNm) > held)
    out.push_back({"", key + ".rated_torque_Nm",
                   "a whole number of mN m within the rated_torque register (" + num(held) +
                       " mN m; gateway.modbus.layout.rated_torque.words: 2 holds more)",
                   num(rated) + " N m"});
  const double reg_max = static_cast<double>(max_value(signed_of(l.target_torque)));
  const double need = std::abs(g.torque_max / (rated * 1e-3 * g.map.gear_ratio));
  if (need > reg_max)
    out.push_back({"", key + ".torque_max_Nm",
                   "torque_max within the target-torque register (" + num(reg_max) + " per mille of " + num(rated) +
                       " N m times gear " + num(g.map.gear_ratio) + ")",
                   num(g.torque_max) + " N m (" + num(need) + " per mille)"});
}

// Each unit of a connection is a drive of the gateway, in one connection at most; each
// server is another than host:port and the other connections'.
void check_connections(const GatewayParams& p, const ModbusParams& m, std::vector<config::Issue>& out) {
  if (m.connections.empty()) return;
  if (m.transport != "tcp") {
    out.push_back({"", "gateway.modbus.connections", "no connections with transport rtu (one serial line serves every unit)",
                   std::to_string(m.connections.size()) + " entries"});
    return;
  }
  std::set<int> drives = {p.stepper.unit_id};
  for (int i = 0; i < p.count && i < kMaxCmgs; ++i) {
    drives.insert(p.drive(i).map.unit_id);
    if (p.wheels.commanded) drives.insert(p.wheels.map.unit_id + i);
  }
  std::map<int, std::size_t> seen;
  std::set<std::string> servers = {m.host + ":" + std::to_string(m.port)};
  for (std::size_t i = 0; i < m.connections.size(); ++i) {
    const ModbusConnection& c = m.connections[i];
    const std::string key = "gateway.modbus.connections[" + std::to_string(i) + "]";
    const std::string server = c.host + ":" + std::to_string(c.port);
    if (!servers.insert(server).second)
      out.push_back({"", key + ".port", "a server of its own (not host:port, not another connection's)", server});
    if (c.units.size() == 0) out.push_back({"", key + ".units", "the unit ids of the drives it serves", "none"});
    for (Eigen::Index k = 0; k < c.units.size(); ++k) {
      const double u = c.units(k);
      const int unit = static_cast<int>(std::lround(u));
      if (u != std::round(u) || !drives.count(unit)) {
        std::string all;
        for (int d : drives) all += (all.empty() ? "" : ", ") + std::to_string(d);
        out.push_back({"", key + ".units", "unit ids of this gateway's drives (" + all + ")", num(u)});
      } else if (const auto [at, fresh] = seen.emplace(unit, i); !fresh) {
        out.push_back({"", key + ".units", "each unit in one connection",
                       "unit " + std::to_string(unit) + " also in connections[" + std::to_string(at->second) + "]"});
      }
    }
  }
}

void check(const GatewayParams& p, std::vector<config::Issue>& out) {
  auto bad = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back({"", key, expected, found});
  };
  const ModbusParams& m = modbus_params(p);
  const bool per_drive = !p.gimbal_drives.empty();
  if (p.count >= 1 && p.count <= kMaxCmgs && (!per_drive || static_cast<int>(p.gimbal_drives.size()) == p.count))
    for (int i = 0; i < (per_drive ? p.count : 1); ++i) {
      const GimbalDriveParams g = p.drive(i);
      const std::string key = per_drive ? "gateway.gimbal_drives[" + std::to_string(i) + "]" : "gateway.gimbal";
      check_map(g.map, key, out);
      if (p.gimbal_mode == GimbalMode::kTorque) check_torque(g, key, m.layout, out);
      // Over the full rate the velocity register must hold the command (INT32 or INT16).
      const DriveMapParams& dm = g.map;
      if (dm.command_lsb > 0.0 && !(dm.encoder_counts_per_rev <= 0 && dm.command_unit == VelocityUnit::kCountsS)) {
        const double reg_max = static_cast<double>(max_value(signed_of(m.layout.target_velocity)));
        const double need = g.rate_max * dm.gear_ratio /
                            (dm.command_lsb * std::max(1e-300, rad_s_per_unit(dm.command_unit, dm.encoder_counts_per_rev)));
        if (need > reg_max)
          bad(key + ".command_lsb", "rate_max within the target-velocity register (" + num(reg_max) + " LSB)",
              num(need) + " LSB at " + num(g.rate_max / kDeg) + " deg/s");
      }
    }
  if (p.wheels.commanded) check_map(p.wheels.map, "gateway.wheels", out);
  const StepperParams& s = p.stepper;
  if (!(s.command_lsb > 0.0 && std::isfinite(s.command_lsb)))
    bad("gateway.stepper.command_lsb", "command_lsb > 0 pulses/s with backend modbus", num(s.command_lsb));
  if (s.unit_id < 1 || s.unit_id > 247) bad("gateway.stepper.unit_id", "unit_id in [1, 247]", std::to_string(s.unit_id));
  // Torque mode: the gimbal drives need both torque objects (the stepper and wheels stay
  // in velocity mode and need the velocity objects check_layout asks for).
  if (p.gimbal_mode == GimbalMode::kTorque)
    for (const cia402::Object& o : {cia402::obj::kTargetTorque, cia402::obj::kTorqueActual})
      if (find(m.layout, o).address < 0)
        bad(std::string("gateway.modbus.layout.") + o.name + ".address",
            std::string("an address for ") + o.name + " (CiA 402 " + cia402::to_string(o) + ") with gimbal.mode torque",
            "-1 (none)");
  for (const auto& e : check_layout(m.layout)) bad("gateway.modbus.layout", "a consistent register layout", e);
  check_connections(p, m, out);
  // The drive watchdog must outlast the gap between two writes to a drive (one gateway
  // period, and a lockstep cycle), or it stops healthy drives; it is written in whole ms.
  const double wd = drive_watchdog(m, p);
  if (std::isfinite(p.period_s) && p.period_s > 0.0) {
    if (!std::isfinite(wd) || wd < 0.0 || (wd > 0.0 && wd < 2.0 * p.period_s) || wd > 65.535)
      bad("gateway.modbus.drive_watchdog_s",
          "0 (off) or a drive watchdog in [" + num(2.0 * p.period_s) + ", 65.535] s (at least two gateway periods)",
          num(wd) + " s");
    else if (wd > 0.0 && m.layout.comm_timeout.address < 0)
      bad("gateway.modbus.layout.comm_timeout", "an address for the drive watchdog of " + num(wd) +
                                                    " s (or gateway.modbus.drive_watchdog_s: 0)",
          "none");
  }
}

}  // namespace

int connection_of(const ModbusParams& m, int unit) {
  for (std::size_t i = 0; i < m.connections.size(); ++i)
    for (Eigen::Index k = 0; k < m.connections[i].units.size(); ++k)
      if (std::lround(m.connections[i].units(k)) == unit) return static_cast<int>(i);
  return -1;
}

ModbusParams connection_params(const ModbusParams& m, int i) {
  ModbusParams c = m;
  if (i >= 0) {
    c.host = m.connections[static_cast<std::size_t>(i)].host;
    c.port = m.connections[static_cast<std::size_t>(i)].port;
  }
  c.connections.clear();
  return c;
}

double drive_watchdog(const ModbusParams& m, const GatewayParams& p) {
  return m.drive_watchdog_s ? *m.drive_watchdog_s : 10.0 * p.period_s;
}

BackendInfo backend() {
  return {kName, "the Modbus field bus to CiA 402 drives (or hil-drive-sim) and their register layout", visit, check,
          make};
}

}  // namespace hil::gateway::modbus
