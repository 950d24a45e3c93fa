#include "hil/gateway/modbus_backend.hpp"

#include "hil/gateway/registers.hpp"

#include <modbus/modbus.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hil::gateway {

namespace {

std::string hex(int v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", static_cast<unsigned>(v) & 0xFFFFu);
  return b;
}

// Sign-extends a 32-bit position and adds the wrapped difference, so a counter that
// passes INT32_MAX keeps counting.
std::int64_t unwrap(std::int64_t prev_raw, std::int64_t prev, std::int64_t raw) {
  const auto d = static_cast<std::int32_t>(static_cast<std::uint32_t>(raw) - static_cast<std::uint32_t>(prev_raw));
  return prev + d;
}

}  // namespace

ModbusDriveBackend::ModbusDriveBackend(const GatewayParams& p)
    : p_(p), wheel_map_(p.wheels.map), stepper_map_(p.stepper) {
  const int n = p.count;
  for (int i = 0; i < n; ++i) {
    gimbals_.push_back(p.drive(i));
    maps_.emplace_back(gimbals_.back().map);
    const int unit = gimbals_.back().map.unit_id;
    drives_.push_back({Kind::kGimbal, i, gimbals_.back().map.cmg, unit,
                       "gimbal drive " + std::to_string(i + 1) + " (unit " + std::to_string(unit) + ")"});
  }
  drives_.push_back({Kind::kStepper, 0, -1, p.stepper.unit_id,
                     "stepper (unit " + std::to_string(p.stepper.unit_id) + ")"});
  if (p.wheels.commanded)
    for (int i = 0; i < n; ++i) {
      const int unit = p.wheels.map.unit_id + i;
      drives_.push_back({Kind::kWheel, i, i, unit,
                         "wheel drive " + std::to_string(i + 1) + " (unit " + std::to_string(unit) + ")"});
    }

  const ModbusParams& m = p.modbus;
  if (m.transport == "rtu")
    ctx_ = modbus_new_rtu(m.device.c_str(), m.baud, m.parity.empty() ? 'N' : m.parity[0], m.data_bits, m.stop_bits);
  else
    ctx_ = modbus_new_tcp(m.host.c_str(), m.port);
  if (!ctx_) throw std::invalid_argument("hil::gateway::ModbusDriveBackend: libmodbus refused " + where() + ": " +
                                         modbus_strerror(errno) + " (gateway.modbus)");
  const double t = m.timeout_s;
  modbus_set_response_timeout(ctx_, static_cast<std::uint32_t>(t), static_cast<std::uint32_t>((t - std::floor(t)) * 1e6));

  out_.gimbal_angle = p.gimbal_angle_init.size() == n ? p.gimbal_angle_init : Eigen::VectorXd::Zero(n);
  out_.gimbal_rate = Eigen::VectorXd::Zero(n);
  out_.wheel_speed = Eigen::VectorXd::Constant(n, p.wheel_speed_nominal);
  out_.stepper_microsteps = stepper_map_.microsteps(p.stepper_angle_init);
  out_.stepper_pulses = out_.stepper_microsteps;
  out_.stepper_angle = stepper_map_.angle(out_.stepper_microsteps);
  sp_.gimbal_rate = Eigen::VectorXd::Zero(n);

  // The initial position is what the drives report, not what the file says.
  if (connect())
    for (auto& d : drives_) read_feedback(d, 0.0, true);
}

ModbusDriveBackend::~ModbusDriveBackend() {
  if (ctx_) {
    // Leave the drives standing: zero velocity, then disable (best effort).
    if (connected_)
      for (auto& d : drives_) {
        write_object(d, "target_velocity", p_.modbus.layout.target_velocity, 0);
        write_object(d, "controlword", p_.modbus.layout.controlword, cia402::kShutdown);
      }
    disconnect();
    modbus_free(ctx_);
  }
}

std::string ModbusDriveBackend::where() const {
  const ModbusParams& m = p_.modbus;
  if (m.transport == "rtu") return "modbus rtu " + m.device + " " + std::to_string(m.baud) + " baud";
  return "modbus tcp " + m.host + ":" + std::to_string(m.port);
}

bool ModbusDriveBackend::connect() {
  if (connected_) return true;
  if (modbus_connect(ctx_) != 0) {
    out_.error = true;
    out_.fault_bits |= kFaultBackend;
    if (out_.fault.empty()) out_.fault = where() + ": cannot connect: " + modbus_strerror(errno);
    return false;
  }
  connected_ = true;
  for (auto& d : drives_) d.enabled = false;
  return true;
}

void ModbusDriveBackend::disconnect() {
  if (connected_) modbus_close(ctx_);
  connected_ = false;
}

bool ModbusDriveBackend::fail(const Drive* d, const std::string& what) {
  out_.error = true;
  out_.fault_bits |= kFaultBackend;
  if (out_.fault.empty()) out_.fault = (d ? d->name + ": " : where() + ": ") + what;
  return false;
}

bool ModbusDriveBackend::write_object(Drive& d, const char* name, const RegisterObject& o, std::int64_t value) {
  if (o.address < 0 || !connected_) return connected_;
  std::string why;
  const auto words = encode(o, p_.modbus.layout.word_order, value, &why);
  if (!words) {
    out_.error = true;
    out_.fault_bits |= kFaultDriveError;
    if (out_.fault.empty()) out_.fault = d.name + ": " + name + " " + why + "; not written";
    return false;
  }
  modbus_set_slave(ctx_, d.unit);
  ++requests_;
  if (modbus_write_registers(ctx_, o.address, static_cast<int>(words->size()), words->data()) != static_cast<int>(words->size())) {
    const int e = errno;
    fail(&d, std::string("writing ") + name + " at " + hex(o.address) + ": " + modbus_strerror(e));
    // After a timeout a late answer could be taken for the next one: start afresh.
    if (e == ETIMEDOUT || e == ECONNRESET || e == EPIPE || e == EBADF) disconnect();
    else modbus_flush(ctx_);
    return false;
  }
  return true;
}

bool ModbusDriveBackend::enable(Drive& d) {
  const RegisterLayout& l = p_.modbus.layout;
  if (reset_faults_ && !write_object(d, "controlword", l.controlword, cia402::kFaultReset)) return false;
  if (!write_object(d, "mode", l.mode, cia402::kModeProfileVelocity)) return false;
  if (d.kind == Kind::kStepper) {
    // The drive enforces the soft limits itself (CiA 402 software position limits),
    // so the stepper stops on the limit microstep even between two polls.
    if (!write_object(d, "limit_min", l.limit_min, stepper_map_.microsteps_to_register(
                                                       p_.stepper.sign > 0 ? p_.stepper.microsteps_min() : p_.stepper.microsteps_max())))
      return false;
    if (!write_object(d, "limit_max", l.limit_max, stepper_map_.microsteps_to_register(
                                                       p_.stepper.sign > 0 ? p_.stepper.microsteps_max() : p_.stepper.microsteps_min())))
      return false;
  }
  for (std::uint16_t cw : {cia402::kShutdown, cia402::kSwitchOn, cia402::kEnableOperation})
    if (!write_object(d, "controlword", l.controlword, cw)) return false;
  d.enabled = true;
  return true;
}

bool ModbusDriveBackend::read_feedback(Drive& d, double dt, bool first) {
  if (!connected_) return false;
  const RegisterLayout& l = p_.modbus.layout;
  const RegisterObject* objs[] = {&l.statusword, &l.error_code, &l.actual_position, &l.actual_velocity,
                                  d.kind == Kind::kStepper ? &l.demand_position : nullptr};
  int lo = 0x10000, hi = -1;
  std::vector<const RegisterObject*> present;
  for (const auto* o : objs)
    if (o && o->address >= 0) {
      present.push_back(o);
      lo = std::min(lo, o->address);
      hi = std::max(hi, o->address + o->words - 1);
    }
  std::sort(present.begin(), present.end(),
            [](const RegisterObject* a, const RegisterObject* b) { return a->address < b->address; });
  std::vector<std::uint16_t> regs(static_cast<std::size_t>(hi - lo + 1));
  auto read = [&](int addr, int count, std::uint16_t* dst) {
    modbus_set_slave(ctx_, d.unit);
    ++requests_;
    if (modbus_read_registers(ctx_, addr, count, dst) != count) {
      const int e = errno;
      fail(&d, "reading " + std::to_string(count) + " registers at " + hex(addr) + ": " + modbus_strerror(e));
      if (e == ETIMEDOUT || e == ECONNRESET || e == EPIPE || e == EBADF) disconnect();
      else modbus_flush(ctx_);
      return false;
    }
    return true;
  };
  // One request per run of adjacent objects: a drive may refuse to read the gaps.
  for (std::size_t i = 0; i < present.size();) {
    const int start = present[i]->address;
    int end = start + present[i]->words;
    std::size_t j = i + 1;
    while (j < present.size() && present[j]->address == end && end - start + present[j]->words <= 125)
      end += present[j++]->words;
    if (!read(start, end - start, regs.data() + (start - lo))) return false;
    i = j;
  }
  auto value = [&](const RegisterObject& o) { return decode(o, l.word_order, regs.data() + (o.address - lo)); };

  const auto sw = static_cast<std::uint16_t>(value(l.statusword));
  const std::int64_t err = l.error_code.address >= 0 ? value(l.error_code) : 0;
  if (cia402::fault(sw) || err != 0) {
    out_.fault_bits |= kFaultDriveError;
    if (out_.fault.empty())
      out_.fault = d.name + ": drive fault, error code " + hex(static_cast<int>(err)) + ", statusword " + hex(sw);
    d.enabled = false;
  } else if (!first && d.enabled && !cia402::operation_enabled(sw)) {
    out_.fault_bits |= kFaultDriveError;
    if (out_.fault.empty()) out_.fault = d.name + ": not operation enabled, statusword " + hex(sw);
    d.enabled = false;
  }

  const std::int64_t raw = value(l.actual_position);
  d.pos = d.have_pos ? unwrap(d.raw_pos, d.pos, raw) : raw;
  d.raw_pos = raw;
  d.have_pos = true;
  const std::int64_t vel = l.actual_velocity.address >= 0 ? value(l.actual_velocity) : 0;
  switch (d.kind) {
    case Kind::kGimbal:
      out_.gimbal_angle(d.cmg) = maps_[static_cast<std::size_t>(d.index)].counts_to_angle(d.pos);
      out_.gimbal_rate(d.cmg) = first ? 0.0 : maps_[static_cast<std::size_t>(d.index)].feedback_register_to_velocity(vel);
      break;
    case Kind::kWheel: out_.wheel_speed(d.cmg) = wheel_map_.feedback_register_to_velocity(vel); break;
    case Kind::kStepper: {
      const double start = out_.stepper_angle;
      out_.stepper_microsteps = stepper_map_.register_to_microsteps(d.pos);
      out_.stepper_angle = stepper_map_.angle(out_.stepper_microsteps);
      out_.stepper_rate = dt > 0.0 ? (out_.stepper_angle - start) / dt : 0.0;
      if (l.demand_position.address >= 0) {
        const std::int64_t rd = value(l.demand_position);
        d.demand = d.have_demand ? unwrap(d.raw_demand, d.demand, rd) : rd;
        d.raw_demand = rd;
        d.have_demand = true;
        out_.stepper_pulses = stepper_map_.register_to_microsteps(d.demand);
      } else {
        out_.stepper_pulses = out_.stepper_microsteps;  // no demand object: nothing to compare
      }
      if (!first && (sw & cia402::kInternalLimit)) out_.stepper_limited = true;
      break;
    }
  }
  return true;
}

void ModbusDriveBackend::write(const DriveSetpoints& s) { sp_ = s; }

void ModbusDriveBackend::clear_faults() { reset_faults_ = true; }

void ModbusDriveBackend::cycle(double dt) {
  out_.error = false;
  out_.fault_bits = 0;
  out_.fault.clear();
  out_.stepper_limited = false;
  const bool moving = std::isfinite(dt) && dt > 0.0;
  if (!connect()) return;

  bool enabled_all = true;
  for (auto& d : drives_)
    if (!d.enabled && !enable(d)) enabled_all = false;
  if (enabled_all) reset_faults_ = false;

  const RegisterLayout& l = p_.modbus.layout;
  for (auto& d : drives_) {
    if (!connected_) break;
    std::optional<std::int64_t> reg;
    // Anything not finite, or no setpoint at all, stops the drive: 0 is always safe.
    switch (d.kind) {
      case Kind::kGimbal: {
        const double r = d.cmg < sp_.gimbal_rate.size() && moving ? sp_.gimbal_rate(d.cmg) : 0.0;
        const double lim = gimbals_[static_cast<std::size_t>(d.index)].rate_max;
        reg = maps_[static_cast<std::size_t>(d.index)].velocity_to_register(std::isfinite(r) ? std::clamp(r, -lim, lim) : 0.0);
        break;
      }
      case Kind::kStepper: {
        const double r = moving && std::isfinite(sp_.stepper_rate)
                             ? std::clamp(sp_.stepper_rate, -p_.stepper.rate_max, p_.stepper.rate_max)
                             : 0.0;
        reg = stepper_map_.pulse_rate_to_register(stepper_map_.pulse_rate(r));
        break;
      }
      case Kind::kWheel: {
        // Wheels without a setpoint keep the speed they have.
        const double w = d.cmg < sp_.wheel_speed.size() ? sp_.wheel_speed(d.cmg) : out_.wheel_speed(d.cmg);
        const double lim = p_.wheels.speed_max;
        reg = wheel_map_.velocity_to_register(std::isfinite(w) ? std::clamp(w, -lim, lim) : 0.0);
        break;
      }
    }
    write_object(d, "target_velocity", l.target_velocity, reg ? *reg : 0);
  }

  if (connected_ && p_.modbus.lockstep_sync && moving) {
    ++cycle_;
    const auto dt_us = static_cast<std::uint32_t>(std::llround(dt * 1e6));
    const std::uint16_t words[4] = {static_cast<std::uint16_t>(dt_us >> 16), static_cast<std::uint16_t>(dt_us & 0xFFFFu),
                                    static_cast<std::uint16_t>(cycle_ >> 16), static_cast<std::uint16_t>(cycle_ & 0xFFFFu)};
    modbus_set_slave(ctx_, p_.modbus.sync_unit_id);
    ++requests_;
    if (modbus_write_registers(ctx_, p_.modbus.sync_address, 4, words) != 4) {
      fail(nullptr, "writing the cycle registers at " + hex(p_.modbus.sync_address) + " (unit " +
                        std::to_string(p_.modbus.sync_unit_id) + "): " + modbus_strerror(errno));
      disconnect();
    }
  }

  for (auto& d : drives_) {
    if (!connected_) break;
    read_feedback(d, moving ? dt : 0.0, false);
  }
  if (!moving) {
    out_.gimbal_rate.setZero();
    out_.stepper_rate = 0.0;
  }
}

std::unique_ptr<DriveBackend> make_backend(const GatewayParams& p) {
  if (p.backend == "sim") return std::make_unique<SimDriveBackend>(p);
  if (p.backend == "modbus") {
    // Its drives run in velocity mode: torque setpoints would be taken for rates.
    if (p.gimbal_mode == GimbalMode::kTorque)
      throw std::invalid_argument(
          "hil::gateway: expected rate with backend modbus (torque mode is implemented for the sim backend only), "
          "got torque (gateway.gimbal.mode)");
    return std::make_unique<ModbusDriveBackend>(p);
  }
  throw std::invalid_argument("hil::gateway: expected backend sim or modbus, got '" + p.backend + "' (gateway.backend)");
}

}  // namespace hil::gateway
