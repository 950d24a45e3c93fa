#include "hil/cia402/device.hpp"
#include "hil/cia402/objects.hpp"

#include <cstdio>

namespace hil::cia402 {

const char* to_string(Type t) {
  switch (t) {
    case Type::kInt8: return "INT8";
    case Type::kInt16: return "INT16";
    case Type::kUint16: return "UINT16";
    case Type::kInt32: return "INT32";
    case Type::kUint32: return "UINT32";
  }
  return "?";
}

std::int64_t min_of(Type t) {
  switch (t) {
    case Type::kInt8: return -128;
    case Type::kInt16: return -32768;
    case Type::kInt32: return -2147483648LL;
    case Type::kUint16:
    case Type::kUint32: return 0;
  }
  return 0;
}

std::int64_t max_of(Type t) {
  switch (t) {
    case Type::kInt8: return 127;
    case Type::kInt16: return 32767;
    case Type::kUint16: return 65535;
    case Type::kInt32: return 2147483647LL;
    case Type::kUint32: return 4294967295LL;
  }
  return 0;
}

bool fits(Type t, std::int64_t v) { return v >= min_of(t) && v <= max_of(t); }

std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", static_cast<unsigned>(v));
  return b;
}

std::string to_string(const Object& o) {
  return hex(o.index) + (o.sub ? " sub " + std::to_string(o.sub) : std::string());
}

const std::vector<Object>& objects() {
  static const std::vector<Object> all = {
      obj::kControlword,     obj::kStatusword,       obj::kErrorCode,         obj::kModesOfOperation,
      obj::kTargetVelocity,  obj::kPositionActual,   obj::kVelocityActual,    obj::kPositionDemand,
      obj::kSoftwareLimitMin, obj::kSoftwareLimitMax, obj::kAbortConnection,  obj::kCommTimeout,
      obj::kTargetTorque,    obj::kTorqueActual,     obj::kMotorRatedTorque};
  return all;
}

State state_of(std::uint16_t s) {
  // CiA 402 statusword table: bits 0-3 and 6 (and 5 where it tells two states apart).
  if ((s & 0x4F) == 0x00) return State::kNotReadyToSwitchOn;
  if ((s & 0x4F) == 0x40) return State::kSwitchOnDisabled;
  if ((s & 0x6F) == 0x21) return State::kReadyToSwitchOn;
  if ((s & 0x6F) == 0x23) return State::kSwitchedOn;
  if ((s & 0x6F) == 0x27) return State::kOperationEnabled;
  if ((s & 0x6F) == 0x07) return State::kQuickStopActive;
  if ((s & 0x4F) == 0x0F) return State::kFaultReactionActive;
  if ((s & 0x4F) == 0x08) return State::kFault;
  return State::kNotReadyToSwitchOn;  // no valid state: treated as not ready (never enabled)
}

std::uint16_t state_bits(State s) {
  switch (s) {
    case State::kNotReadyToSwitchOn: return 0x0000;
    case State::kSwitchOnDisabled: return 0x0040;
    case State::kReadyToSwitchOn: return 0x0021;
    case State::kSwitchedOn: return 0x0023;
    case State::kOperationEnabled: return 0x0027;
    case State::kQuickStopActive: return 0x0007;
    case State::kFaultReactionActive: return 0x000F;
    case State::kFault: return 0x0008;
  }
  return 0;
}

const char* to_string(State s) {
  switch (s) {
    case State::kNotReadyToSwitchOn: return "not ready to switch on";
    case State::kSwitchOnDisabled: return "switch on disabled";
    case State::kReadyToSwitchOn: return "ready to switch on";
    case State::kSwitchedOn: return "switched on";
    case State::kOperationEnabled: return "operation enabled";
    case State::kQuickStopActive: return "quick stop active";
    case State::kFaultReactionActive: return "fault reaction active";
    case State::kFault: return "fault";
  }
  return "?";
}

// ---- the drive's side

std::uint16_t DeviceControl::statusword() const {
  std::uint16_t s = state_bits(state_);
  if (state_ != State::kNotReadyToSwitchOn && state_ != State::kSwitchOnDisabled) s |= sw::kVoltageEnabled;
  return s;
}

void DeviceControl::command(std::uint16_t c) {
  const bool reset_edge = (c & cw::kFaultReset) && !(controlword_ & cw::kFaultReset);
  controlword_ = c;
  if (state_ == State::kFault) {
    if (reset_edge) {
      state_ = State::kSwitchOnDisabled;
      error_ = 0;
    }
    return;
  }
  if (state_ == State::kFaultReactionActive || state_ == State::kNotReadyToSwitchOn) return;
  if (c & cw::kFaultReset) return;  // bit 7 held: no command (CiA 402 command table)
  const State s = state_;
  if ((c & 0x02) == 0) {  // disable voltage: transitions 7, 9, 10, 12
    if (s != State::kSwitchOnDisabled) state_ = State::kSwitchOnDisabled;
  } else if ((c & 0x06) == 0x02) {  // quick stop: 7, 10, 11
    if (s == State::kReadyToSwitchOn || s == State::kSwitchedOn) state_ = State::kSwitchOnDisabled;
    else if (s == State::kOperationEnabled) state_ = State::kQuickStopActive;
  } else if ((c & 0x07) == 0x06) {  // shutdown: 2, 6, 8
    if (s == State::kSwitchOnDisabled || s == State::kSwitchedOn || s == State::kOperationEnabled)
      state_ = State::kReadyToSwitchOn;
  } else if ((c & 0x0F) == 0x07) {  // switch on: 3; disable operation: 5
    if (s == State::kReadyToSwitchOn || s == State::kOperationEnabled) state_ = State::kSwitchedOn;
  } else if ((c & 0x0F) == 0x0F) {  // enable operation: 4 (3 + 4 from ready), 16
    if (s == State::kSwitchedOn || s == State::kReadyToSwitchOn || s == State::kQuickStopActive)
      state_ = State::kOperationEnabled;
  }
}

void DeviceControl::fault(std::uint16_t code) {
  state_ = State::kFault;
  error_ = code;
}

void DeviceControl::quick_stop() {
  if (state_ == State::kOperationEnabled) state_ = State::kQuickStopActive;
}

void DeviceControl::disable_voltage() {
  if (state_ != State::kFault && state_ != State::kFaultReactionActive) state_ = State::kSwitchOnDisabled;
}

}  // namespace hil::cia402
