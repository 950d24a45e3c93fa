#include "hil/cia402/drive.hpp"

#include <cmath>

namespace hil::cia402 {

namespace {

// Statusword reads one enable() may spend: a drive takes each transition within a few
// requests (hil-drive-sim at once); one that needs longer is reported and enabled again
// on the next cycle, from the state it reached.
constexpr int kEnablePolls = 16;

}  // namespace

std::int64_t PositionUnwrap::operator()(std::int64_t raw) {
  if (!started_) {
    value_ = raw;
  } else {
    const auto d = static_cast<std::int32_t>(static_cast<std::uint32_t>(raw) - static_cast<std::uint32_t>(raw_));
    value_ += d;
  }
  raw_ = raw;
  started_ = true;
  return value_;
}

Drive::Drive(DriveConfig c, const gateway::DriveMap& map) : c_(std::move(c)), map_(map) {}

Drive::Drive(DriveConfig c, const gateway::StepperMap& map) : c_(std::move(c)), stepper_(map) {}

Status Drive::from(const Result& r) const {
  if (r) return {};
  return fail(r.kind == Result::Kind::kRefused ? Status::Kind::kRefused : Status::Kind::kBus, r.what);
}

Status Drive::write(Transport& t, const Object& o, std::int64_t v) {
  // Checked against the object's own type before any bus sees it; the transport then
  // checks what its mapping can hold (a 16-bit register for a 32-bit object).
  if (!fits(o.type, v))
    return fail(Status::Kind::kRefused, std::string(o.name) + " value " + std::to_string(v) + " does not fit " +
                                            to_string(o.type) + " [" + std::to_string(min_of(o.type)) + ", " +
                                            std::to_string(max_of(o.type)) + "]; not written");
  if (!t.has(o)) return fail(Status::Kind::kRefused, std::string("no ") + o.name + " object (" + to_string(o) + ") on this bus; not written");
  const Result r = t.write(c_.node, o, v);
  if (r.kind == Result::Kind::kRefused) return fail(Status::Kind::kRefused, std::string(o.name) + " " + r.what + "; not written");
  return from(r);
}

Status Drive::read_state(Transport& t) {
  std::vector<Object> objs = {obj::kStatusword};
  if (t.has(obj::kErrorCode)) objs.push_back(obj::kErrorCode);
  std::vector<std::int64_t> v;
  if (const Result r = t.read(c_.node, objs, v); !r) return from(r);
  statusword_ = static_cast<std::uint16_t>(v[0]);
  error_ = objs.size() > 1 ? static_cast<std::uint16_t>(v[1]) : 0;
  return {};
}

Status Drive::fault_status() const {
  return fail(Status::Kind::kDrive, "drive fault, error code " + hex(error_) + ", statusword " + hex(statusword_));
}

Status Drive::enable(Transport& t, bool reset_fault) {
  enabled_ = false;
  if (Status s = read_state(t); !s) return s;
  int polls = 1;
  if (fault(statusword_)) {
    if (!reset_fault) return fault_status();
    // Fault reset acts on a rising edge of bit 7: its low level first.
    if (Status s = write(t, obj::kControlword, cw::kDisableVoltage); !s) return s;
    if (Status s = write(t, obj::kControlword, cw::kFaultReset); !s) return s;
    while (fault(statusword_) && polls < kEnablePolls) {
      if (Status s = read_state(t); !s) return s;
      ++polls;
    }
    if (fault(statusword_))
      return fail(Status::Kind::kDrive, "fault reset did not clear the fault: error code " + hex(error_) +
                                            ", statusword " + hex(statusword_));
  }
  const bool torque = c_.mode == Mode::kCyclicSyncTorque;
  // Torque registers are per mille of the motor's rated torque: a drive that scales by
  // another one would apply other torques than commanded, so it is never enabled.
  if (torque && t.has(obj::kMotorRatedTorque)) {
    std::vector<std::int64_t> v;
    if (const Result r = t.read(c_.node, {obj::kMotorRatedTorque}, v); !r) return from(r);
    const std::int64_t want = map_ ? std::llround(map_->params().rated_torque * 1e3) : 0;
    if (v[0] != want)
      // Short enough for ActuatorState.safe_reason (96 characters with the drive's name).
      return fail(Status::Kind::kDrive, "rated torque (0x6076) " + std::to_string(v[0]) + " mN m, configured " +
                                            std::to_string(want) + " mN m; not enabled");
  }
  // Enabled standing still (torque mode: applying nothing), in its mode, with its limits
  // and its watchdog.
  if (Status s = write(t, torque ? obj::kTargetTorque : obj::kTargetVelocity, 0); !s) return s;
  torque_ = 0;
  if (t.has(obj::kModesOfOperation))
    if (Status s = write(t, obj::kModesOfOperation, static_cast<std::int64_t>(c_.mode)); !s) return s;
  if (c_.position_limits) {
    if (Status s = write(t, obj::kSoftwareLimitMin, c_.position_limits->first); !s) return s;
    if (Status s = write(t, obj::kSoftwareLimitMax, c_.position_limits->second); !s) return s;
  }
  if (c_.comm_timeout_ms) {
    if (Status s = write(t, obj::kCommTimeout, *c_.comm_timeout_ms); !s) return s;
    if (t.has(obj::kAbortConnection))
      if (Status s = write(t, obj::kAbortConnection, static_cast<std::int64_t>(c_.abort_connection)); !s) return s;
  }
  for (;;) {
    std::optional<std::uint16_t> next;
    switch (state()) {
      case State::kOperationEnabled: enabled_ = true; return {};
      case State::kSwitchOnDisabled: next = cw::kShutdown; break;
      case State::kReadyToSwitchOn: next = cw::kSwitchOn; break;
      case State::kSwitchedOn: next = cw::kEnableOperation; break;
      case State::kQuickStopActive: next = cw::kDisableVoltage; break;
      case State::kFault: return fault_status();
      case State::kNotReadyToSwitchOn:
      case State::kFaultReactionActive: break;  // the drive is busy: look again
    }
    if (polls >= kEnablePolls)
      return fail(Status::Kind::kDrive, std::string("enable: still ") + to_string(state()) + " after " +
                                            std::to_string(polls) + " statusword reads (statusword " +
                                            hex(statusword_) + ")");
    if (next)
      if (Status s = write(t, obj::kControlword, *next); !s) return s;
    if (Status s = read_state(t); !s) return s;
    ++polls;
  }
}

Status Drive::set_velocity_register(Transport& t, std::int64_t reg) { return write(t, obj::kTargetVelocity, reg); }

// No register value (no resolution, no rated torque, not finite): 0, which always stops
// the drive (torque mode: applies nothing).
std::int64_t Drive::velocity_register(double rate) const {
  const std::optional<std::int64_t> reg =
      map_ ? map_->velocity_to_register(rate) : stepper_->pulse_rate_to_register(stepper_->pulse_rate(rate));
  return reg ? *reg : 0;
}

std::int64_t Drive::torque_register(double cmg_torque) const {
  const std::optional<std::int64_t> reg = map_ ? map_->torque_to_register(cmg_torque) : std::nullopt;
  return reg ? *reg : 0;
}

Status Drive::set_velocity(Transport& t, double rate) { return set_velocity_register(t, velocity_register(rate)); }

Status Drive::set_torque(Transport& t, double cmg_torque) { return write(t, obj::kTargetTorque, torque_register(cmg_torque)); }

CycleStatus Drive::cycle(Transport& t, double setpoint) {
  const bool torque = c_.mode == Mode::kCyclicSyncTorque;
  const Object& o = torque ? obj::kTargetTorque : obj::kTargetVelocity;
  const std::int64_t reg = torque ? torque_register(setpoint) : velocity_register(setpoint);
  std::vector<Object> objs;
  if (Status s = feedback_objects(t, objs); !s) return {write(t, o, reg), s};
  // The checks of write(): a value the object cannot hold never reaches the bus.
  if (!fits(o.type, reg) || !t.has(o)) return {write(t, o, reg), update(t)};
  std::vector<std::int64_t> v;
  const Result r = t.exchange(c_.node, o, reg, objs, v);
  if (r.kind == Result::Kind::kRefused)  // the bus's register cannot hold it: not sent
    return {fail(Status::Kind::kRefused, std::string(o.name) + " " + r.what + "; not written"), update(t)};
  // A bus failure is the feedback's: nothing was read (whether the write arrived is unknown,
  // and the fault names the request).
  if (!r) return {{}, from(r)};
  return {{}, take_feedback(objs, v, false)};
}

Status Drive::quick_stop(Transport& t) {
  enabled_ = false;
  return write(t, obj::kControlword, cw::kQuickStop);
}

void Drive::stop(Transport& t) {
  write(t, c_.mode == Mode::kCyclicSyncTorque ? obj::kTargetTorque : obj::kTargetVelocity, 0);
  write(t, obj::kControlword, cw::kShutdown);
  enabled_ = false;
}

Status Drive::feedback_objects(const Transport& t, std::vector<Object>& objs) const {
  objs = {obj::kStatusword, obj::kPositionActual};
  // A torque drive whose applied torque cannot be read would report zero torque applied.
  if (c_.mode == Mode::kCyclicSyncTorque && !t.has(obj::kTorqueActual))
    return fail(Status::Kind::kRefused, "no actual_torque object (0x6077) on this bus: the applied torque cannot be read");
  if (t.has(obj::kErrorCode)) objs.push_back(obj::kErrorCode);
  if (t.has(obj::kVelocityActual)) objs.push_back(obj::kVelocityActual);
  if (c_.read_demand && t.has(obj::kPositionDemand)) objs.push_back(obj::kPositionDemand);
  if (c_.mode == Mode::kCyclicSyncTorque) objs.push_back(obj::kTorqueActual);
  return {};
}

Status Drive::update(Transport& t, bool initial) {
  std::vector<Object> objs;
  if (Status s = feedback_objects(t, objs); !s) return s;
  std::vector<std::int64_t> v;
  if (const Result r = t.read(c_.node, objs, v); !r) return from(r);
  return take_feedback(objs, v, initial);
}

Status Drive::take_feedback(const std::vector<Object>& objs, const std::vector<std::int64_t>& v, bool initial) {
  error_ = 0;
  vel_ = 0;
  for (std::size_t i = 0; i < objs.size() && i < v.size(); ++i) {
    const Object& o = objs[i];
    if (o == obj::kStatusword) statusword_ = static_cast<std::uint16_t>(v[i]);
    else if (o == obj::kPositionActual) pos_(v[i]);
    else if (o == obj::kErrorCode) error_ = static_cast<std::uint16_t>(v[i]);
    else if (o == obj::kVelocityActual) vel_ = v[i];
    else if (o == obj::kPositionDemand) demand_(v[i]);
    else if (o == obj::kTorqueActual) torque_ = v[i];
  }
  if (fault(statusword_) || error_ != 0) {
    enabled_ = false;
    return fault_status();
  }
  if (!initial && enabled_ && !operation_enabled(statusword_)) {
    enabled_ = false;
    return fail(Status::Kind::kDrive, "not operation enabled, statusword " + hex(statusword_));
  }
  return {};
}

double Drive::angle() const { return map_ ? map_->counts_to_angle(pos_.value()) : 0.0; }

double Drive::velocity() const { return map_ ? map_->feedback_register_to_velocity(vel_) : 0.0; }

double Drive::torque() const { return map_ ? map_->register_to_torque(torque_) : 0.0; }

std::int64_t Drive::microsteps() const { return stepper_ ? stepper_->register_to_microsteps(pos_.value()) : 0; }

std::int64_t Drive::demand_microsteps() const {
  return stepper_ ? stepper_->register_to_microsteps(demand_.value()) : 0;
}

}  // namespace hil::cia402
