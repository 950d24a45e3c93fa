#include "hil/gateway/modbus/modbus_backend.hpp"

#include <algorithm>
#include <cmath>

namespace hil::gateway::modbus {

namespace {

cia402::DriveConfig config(const std::string& what, int unit, const ModbusParams& m, const GatewayParams& p) {
  cia402::DriveConfig c;
  c.name = what + " (unit " + std::to_string(unit) + ")";
  c.node = unit;
  c.mode = cia402::Mode::kProfileVelocity;
  // The file's watchdog, written at every enable (0 switches a drive's watchdog off).
  if (m.layout.comm_timeout.address >= 0) c.comm_timeout_ms = std::llround(drive_watchdog(m, p) * 1e3);
  c.abort_connection = m.abort_connection;
  return c;
}

}  // namespace

ModbusDriveBackend::ModbusDriveBackend(const GatewayParams& p) : p_(p), m_(modbus_params(p)), bus_(m_) {
  const int n = p.count;
  for (int i = 0; i < n; ++i) {
    gimbals_.push_back(p.drive(i));
    const DriveMapParams& map = gimbals_.back().map;
    cia402::DriveConfig gc = config("gimbal drive " + std::to_string(i + 1), map.unit_id, m_, p);
    if (torque_mode()) gc.mode = cia402::Mode::kCyclicSyncTorque;
    axes_.push_back({Kind::kGimbal, i, map.cmg, cia402::Drive(gc, DriveMap(map))});
  }
  // The drive enforces the soft limits itself (CiA 402 software position limits), so the
  // stepper stops on the limit microstep even between two polls.
  const StepperMap stepper(p.stepper);
  cia402::DriveConfig sc = config("stepper", p.stepper.unit_id, m_, p);
  sc.read_demand = true;
  if (bus_.has(cia402::obj::kSoftwareLimitMin) && bus_.has(cia402::obj::kSoftwareLimitMax)) {
    const std::int64_t a = stepper.microsteps_to_register(p.stepper.microsteps_min());
    const std::int64_t b = stepper.microsteps_to_register(p.stepper.microsteps_max());
    sc.position_limits = std::make_pair(std::min(a, b), std::max(a, b));
  }
  axes_.push_back({Kind::kStepper, 0, -1, cia402::Drive(sc, stepper)});
  if (p.wheels.commanded)
    for (int i = 0; i < n; ++i)
      axes_.push_back({Kind::kWheel, i, i,
                       cia402::Drive(config("wheel drive " + std::to_string(i + 1), p.wheels.map.unit_id + i, m_, p),
                                             DriveMap(p.wheels.map))});

  out_.gimbal_angle = p.gimbal_angle_init.size() == n ? p.gimbal_angle_init : Eigen::VectorXd::Zero(n);
  out_.gimbal_rate = Eigen::VectorXd::Zero(n);
  out_.wheel_speed = Eigen::VectorXd::Constant(n, p.wheel_speed_nominal);
  out_.stepper_microsteps = stepper.microsteps(p.stepper_angle_init);
  out_.stepper_pulses = out_.stepper_microsteps;
  out_.stepper_angle = stepper.angle(out_.stepper_microsteps);
  if (torque_mode()) out_.gimbal_torque = Eigen::VectorXd::Zero(n);
  out_.gimbal_measured.assign(static_cast<std::size_t>(n), false);
  out_.stepper_measured = false;
  sp_.gimbal_rate = Eigen::VectorXd::Zero(n);

  // The initial position is what the drives report, not what the file says.
  if (connect())
    for (auto& a : axes_) {
      if (!bus_.connected()) break;
      read_axis(a, 0.0, true);
    }
}

ModbusDriveBackend::~ModbusDriveBackend() { park(); }

void ModbusDriveBackend::park() {
  if (parked_) return;
  parked_ = true;
  if (bus_.connected())
    for (auto& a : axes_) a.drive.stop(bus_);
}

bool ModbusDriveBackend::connect() {
  const auto now = std::chrono::steady_clock::now();
  if (now < retry_at_) {
    // Still backing off from the last failure: no request, the same reason.
    out_.error = true;
    out_.fault_bits |= kFaultBackend;
    if (out_.fault.empty()) out_.fault = bus_fault_;
    return false;
  }
  if (bus_.connected()) return true;
  std::string why;
  if (!bus_.connect(&why)) {
    out_.error = true;
    out_.fault_bits |= kFaultBackend;
    if (out_.fault.empty()) out_.fault = why;
    bus_fault_ = why;
    retry_at_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(m_.retry_interval_s));
    return false;
  }
  // A new connection may reach drives that restarted: enable each again.
  for (auto& a : axes_) a.drive.lost();
  return true;
}

void ModbusDriveBackend::report(const cia402::Status& s) {
  using K = cia402::Status::Kind;
  if (s.kind == K::kOk) return;
  if (s.kind == K::kBus || s.kind == K::kRefused) out_.error = true;
  out_.fault_bits |= s.kind == K::kBus ? kFaultBackend : kFaultDriveError;
  if (out_.fault.empty()) out_.fault = s.what;
}

void ModbusDriveBackend::read_axis(Axis& a, double dt, bool initial) { take(a, a.drive.update(bus_, initial), dt, initial); }

void ModbusDriveBackend::take(Axis& a, const cia402::Status& s, double dt, bool initial) {
  report(s);
  if (s.kind == cia402::Status::Kind::kBus) return;  // nothing was read: the last values stay
  cia402::Drive& d = a.drive;
  switch (a.kind) {
    case Kind::kGimbal:
      out_.gimbal_angle(a.cmg) = d.angle();
      out_.gimbal_rate(a.cmg) = initial ? 0.0 : d.velocity();
      out_.gimbal_measured[static_cast<std::size_t>(a.cmg)] = true;
      if (torque_mode()) out_.gimbal_torque(a.cmg) = initial ? 0.0 : d.torque();
      break;
    case Kind::kWheel: out_.wheel_speed(a.cmg) = d.velocity(); break;
    case Kind::kStepper: {
      const double start = out_.stepper_angle;
      const StepperMap map(p_.stepper);
      out_.stepper_microsteps = d.microsteps();
      out_.stepper_angle = map.angle(out_.stepper_microsteps);
      out_.stepper_rate = dt > 0.0 ? (out_.stepper_angle - start) / dt : 0.0;
      // No demand object: nothing to compare for lost steps.
      out_.stepper_pulses = d.has_demand() ? d.demand_microsteps() : out_.stepper_microsteps;
      if (!initial && d.limit_active()) out_.stepper_limited = true;
      out_.stepper_measured = true;
      break;
    }
  }
}

double ModbusDriveBackend::setpoint(const Axis& a, bool moving) const {
  // Anything not finite, or no setpoint at all, stops the drive: 0 is always safe.
  switch (a.kind) {
    case Kind::kGimbal: {
      // Torque mode: a torque (N m); zero torque is the safe value, as zero rate is.
      const GimbalDriveParams& g = gimbals_[static_cast<std::size_t>(a.index)];
      const Eigen::VectorXd& v = torque_mode() ? sp_.gimbal_torque : sp_.gimbal_rate;
      const double r = a.cmg < v.size() && moving ? v(a.cmg) : 0.0;
      const double lim = torque_mode() ? g.torque_max : g.rate_max;
      return std::isfinite(r) ? std::clamp(r, -lim, lim) : 0.0;
    }
    case Kind::kStepper:
      return moving && std::isfinite(sp_.stepper_rate)
                 ? std::clamp(sp_.stepper_rate, -p_.stepper.rate_max, p_.stepper.rate_max)
                 : 0.0;
    case Kind::kWheel: {
      // Wheels without a setpoint keep the speed they have.
      const double w = a.cmg < sp_.wheel_speed.size() ? sp_.wheel_speed(a.cmg) : out_.wheel_speed(a.cmg);
      const double lim = p_.wheels.speed_max;
      return std::isfinite(w) ? std::clamp(w, -lim, lim) : 0.0;
    }
  }
  return 0.0;
}

void ModbusDriveBackend::write(const DriveSetpoints& s) { sp_ = s; }

void ModbusDriveBackend::cycle(double dt) {
  if (parked_) return;  // the run is over: nothing is enabled or moved again
  out_.error = false;
  out_.fault_bits = 0;
  out_.fault.clear();
  out_.stepper_limited = false;
  std::fill(out_.gimbal_measured.begin(), out_.gimbal_measured.end(), false);
  out_.stepper_measured = false;
  const bool moving = std::isfinite(dt) && dt > 0.0;
  if (!connect()) return;

  bool enabled_all = true;
  for (auto& a : axes_) {
    if (!bus_.connected()) break;
    if (a.drive.enabled()) continue;
    const cia402::Status s = a.drive.enable(bus_, reset_faults_);
    report(s);
    if (!s) enabled_all = false;
  }
  if (enabled_all && bus_.connected()) reset_faults_ = false;

  // Only enabled drives get setpoints: one that refused enabling (a fault, another rated
  // torque) is never sent a value scaled for it (enable writes its zero target first).
  if (!p_.lockstep) {
    // Realtime: each drive's setpoint, then its feedback, in one exchange (one request
    // with read_write_multiple).
    for (auto& a : axes_) {
      if (!bus_.connected()) break;
      if (!a.drive.enabled()) {
        read_axis(a, moving ? dt : 0.0, false);
        continue;
      }
      const cia402::CycleStatus r = a.drive.cycle(bus_, setpoint(a, moving));
      report(r.command);
      take(a, r.feedback, moving ? dt : 0.0, false);
    }
    finish_cycle(moving);
    return;
  }
  // Lockstep: every setpoint, then the cycle registers (the emulated drives step), then
  // every feedback.
  for (auto& a : axes_) {
    if (!bus_.connected()) break;
    if (!a.drive.enabled()) continue;
    const double sp = setpoint(a, moving);
    report(a.kind == Kind::kGimbal && torque_mode() ? a.drive.set_torque(bus_, sp) : a.drive.set_velocity(bus_, sp));
  }

  if (bus_.connected() && moving) {
    ++cycle_;
    const auto dt_us = static_cast<std::uint32_t>(std::llround(dt * 1e6));
    const std::vector<std::uint16_t> words = {
        static_cast<std::uint16_t>(dt_us >> 16), static_cast<std::uint16_t>(dt_us & 0xFFFFu),
        static_cast<std::uint16_t>(cycle_ >> 16), static_cast<std::uint16_t>(cycle_ & 0xFFFFu)};
    const auto r = bus_.write_registers(m_.sync_unit_id, m_.sync_address, words,
                                        "the cycle registers (unit " + std::to_string(m_.sync_unit_id) + ")");
    if (!r) {
      out_.error = true;
      out_.fault_bits |= kFaultBackend;
      if (out_.fault.empty()) out_.fault = bus_.where() + ": " + r.what;
      bus_.disconnect();
    }
  }

  for (auto& a : axes_) {
    if (!bus_.connected()) break;
    read_axis(a, moving ? dt : 0.0, false);
  }
  finish_cycle(moving);
}

void ModbusDriveBackend::finish_cycle(bool moving) {
  // A failure of the bus itself (a timeout, a lost connection): back off before the next
  // request. A drive's own fault (an exception, a fault state) is not the bus's.
  if ((out_.fault_bits & kFaultBackend) && !out_.fault.empty() && m_.retry_interval_s > 0.0) {
    bus_fault_ = out_.fault;
    retry_at_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                        std::chrono::duration<double>(m_.retry_interval_s));
  }
  if (!moving) {
    out_.gimbal_rate.setZero();
    out_.stepper_rate = 0.0;
  }
}

std::unique_ptr<DriveBackend> make(const GatewayParams& p) { return std::make_unique<ModbusDriveBackend>(p); }

}  // namespace hil::gateway::modbus
