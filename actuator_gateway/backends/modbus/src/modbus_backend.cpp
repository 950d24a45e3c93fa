#include "hil/gateway/modbus/modbus_backend.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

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

ModbusDriveBackend::ModbusDriveBackend(const GatewayParams& p) : p_(p), m_(modbus_params(p)) {
  // Bus 0: host:port (or the serial line); then one per connection.
  for (int i = -1; i < static_cast<int>(m_.connections.size()); ++i)
    buses_.push_back(std::make_unique<Bus>(connection_params(m_, i)));
  const auto bus_of = [&](int unit) { return connection_of(m_, unit) + 1; };
  const int n = p.count;
  for (int i = 0; i < n; ++i) {
    gimbals_.push_back(p.drive(i));
    const DriveMapParams& map = gimbals_.back().map;
    cia402::DriveConfig gc = config("gimbal drive " + std::to_string(i + 1), map.unit_id, m_, p);
    if (torque_mode()) gc.mode = cia402::Mode::kCyclicSyncTorque;
    axes_.push_back({Kind::kGimbal, i, map.cmg, bus_of(map.unit_id), cia402::Drive(gc, DriveMap(map))});
  }
  // The drive enforces the soft limits itself (CiA 402 software position limits), so the
  // stepper stops on the limit microstep even between two polls.
  const StepperMap stepper(p.stepper);
  cia402::DriveConfig sc = config("stepper", p.stepper.unit_id, m_, p);
  sc.read_demand = true;
  if (buses_[0]->t.has(cia402::obj::kSoftwareLimitMin) && buses_[0]->t.has(cia402::obj::kSoftwareLimitMax)) {
    const std::int64_t a = stepper.microsteps_to_register(p.stepper.microsteps_min());
    const std::int64_t b = stepper.microsteps_to_register(p.stepper.microsteps_max());
    sc.position_limits = std::make_pair(std::min(a, b), std::max(a, b));
  }
  axes_.push_back({Kind::kStepper, 0, -1, bus_of(p.stepper.unit_id), cia402::Drive(sc, stepper)});
  if (p.wheels.commanded)
    for (int i = 0; i < n; ++i)
      axes_.push_back({Kind::kWheel, i, i, bus_of(p.wheels.map.unit_id + i),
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

  // Only a bus with a drive on it is connected (host:port also in lockstep: the cycle
  // registers), so a bench whose drives all have servers of their own needs nothing there.
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    const bool drives = std::any_of(axes_.begin(), axes_.end(), [&](const Axis& a) { return a.bus == static_cast<int>(b); });
    if (drives || (b == 0 && p.lockstep)) active_.push_back(b);
  }
  exchanges_.resize(axes_.size());
  if (!p.lockstep && m_.parallel_connections && active_.size() > 1) threads_ = std::make_unique<BusThreads>(active_.size());
  // The initial position is what the drives report, not what the file says.
  for (const std::size_t b : active_)
    if (connect(b))
      for (auto& a : axes_)
        if (a.bus == static_cast<int>(b) && usable(a)) read_axis(a, 0.0, true);
  back_off();
}

ModbusDriveBackend::~ModbusDriveBackend() { park(); }

void ModbusDriveBackend::park() {
  if (parked_) return;
  parked_ = true;
  for (auto& a : axes_)
    if (usable(a)) a.drive.stop(bus(a));
}

std::string ModbusDriveBackend::describe() const {
  std::string out;
  for (const std::size_t b : active_) {
    std::string units;
    int n = 0;
    for (const auto& a : axes_)
      if (a.bus == static_cast<int>(b)) units += (n++ ? ", " : "") + std::to_string(a.drive.config().node);
    std::string what = n == 0 ? "" : (n == 1 ? "unit " : "units ") + units;
    if (b == 0 && p_.lockstep) what += n == 0 ? "cycle registers" : ", cycle registers";
    out += (out.empty() ? "" : "; ") + buses_[b]->t.where() + " (" + what + ")";
  }
  if (active_.size() > 1) out += threads_ ? "; at once" : "; in turn";
  return out;
}

std::uint64_t ModbusDriveBackend::requests() const {
  std::uint64_t n = 0;
  for (const auto& b : buses_) n += b->t.requests();
  return n;
}

void ModbusDriveBackend::bus_failed(std::size_t b, const std::string& why) {
  out_.error = true;
  out_.fault_bits |= kFaultBackend;
  if (out_.fault.empty()) out_.fault = why;
  Bus& bus = *buses_[b];
  if (!bus.failed) bus.fault = why;  // the first failure of the cycle is the one repeated
  bus.failed = true;
}

bool ModbusDriveBackend::connect(std::size_t b) {
  Bus& bus = *buses_[b];
  const auto now = std::chrono::steady_clock::now();
  if (now < bus.retry_at) {
    // Still backing off from the last failure: no request, the same reason.
    out_.error = true;
    out_.fault_bits |= kFaultBackend;
    if (out_.fault.empty()) out_.fault = bus.fault;
    return false;
  }
  if (bus.t.connected()) return true;
  std::string why;
  if (!bus.t.connect(&why)) {
    bus_failed(b, why);
    return false;
  }
  // A new connection may reach drives that restarted: enable each again.
  for (auto& a : axes_)
    if (a.bus == static_cast<int>(b)) a.drive.lost();
  return true;
}

void ModbusDriveBackend::report(const Axis& a, const cia402::Status& s) {
  using K = cia402::Status::Kind;
  if (s.kind == K::kOk) return;
  // A failure of the bus itself (a timeout, a lost connection, an exception): its bus backs
  // off. A drive's own fault (a fault state) is not the bus's.
  if (s.kind == K::kBus) return bus_failed(static_cast<std::size_t>(a.bus), s.what);
  if (s.kind == K::kRefused) out_.error = true;
  out_.fault_bits |= kFaultDriveError;
  if (out_.fault.empty()) out_.fault = s.what;
}

void ModbusDriveBackend::read_axis(Axis& a, double dt, bool initial) { take(a, a.drive.update(bus(a), initial), dt, initial); }

void ModbusDriveBackend::take(Axis& a, const cia402::Status& s, double dt, bool initial) {
  report(a, s);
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
  bool all_up = true;
  for (const std::size_t b : active_) {
    buses_[b]->failed = false;
    // A bus that is down leaves its drives unread this cycle (their fault is its).
    if (!connect(b)) all_up = false;
  }

  bool enabled_all = true;
  for (auto& a : axes_) {
    if (!usable(a) || a.drive.enabled()) {
      if (!usable(a)) enabled_all = false;
      continue;
    }
    const cia402::Status s = a.drive.enable(bus(a), reset_faults_);
    report(a, s);
    if (!s) enabled_all = false;
  }
  if (enabled_all && all_up) reset_faults_ = false;

  // Only enabled drives get setpoints: one that refused enabling (a fault, another rated
  // torque) is never sent a value scaled for it (enable writes its zero target first).
  if (!p_.lockstep) {
    realtime_cycle(moving ? dt : 0.0, moving);
    return;
  }
  // Lockstep: every setpoint, then the cycle registers (the emulated drives step), then
  // every feedback.
  for (auto& a : axes_) {
    if (!usable(a) || !a.drive.enabled()) continue;
    const double sp = setpoint(a, moving);
    report(a, a.kind == Kind::kGimbal && torque_mode() ? a.drive.set_torque(bus(a), sp) : a.drive.set_velocity(bus(a), sp));
  }

  ModbusTransport& sync = buses_[0]->t;
  if (sync.connected() && moving) {
    ++cycle_;
    const auto dt_us = static_cast<std::uint32_t>(std::llround(dt * 1e6));
    const std::vector<std::uint16_t> words = {
        static_cast<std::uint16_t>(dt_us >> 16), static_cast<std::uint16_t>(dt_us & 0xFFFFu),
        static_cast<std::uint16_t>(cycle_ >> 16), static_cast<std::uint16_t>(cycle_ & 0xFFFFu)};
    const auto r = sync.write_registers(m_.sync_unit_id, m_.sync_address, words,
                                        "the cycle registers (unit " + std::to_string(m_.sync_unit_id) + ")");
    if (!r) {
      bus_failed(0, sync.where() + ": " + r.what);
      sync.disconnect();
    }
  }

  for (auto& a : axes_)
    if (usable(a)) read_axis(a, moving ? dt : 0.0, false);
  finish_cycle(moving);
}

void ModbusDriveBackend::realtime_cycle(double dt, bool moving) {
  // Realtime: each drive's setpoint, then its feedback, in one exchange (one request with
  // read_write_multiple). The buses exchange at once (parallel_connections), each its
  // drives in turn; what they read goes into the readout afterwards, in the drives' order,
  // so the readout and its first fault do not depend on which server answered first.
  std::vector<Exchange>& ex = exchanges_;
  for (std::size_t i = 0; i < axes_.size(); ++i) ex[i] = {setpoint(axes_[i], moving), false, false, {}};
  // Touches only bus b's transport and drives.
  const std::function<void(std::size_t)> on_bus = [&](std::size_t b) {
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      Axis& a = axes_[i];
      if (a.bus != static_cast<int>(b) || !usable(a)) continue;  // a bus that broke skips its other drives
      ex[i].ran = true;
      if (!a.drive.enabled()) {
        ex[i].read_only = true;
        ex[i].r.feedback = a.drive.update(bus(a), false);
      } else {
        ex[i].r = a.drive.cycle(bus(a), ex[i].setpoint);
      }
    }
  };
  if (threads_) threads_->run([&](std::size_t k) { on_bus(active_[k]); });
  else
    for (const std::size_t b : active_) on_bus(b);
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    if (!ex[i].ran) continue;
    if (!ex[i].read_only) report(axes_[i], ex[i].r.command);
    take(axes_[i], ex[i].r.feedback, dt, false);
  }
  finish_cycle(moving);
}

void ModbusDriveBackend::back_off() {
  // A bus that failed backs off before its next request.
  if (m_.retry_interval_s > 0.0)
    for (auto& b : buses_)
      if (b->failed)
        b->retry_at = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                             std::chrono::duration<double>(m_.retry_interval_s));
}

void ModbusDriveBackend::finish_cycle(bool moving) {
  back_off();
  if (!moving) {
    out_.gimbal_rate.setZero();
    out_.stepper_rate = 0.0;
  }
}

std::unique_ptr<DriveBackend> make(const GatewayParams& p) { return std::make_unique<ModbusDriveBackend>(p); }

}  // namespace hil::gateway::modbus
