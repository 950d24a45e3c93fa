#include "hil/gateway/modbus/params.hpp"

#include "hil/config/config.hpp"
#include "hil/gateway/modbus/modbus_backend.hpp"

#include <cmath>
#include <sstream>

namespace hil::gateway::modbus {

namespace {

using config::Node;
using config::Range;
using detail::kDeg;

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// An address as decimal or 0x hex (CiA 402 objects are written in hex).
int read_address(const Node& n, const std::string& key, int def) {
  if (!n.has(key)) return def;
  const std::string s = n.text(key, "");
  try {
    std::size_t used = 0;
    const long v = std::stol(s, &used, 0);
    if (used == s.size() && v >= -1 && v <= 0xFFFF) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  n.fail(key, "a register address in [0, 65535] (decimal or 0x hex), or -1 for none", "'" + s + "'");
  return def;
}

RegisterObject read_object(const Node& layout, const std::string& key, const RegisterObject& d) {
  const Node o = layout.optional_child(key);
  RegisterObject r = d;
  r.address = read_address(o, "address", d.address);
  r.words = static_cast<int>(o.integer("words", d.words, Range{1, 2}));
  r.is_signed = o.boolean("signed", d.is_signed);
  return r;
}

void load(const Node& gw, GatewayParams& p) {
  const ModbusParams md;
  ModbusParams& mp = modbus_params(p);
  const auto m = gw.optional_child("modbus");
  mp.transport = m.choice("transport", md.transport, {"tcp", "rtu"});
  mp.host = m.text("host", md.host);
  mp.port = static_cast<int>(m.integer("port", md.port, Range{1, 65535}));
  mp.device = m.text("device", md.device);
  mp.baud = static_cast<int>(m.integer("baud", md.baud, Range{300, 4e6}));
  mp.parity = m.choice("parity", md.parity, {"N", "E", "O"});
  mp.data_bits = static_cast<int>(m.integer("data_bits", md.data_bits, Range{5, 8}));
  mp.stop_bits = static_cast<int>(m.integer("stop_bits", md.stop_bits, Range{1, 2}));
  mp.timeout_s = m.number("timeout_s", md.timeout_s, Range{1e-4, 60.0}, "s");
  mp.sync_unit_id = static_cast<int>(m.integer("sync_unit_id", md.sync_unit_id, Range{1, 247}));
  mp.sync_address = read_address(m, "sync_address", md.sync_address);
  if (m.has("drive_watchdog_s")) mp.drive_watchdog_s = m.number("drive_watchdog_s", 0.1, Range{0.0, 65.535}, "s");
  const std::string abort = m.choice("abort_connection", "fault", {"fault", "disable_voltage", "quick_stop"});
  mp.abort_connection = abort == "disable_voltage" ? cia402::AbortConnection::kDisableVoltage
                        : abort == "quick_stop"    ? cia402::AbortConnection::kQuickStop
                                                   : cia402::AbortConnection::kFault;
  const auto l = m.optional_child("layout");
  RegisterLayout& lay = mp.layout;
  lay.word_order = l.choice("word_order", "high_first", {"high_first", "low_first"}) == "low_first"
                       ? WordOrder::kLowFirst
                       : WordOrder::kHighFirst;
  const RegisterLayout ld;
  for (const auto& o : objects(ld))
    find(lay, o.object) = read_object(l, o.name(), *o.reg);
}

// What a drive on a register bus needs of a shared mapping (gateway.gimbal*, gateway.wheels).
void check_map(const DriveMapParams& m, const std::string& key, std::vector<ParamProblem>& out) {
  auto bad = [&](const std::string& k, const std::string& e, const std::string& f) { out.push_back({key + "." + k, e, f}); };
  // Registers hold integers: the drive needs a resolution and an encoder.
  if (m.command_lsb <= 0.0) bad("command_lsb", "command_lsb > 0 with backend modbus", num(m.command_lsb));
  if (m.feedback_lsb <= 0.0) bad("feedback_lsb", "feedback_lsb > 0 with backend modbus", num(m.feedback_lsb));
  if (m.encoder_counts_per_rev <= 0)
    bad("encoder_counts_per_rev", "encoder_counts_per_rev > 0 with backend modbus", std::to_string(m.encoder_counts_per_rev));
  if (m.unit_id < 1 || m.unit_id > 247) bad("unit_id", "unit_id in [1, 247]", std::to_string(m.unit_id));
}

void check(const GatewayParams& p, std::vector<ParamProblem>& out) {
  auto bad = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back({key, expected, found});
  };
  const ModbusParams& m = modbus_params(p);
  const bool per_drive = !p.gimbal_drives.empty();
  if (p.count >= 1 && p.count <= kMaxCmgs && (!per_drive || static_cast<int>(p.gimbal_drives.size()) == p.count))
    for (int i = 0; i < (per_drive ? p.count : 1); ++i) {
      const GimbalDriveParams g = p.drive(i);
      const std::string key = per_drive ? "gateway.gimbal_drives[" + std::to_string(i) + "]" : "gateway.gimbal";
      check_map(g.map, key, out);
      // Over the full rate the velocity register must hold the command (INT32 or INT16).
      const DriveMapParams& dm = g.map;
      if (dm.command_lsb > 0.0 && !(dm.encoder_counts_per_rev <= 0 && dm.command_unit == VelocityUnit::kCountsS)) {
        const double reg_max = std::ldexp(1.0, 16 * m.layout.target_velocity.words - 1) - 1.0;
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
  // A drive in velocity mode would take the torque setpoints for rates.
  if (p.gimbal_mode == GimbalMode::kTorque)
    bad("gateway.gimbal.mode", "rate with backend modbus (torque mode is implemented for the sim backend only)",
        "torque");
  if (m.transport != "tcp" && m.transport != "rtu") bad("gateway.modbus.transport", "tcp or rtu", "'" + m.transport + "'");
  if (m.port < 1 || m.port > 65535) bad("gateway.modbus.port", "a port in [1, 65535]", std::to_string(m.port));
  if (!std::isfinite(m.timeout_s) || m.timeout_s <= 0.0)
    bad("gateway.modbus.timeout_s", "timeout_s > 0 s", num(m.timeout_s) + " s");
  for (const auto& e : check_layout(m.layout)) bad("gateway.modbus.layout", "a consistent register layout", e);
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

double drive_watchdog(const ModbusParams& m, const GatewayParams& p) {
  return m.drive_watchdog_s ? *m.drive_watchdog_s : 10.0 * p.period_s;
}

BackendInfo backend() {
  return {kName, load, check, make};
}

}  // namespace hil::gateway::modbus
