// One lockstep answer of the gateway, shared by hil-gateway and the in-process run
// so both execute exactly the same operations (identical numbers either way).
#pragma once

#include "hil/gateway/gateway.hpp"

namespace hil::gateway {

/// Executes `cmd` for its step on simulation time (see the clock convention in
/// gateway.hpp) and fills `out` with what the drives achieved over dt. Returns
/// false when the command is stale or a duplicate: then the drives did not move
/// and there is nothing to answer. Any other rejection is counted by the core and
/// still answered (the drives continue on the last accepted command).
inline bool execute_lockstep(Gateway& gw, const ActuatorCommandData& cmd, double dt,
                             ActuatorStateData& out, RejectReason* why = nullptr) {
  RejectReason r{};
  const bool ok = gw.submit(cmd, cmd.t_s, &r);
  if (why) *why = r;
  if (!ok && r == RejectReason::kStale) return false;
  out = gw.advance(dt, cmd.t_s);
  out.step = cmd.step;
  out.t_s = cmd.t_s;
  return true;
}

}  // namespace hil::gateway
