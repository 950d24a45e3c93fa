// In-process lockstep loop with an IDEAL actuator (achieved rates = commanded rates,
// angles integrated exactly): the reference the multi-process run must match.
#pragma once

#include "hil/controller/gcmg_controller.hpp"
#include "hil/core/types.hpp"
#include "hil/plant/gcmg_plant.hpp"

#include <cstdint>
#include <vector>

namespace hil::physics_test {

/// One step of the trace: the plant state at step k, the command and status for it.
struct Sample {
  PlantStateData state;
  ActuatorCommandData command;
  ControllerStatusData status;
};

/// Runs `steps` lockstep steps (plant -> controller -> ideal actuator -> plant) and
/// returns steps + 1 samples (the last without a command executed).
std::vector<Sample> run_ideal(const plant::PlantParams& pp, const controller::ControllerParams& cp,
                              std::uint64_t steps);

/// The P1 GCMG scenario (scenarios/gcmg_roll90.yaml) as params built in code.
plant::PlantParams p1_plant_params();
controller::ControllerParams p1_controller_params();

}  // namespace hil::physics_test
