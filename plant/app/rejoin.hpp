// Realtime: a plant started while its bench's controller and gateway run (a restarted
// plant) continues that bench instead of starting it again (docs/interface.md#rejoin).
#pragma once

#include "hil/dds/participant.hpp"
#include "hil/dds/service.hpp"
#include "hil/plant/plant.hpp"

namespace hil::plant {

/// After the start handshake: if the run's gateway has accepted commands (its heartbeat
/// says so; a new bench's gateway has none before the plant's first state), waits up to
/// run.start_timeout_s for its live ActuatorState and resumes `plant` from it at the step
/// after the newest the gateway and the controller have seen (at most `final_step`), so
/// both take its states as new; the drives' angles stay where they are, the body is the
/// scenario's initial one. Says so on stderr and the heartbeat. Returns 0 (also when there
/// is nothing to rejoin), else the exit code of the failure (2) or of a signal (130).
int rejoin_running_bench(Plant& plant, dds::Service& svc, dds::Reader<hil::ActuatorState>& actuators,
                         std::uint64_t final_step);

}  // namespace hil::plant
