// The one place that maps IDL samples (generated, idl/hil.idl) to core types and back.
//
// State samples (PlantState, ActuatorState) are checked on the way in: every
// number finite, per-CMG sequences of one common size N in 1..16, a unit
// quaternion (ActuatorState of torque-driven gimbals: N torques, and N gimbal
// angles and rates or none, when the drives do not measure them). ControllerStatus is checked on its figure fields only (torques,
// singular direction, damping, errors, gimbal-loop outputs: finite, per-CMG
// sequences empty or at most 16 and of one size); its older diagnostics may be
// non-finite. A refused sample returns false with the reason; the receiver counts
// it and reports it on the health topic. Commands are copied as they are: the
// gateway core validates them itself, so each rejection is counted by reason.
#pragma once

#include "hil.h"
#include "hil/core/types.hpp"

#include <cstdint>
#include <string>

namespace hil::convert {

/// Sets an IDL bounded string (idl/hil.idl's string<N>) to `text`. Text longer than N
/// ends in "..." so a reader sees it was cut; Fast DDS would cut it silently.
template <std::size_t N>
void set_bounded(eprosima::fastrtps::fixed_string<N>& field, const std::string& text) {
  static_assert(N > 3, "a bound that holds the ellipsis");
  field = text.size() <= N ? text : text.substr(0, N - 3) + "...";
}

/// Wall clock (CLOCK_REALTIME) in ns, for Header::source_time_ns.
std::int64_t wall_time_ns();
SampleHeader header(std::uint64_t step, double t_s, const std::string& source);

PlantState to_idl(const PlantStateData& s, const std::string& source);
bool from_idl(const PlantState& m, PlantStateData& out, std::string* why = nullptr);

ActuatorCommand to_idl(const ActuatorCommandData& c, const std::string& source);
/// Plain copy, no validation (see above).
ActuatorCommandData from_idl(const ActuatorCommand& m);

ActuatorState to_idl(const ActuatorStateData& s, const std::string& source);
bool from_idl(const ActuatorState& m, ActuatorStateData& out, std::string* why = nullptr);

ControllerStatus to_idl(const ControllerStatusData& s, const std::string& source);
bool from_idl(const ControllerStatus& m, ControllerStatusData& out, std::string* why = nullptr);

AttitudeTarget to_idl(const AttitudeTargetData& t, const std::string& source);
bool from_idl(const AttitudeTarget& m, AttitudeTargetData& out, std::string* why = nullptr);

SimClock to_idl(const SimClockData& c, const std::string& source);
/// Refused (why): a sim time that is not finite, a time scale not finite or negative.
bool from_idl(const SimClock& m, SimClockData& out, std::string* why = nullptr);

}  // namespace hil::convert
