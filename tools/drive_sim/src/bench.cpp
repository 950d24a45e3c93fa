#include "hil/drive_sim/bench.hpp"

#include "hil/gateway/registers.hpp"

#include <algorithm>
#include <cmath>

namespace hil::drive_sim {

using namespace hil::gateway;

namespace {

bool writable(const std::string& name) {
  return name == "controlword" || name == "mode" || name == "target_velocity" || name == "limit_min" ||
         name == "limit_max";
}

bool active(double from_s, double t) { return from_s >= 0.0 && t >= from_s; }

}  // namespace

Bench::Bench(const GatewayParams& p)
    : p_(p), wheel_map_(p.wheels.map), stepper_(p.stepper, p.stepper_angle_init), stepper_map_(p.stepper) {
  for (int i = 0; i < p.count; ++i) {
    gimbals_.push_back(p.drive(i));
    maps_.emplace_back(gimbals_.back().map);
    servos_.emplace_back(gimbals_.back().accel_max, gimbals_.back().bandwidth_hz);
    Drive d{Kind::kGimbal, i, {}};
    const int c = gimbals_.back().map.cmg;
    d.angle = p.gimbal_angle_init.size() == p.count ? p.gimbal_angle_init(c) : 0.0;
    drives_[gimbals_.back().map.unit_id] = d;
  }
  drives_[p.stepper.unit_id] = Drive{Kind::kStepper, 0, {}};
  if (p.wheels.commanded)
    for (int i = 0; i < p.count; ++i) {
      drives_[p.wheels.map.unit_id + i] = Drive{Kind::kWheel, i, {}};
      wheels_.emplace_back(p.wheels.accel_max, 0.0);
      wheels_.back().set_rate(p.wheel_speed_nominal);
    }
  for (auto& [unit, d] : drives_) {
    for (const auto& o : objects(p.modbus.layout))
      if (o.object->address >= 0) put(d, *o.object, 0);
    refresh(d, 0.0);
  }
}

Bench::Drive* Bench::drive(int unit) {
  auto it = drives_.find(unit);
  return it == drives_.end() ? nullptr : &it->second;
}

void Bench::put(Drive& d, const RegisterObject& o, std::int64_t value) {
  // Values are what a 16/32-bit register holds: wrap like the drive's own counter.
  const std::int64_t bits = 16 * o.words;
  std::int64_t v = value & ((std::int64_t{1} << bits) - 1);
  if (o.is_signed && v >= (std::int64_t{1} << (bits - 1))) v -= std::int64_t{1} << bits;
  const auto w = encode(o, p_.modbus.layout.word_order, v);
  if (!w) return;
  for (std::size_t i = 0; i < w->size(); ++i) d.regs[o.address + static_cast<int>(i)] = (*w)[i];
}

bool Bench::enabled(const Drive& d) const { return cia402::operation_enabled(d.state | 0x10); }

void Bench::control(Drive& d, std::uint16_t cw) {
  const bool reset_edge = (cw & cia402::kFaultReset) && !(d.controlword & cia402::kFaultReset);
  d.controlword = cw;
  if (d.error != 0 || (d.state & cia402::kFault)) {
    if (reset_edge) {
      d.error = 0;
      d.state = cia402::kSwitchOnDisabled;
    }
    return;
  }
  // CiA 402 device control: every transition the gateway needs, taken at once.
  if ((cw & 0x87) == 0x06) d.state = 0x21;              // shutdown -> ready to switch on
  else if ((cw & 0x8F) == 0x07) d.state = 0x23;         // switch on -> switched on
  else if ((cw & 0x8F) == 0x0F) d.state = 0x27;         // enable operation
  else if ((cw & 0x87) == 0x02) d.state = 0x07;         // quick stop active
  else if ((cw & 0x02) == 0) d.state = cia402::kSwitchOnDisabled;  // disable voltage
}

void Bench::refresh(Drive& d, double mean_rate) {
  const RegisterLayout& l = p_.modbus.layout;
  std::uint16_t sw = d.state | (d.state == cia402::kSwitchOnDisabled ? 0 : cia402::kVoltageEnabled);
  if (d.error) sw |= cia402::kFault;
  switch (d.kind) {
    case Kind::kGimbal: {
      const DriveMap& m = maps_[static_cast<std::size_t>(d.index)];
      if (!d.frozen) d.frozen_counts = m.angle_to_counts(d.angle);
      put(d, l.actual_position, d.frozen_counts);
      const auto v = m.velocity_to_feedback_register(d.frozen ? 0.0 : mean_rate);
      put(d, l.actual_velocity, v ? *v : 0);
      break;
    }
    case Kind::kStepper: {
      if (limit_hit_) sw |= cia402::kInternalLimit;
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
  put(d, l.error_code, d.error);
}

Answer Bench::write(int unit, int address, const std::vector<std::uint16_t>& words) {
  const int count = static_cast<int>(words.size());
  if (unit == p_.modbus.sync_unit_id) {
    if (address != p_.modbus.sync_address || count != 4) return Answer::kIllegalAddress;
    const std::uint32_t dt_us = (std::uint32_t{words[0]} << 16) | words[1];
    const std::uint32_t cycle = (std::uint32_t{words[2]} << 16) | words[3];
    log_.push_back({cycle_, unit, "cycle", cycle, true});
    step(static_cast<double>(dt_us) / 1e6);
    return Answer::kOk;
  }
  Drive* d = drive(unit);
  if (!d) return Answer::kSilent;  // nobody at that address on the bus
  const SimFaults& f = p_.sim_faults;
  if (d->kind == Kind::kGimbal && d->index == f.silent_drive && active(f.silent_from_s, t_)) return Answer::kSilent;

  // Whole writable objects only; refuse the request before anything is applied.
  const RegisterLayout& l = p_.modbus.layout;
  std::vector<std::pair<std::string, std::int64_t>> values;
  int covered = 0;
  for (const auto& o : objects(l)) {
    const RegisterObject& r = *o.object;
    if (r.address < 0 || r.address < address || r.address + r.words > address + count) continue;
    if (!writable(o.name)) return Answer::kIllegalAddress;
    values.emplace_back(o.name, decode(r, l.word_order, words.data() + (r.address - address)));
    covered += r.words;
  }
  if (covered != count) return Answer::kIllegalAddress;

  Answer answer = Answer::kOk;
  for (const auto& [name, v] : values) {
    bool ok = true;
    if (name == "target_velocity") {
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
      if (ok) d->target = v;
    } else if (name == "controlword") {
      control(*d, static_cast<std::uint16_t>(v));
    } else if (name == "limit_min" || name == "limit_max") {
      // The emulated stepper runs on the bench's limits; others are refused, not ignored.
      const std::int64_t mine = stepper_map_.microsteps_to_register(name == "limit_min" ? stepper_.min() : stepper_.max());
      const std::int64_t other = stepper_map_.microsteps_to_register(name == "limit_min" ? stepper_.max() : stepper_.min());
      ok = d->kind == Kind::kStepper && (v == std::min(mine, other) || v == std::max(mine, other));
    } else if (name == "mode") {
      ok = v == cia402::kModeProfileVelocity;
    }
    log_.push_back({cycle_, unit, name, v, ok});
    if (!ok) answer = Answer::kIllegalValue;
  }
  refresh(*d, 0.0 /* unused for position */);
  return answer;
}

Answer Bench::read(int unit, int address, int count, std::vector<std::uint16_t>& out) {
  Drive* d = drive(unit);
  if (!d) return Answer::kSilent;
  const SimFaults& f = p_.sim_faults;
  if (d->kind == Kind::kGimbal && d->index == f.silent_drive && active(f.silent_from_s, t_)) return Answer::kSilent;
  out.assign(static_cast<std::size_t>(count), 0);
  for (int a = address; a < address + count; ++a) {
    auto it = d->regs.find(a);
    if (it == d->regs.end()) return Answer::kIllegalAddress;
    out[static_cast<std::size_t>(a - address)] = it->second;
  }
  return Answer::kOk;
}

void Bench::step(double dt) {
  if (!std::isfinite(dt) || dt <= 0.0) return;
  const SimFaults& f = p_.sim_faults;
  if (active(f.slip_from_s, t_)) stepper_.lose_steps(f.slip_every);
  for (auto& [unit, d] : drives_) {
    if (d.kind == Kind::kGimbal && d.index == f.error_drive && active(f.error_from_s, t_) && !error_done_) {
      error_done_ = true;  // latched in the drive until a fault reset
      d.error = static_cast<std::uint16_t>(f.error_code);
      d.state = cia402::kFault;
    }
    const bool on = enabled(d);
    switch (d.kind) {
      case Kind::kGimbal: {
        const auto i = static_cast<std::size_t>(d.index);
        d.frozen = d.index == f.frozen_drive && active(f.freeze_from_s, t_);
        // A drive that is not enabled brakes at its limit (quick stop).
        const double cmd = on ? maps_[i].command_register_to_velocity(d.target) : 0.0;
        const double mean = servos_[i].step(cmd, dt);
        d.angle += mean * dt;
        refresh(d, mean);
        break;
      }
      case Kind::kStepper: {
        const double rate = on ? stepper_map_.register_to_pulse_rate(d.target) * stepper_map_.microstep_angle() : 0.0;
        limit_hit_ = stepper_.step(rate, dt);
        refresh(d, 0.0);
        break;
      }
      case Kind::kWheel: {
        auto& w = wheels_[static_cast<std::size_t>(d.index)];
        w.step(on ? wheel_map_.command_register_to_velocity(d.target) : w.rate(), dt);
        refresh(d, 0.0);
        break;
      }
    }
  }
  ++cycle_;
  t_ += dt;
}

std::vector<WriteRecord> Bench::take_log() {
  std::vector<WriteRecord> out;
  out.swap(log_);
  return out;
}

}  // namespace hil::drive_sim
