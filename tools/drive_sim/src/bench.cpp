#include "hil/drive_sim/bench.hpp"

#include "hil/gateway/modbus/registers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hil::drive_sim {

using namespace hil::gateway;
using modbus::RegisterLayout;
using modbus::RegisterObject;
namespace ob = cia402::obj;

namespace {

bool active(double from_s, double t) { return from_s >= 0.0 && t >= from_s; }

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", s);
  return b;
}

const char* reaction(std::int64_t abort_connection) {
  switch (abort_connection) {
    case 1: return "fault";
    case 2: return "disable voltage";
    case 3: return "stay in quick stop";
    default: return "no action";
  }
}

}  // namespace

Bench::Bench(const GatewayParams& p)
    : p_(p),
      m_(modbus_params(p)),
      faults_(sim_params(p).faults),
      wheel_map_(p.wheels.map),
      stepper_(p.stepper, p.stepper_angle_init),
      stepper_map_(p.stepper) {
  for (int i = 0; i < p.count; ++i) {
    gimbals_.push_back(p.drive(i));
    maps_.emplace_back(gimbals_.back().map);
    servos_.emplace_back(gimbals_.back().accel_max, gimbals_.back().bandwidth_hz);
    Drive d(Kind::kGimbal, i);
    const int c = gimbals_.back().map.cmg;
    d.angle = p.gimbal_angle_init.size() == p.count ? p.gimbal_angle_init(c) : 0.0;
    drives_[gimbals_.back().map.unit_id] = d;
  }
  drives_[p.stepper.unit_id] = Drive(Kind::kStepper, 0);
  if (p.wheels.commanded)
    for (int i = 0; i < p.count; ++i) {
      drives_[p.wheels.map.unit_id + i] = Drive(Kind::kWheel, i);
      wheels_.emplace_back(p.wheels.accel_max, 0.0);
      wheels_.back().set_rate(p.wheel_speed_nominal);
    }
  for (auto& [unit, d] : drives_) {
    for (const auto& o : modbus::objects(m_.layout))
      if (o.reg->address >= 0) put(d, *o.reg, 0);
    put(d, m_.layout.abort_connection, d.abort_connection);
    if (d.kind == Kind::kGimbal)
      put(d, m_.layout.rated_torque, std::llround(gimbals_[static_cast<std::size_t>(d.index)].map.rated_torque * 1e3));
    refresh(d);
  }
}

Bench::Drive* Bench::drive(int unit) {
  auto it = drives_.find(unit);
  return it == drives_.end() ? nullptr : &it->second;
}

const cia402::DeviceControl* Bench::control(int unit) const {
  auto it = drives_.find(unit);
  return it == drives_.end() ? nullptr : &it->second.control;
}

void Bench::put(Drive& d, const RegisterObject& o, std::int64_t value) {
  if (o.address < 0) return;
  // Values are what a 16/32-bit register holds: wrap like the drive's own counter.
  const std::int64_t bits = 16 * o.words;
  std::int64_t v = value & ((std::int64_t{1} << bits) - 1);
  if (o.is_signed && v >= (std::int64_t{1} << (bits - 1))) v -= std::int64_t{1} << bits;
  const auto w = modbus::encode(o, m_.layout.word_order, v);
  if (!w) return;
  for (std::size_t i = 0; i < w->size(); ++i) d.regs[o.address + static_cast<int>(i)] = (*w)[i];
}

void Bench::refresh(Drive& d) {
  const RegisterLayout& l = m_.layout;
  std::uint16_t sw = d.control.statusword();
  switch (d.kind) {
    case Kind::kGimbal: {
      const DriveMap& m = maps_[static_cast<std::size_t>(d.index)];
      if (!d.frozen) d.frozen_counts = m.angle_to_counts(d.angle);
      put(d, l.actual_position, d.frozen_counts);
      // The mean rate of the last step, whenever it is read (a write does not stop the motor).
      const auto v = m.velocity_to_feedback_register(d.frozen ? 0.0 : d.rate);
      put(d, l.actual_velocity, v ? *v : 0);
      put(d, l.actual_torque, d.torque);
      break;
    }
    case Kind::kStepper: {
      if (limit_hit_) sw |= cia402::sw::kInternalLimit;
      put(d, l.actual_position, stepper_map_.microsteps_to_register(stepper_.position()));
      put(d, l.demand_position, stepper_map_.microsteps_to_register(stepper_.pulses()));
      const auto v = stepper_map_.pulse_rate_to_register(stepper_.pulse_rate());
      put(d, l.actual_velocity, v ? *v : 0);
      break;
    }
    case Kind::kWheel: {
      const auto v = wheel_map_.velocity_to_feedback_register(wheels_[static_cast<std::size_t>(d.index)].rate());
      put(d, l.actual_velocity, v ? *v : 0);
      break;
    }
  }
  put(d, l.statusword, sw);
  put(d, l.error_code, d.control.error_code());
}

Answer Bench::write(int unit, int address, const std::vector<std::uint16_t>& words) {
  const int count = static_cast<int>(words.size());
  if (unit == m_.sync_unit_id) {
    if (address != m_.sync_address || count != 4) return Answer::kIllegalAddress;
    const std::uint32_t dt_us = (std::uint32_t{words[0]} << 16) | words[1];
    const std::uint32_t cycle = (std::uint32_t{words[2]} << 16) | words[3];
    log_.push_back({cycle_, unit, "cycle", cycle, true});
    step(static_cast<double>(dt_us) / 1e6);
    return Answer::kOk;
  }
  Drive* d = drive(unit);
  if (!d) return Answer::kSilent;  // nobody at that address on the bus
  const SimFaults& f = faults_;
  if (d->kind == Kind::kGimbal && d->index == f.silent_drive && active(f.silent_from_s, t_)) return Answer::kSilent;

  // Whole writable objects only; refuse the request before anything is applied.
  const RegisterLayout& l = m_.layout;
  std::vector<std::pair<cia402::Object, std::int64_t>> values;
  int covered = 0;
  for (const auto& o : modbus::objects(l)) {
    const RegisterObject& r = *o.reg;
    if (r.address < 0 || r.address < address || r.address + r.words > address + count) continue;
    if (!o.object.writable) return Answer::kIllegalAddress;
    values.emplace_back(o.object, modbus::decode(r, l.word_order, words.data() + (r.address - address)));
    covered += r.words;
  }
  if (covered != count) return Answer::kIllegalAddress;

  Answer answer = Answer::kOk;
  for (const auto& [o, v] : values) {
    bool ok = true;
    if (o == ob::kTargetVelocity) {
      // A drive refuses a velocity beyond its own limit (one LSB of rounding allowed).
      switch (d->kind) {
        case Kind::kGimbal: {
          const DriveMap& m = maps_[static_cast<std::size_t>(d->index)];
          const double lim = gimbals_[static_cast<std::size_t>(d->index)].rate_max;
          ok = std::abs(m.command_register_to_velocity(v)) <= lim + std::abs(m.command_register_to_velocity(1));
          break;
        }
        case Kind::kStepper:
          ok = std::abs(stepper_map_.register_to_pulse_rate(v)) * stepper_map_.microstep_angle() <=
               p_.stepper.rate_max + stepper_map_.microstep_angle() * p_.stepper.command_lsb;
          break;
        case Kind::kWheel:
          ok = std::abs(wheel_map_.command_register_to_velocity(v)) <=
               p_.wheels.speed_max + std::abs(wheel_map_.command_register_to_velocity(1));
          break;
      }
      // A drive stopping on its own keeps a zero target until the master enables it again.
      if (ok && !d->stopping) d->target = v;
    } else if (o == ob::kTargetTorque) {
      // Only a torque-mode gimbal takes torques, within its limit (one LSB of rounding).
      ok = torque_drive(*d);
      if (ok) {
        const DriveMap& m = maps_[static_cast<std::size_t>(d->index)];
        ok = std::abs(m.register_to_torque(v)) <= gimbals_[static_cast<std::size_t>(d->index)].torque_max + m.torque_quantum();
      }
      if (ok && !d->stopping) d->torque_target = v;
    } else if (o == ob::kControlword) {
      d->control.command(static_cast<std::uint16_t>(v));
      if (d->control.state() != cia402::State::kQuickStopActive) d->stopping = false;
    } else if (o == ob::kSoftwareLimitMin || o == ob::kSoftwareLimitMax) {
      // The emulated stepper runs on the bench's limits; others are refused, not ignored.
      const bool is_min = o == ob::kSoftwareLimitMin;
      const std::int64_t mine = stepper_map_.microsteps_to_register(is_min ? stepper_.min() : stepper_.max());
      const std::int64_t other = stepper_map_.microsteps_to_register(is_min ? stepper_.max() : stepper_.min());
      ok = d->kind == Kind::kStepper && (v == std::min(mine, other) || v == std::max(mine, other));
    } else if (o == ob::kModesOfOperation) {
      ok = v == static_cast<std::int64_t>(torque_drive(*d) ? cia402::Mode::kCyclicSyncTorque
                                                           : cia402::Mode::kProfileVelocity);
    } else if (o == ob::kCommTimeout) {
      ok = v >= 0 && v <= 65535;
      if (ok) d->comm_timeout_ms = v;
    } else if (o == ob::kAbortConnection) {
      ok = v >= 0 && v <= 3;
      if (ok) d->abort_connection = v;
    }
    log_.push_back({cycle_, unit, o.name, v, ok});
    if (!ok) answer = Answer::kIllegalValue;
  }
  // Only a valid write proves the master is alive.
  if (answer == Answer::kOk) d->last_write_s = t_;
  put(*d, l.comm_timeout, d->comm_timeout_ms);
  put(*d, l.abort_connection, d->abort_connection);
  refresh(*d);
  return answer;
}

Answer Bench::read(int unit, int address, int count, std::vector<std::uint16_t>& out) {
  Drive* d = drive(unit);
  if (!d) return Answer::kSilent;
  const SimFaults& f = faults_;
  if (d->kind == Kind::kGimbal && d->index == f.silent_drive && active(f.silent_from_s, t_)) return Answer::kSilent;
  out.assign(static_cast<std::size_t>(count), 0);
  for (int a = address; a < address + count; ++a) {
    auto it = d->regs.find(a);
    if (it == d->regs.end()) return Answer::kIllegalAddress;
    out[static_cast<std::size_t>(a - address)] = it->second;
  }
  return Answer::kOk;
}

void Bench::watchdog(int unit, Drive& d) {
  const double silent = t_ - d.last_write_s;
  // 1e-9: the bench's time is a sum of steps; a timeout of 10 steps trips on the 10th.
  if (d.comm_timeout_ms > 0 && d.abort_connection != 0 && d.control.operation_enabled() &&
      silent >= static_cast<double>(d.comm_timeout_ms) * 1e-3 - 1e-9) {
    d.control.quick_stop();
    d.stopping = true;
    d.target = 0;
    d.torque_target = 0;
    events_.push_back({t_, unit, "no valid write for " + seconds(silent) + " (comm_timeout " +
                                     std::to_string(d.comm_timeout_ms) + " ms): quick stop, then " +
                                     reaction(d.abort_connection)});
  }
}

bool Bench::standstill(const Drive& d) const {
  switch (d.kind) {
    case Kind::kGimbal: return servos_[static_cast<std::size_t>(d.index)].rate() == 0.0;
    case Kind::kStepper: return stepper_.pulse_rate() == 0.0;
    case Kind::kWheel: return wheels_[static_cast<std::size_t>(d.index)].rate() == 0.0;
  }
  return true;
}

void Bench::step(double dt) {
  if (!std::isfinite(dt) || dt <= 0.0) return;
  const SimFaults& f = faults_;
  if (active(f.slip_from_s, t_)) stepper_.lose_steps(f.slip_every);
  for (auto& [unit, d] : drives_) {
    watchdog(unit, d);
    if (d.kind == Kind::kGimbal && d.index == f.error_drive && active(f.error_from_s, t_) && !error_done_) {
      error_done_ = true;  // latched in the drive until a fault reset
      d.control.fault(static_cast<std::uint16_t>(f.error_code));
    }
    const bool on = d.control.operation_enabled();
    const bool quick = d.control.state() == cia402::State::kQuickStopActive;
    switch (d.kind) {
      case Kind::kGimbal: {
        const auto i = static_cast<std::size_t>(d.index);
        d.frozen = d.index == f.frozen_drive && active(f.freeze_from_s, t_);
        if (torque_drive(d)) {
          // An ideal amplifier on a gimbal it does not move (see the header).
          d.torque = on ? d.torque_target : 0;
          d.rate = 0.0;
          break;
        }
        // A drive that is not enabled brakes at its limit (quick stop).
        const double cmd = on ? maps_[i].command_register_to_velocity(d.target) : 0.0;
        d.rate = servos_[i].step(cmd, dt);
        d.angle += d.rate * dt;
        break;
      }
      case Kind::kStepper: {
        const double rate = on ? stepper_map_.register_to_pulse_rate(d.target) * stepper_map_.microstep_angle() : 0.0;
        limit_hit_ = stepper_.step(rate, dt);
        break;
      }
      case Kind::kWheel: {
        // Wheels keep their speed when not enabled; a quick stop brakes them too.
        auto& w = wheels_[static_cast<std::size_t>(d.index)];
        w.step(on ? wheel_map_.command_register_to_velocity(d.target) : quick ? 0.0 : w.rate(), dt);
        break;
      }
    }
    if (d.stopping && standstill(d)) {
      d.stopping = false;
      std::string what = "stopped: ";
      switch (d.abort_connection) {
        case 1:
          d.control.fault(cia402::kErrorHeartbeat);
          what += "fault, error code " + cia402::hex(cia402::kErrorHeartbeat);
          break;
        case 2:
          d.control.disable_voltage();
          what += "switch on disabled";
          break;
        default: what += "quick stop active"; break;
      }
      events_.push_back({t_ + dt, unit, what});
    }
    refresh(d);
  }
  ++cycle_;
  t_ += dt;
}

std::vector<WriteRecord> Bench::take_log() {
  std::vector<WriteRecord> out;
  out.swap(log_);
  return out;
}

std::vector<Event> Bench::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

}  // namespace hil::drive_sim
