// The JSON of a run's figures, shared by summary.json's writers (private to hil::runner).
#pragma once

#include "hil/runner/record.hpp"

#include <nlohmann/json.hpp>

namespace hil::runner {

/// The figures of `s` as summary.json keys (duration_s ... stepper_saturated_s).
nlohmann::ordered_json summary_fields(const Summary& s);

}  // namespace hil::runner
