// The drive's side of the CiA 402 device-control state machine: what a drive does with
// the controlwords it receives, and the transitions it takes on its own (fault, quick
// stop on a silent master). For emulators (hil-drive-sim) and tests; the master's side
// is drive.hpp. No I/O, no clock.
#pragma once

#include "hil/cia402/objects.hpp"

#include <cstdint>

namespace hil::cia402 {

class DeviceControl {
 public:
  State state() const { return state_; }
  /// State bits, voltage enabled (every state but not ready / switch on disabled) and the
  /// fault bit. Device-specific bits (target reached, internal limit) are the caller's.
  std::uint16_t statusword() const;
  /// 0x603F: 0 = no error.
  std::uint16_t error_code() const { return error_; }
  /// The power stage follows the target (operation enabled).
  bool operation_enabled() const { return state_ == State::kOperationEnabled; }

  /// A controlword from the master. Only the CiA 402 transitions of the current state are
  /// taken (at once, as the drive has no delay here); any other command leaves the state
  /// as it is. Fault reset acts on a rising edge of bit 7 only, and while bit 7 is held no
  /// other command is taken. A quick stop commanded by the master stays in quick stop
  /// active (quick stop option 6) until disable voltage or enable operation.
  void command(std::uint16_t controlword);
  /// A fault in the drive: fault (the fault reaction is taken at once), with `code` in 0x603F.
  void fault(std::uint16_t code);
  /// The drive quick-stops on its own (operation enabled -> quick stop active).
  void quick_stop();
  /// The drive disables its power stage on its own (-> switch on disabled).
  void disable_voltage();
  /// A non-zero error code without a fault state (e.g. after abort-connection option 2 or 3).
  void set_error_code(std::uint16_t code) { error_ = code; }

 private:
  State state_ = State::kSwitchOnDisabled;
  std::uint16_t controlword_ = 0;
  std::uint16_t error_ = 0;
};

}  // namespace hil::cia402
