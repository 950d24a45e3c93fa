// Why an expected peer is not matched: the start handshake's explanation, from what
// discovery found (the Directory), so a run that cannot start names the cause instead
// of waiting in silence: "controller (host lab2, pid 4711) publishes hil/actuator_command
// on partition 'b' but this gateway is on 'a'". DDS reports none of these itself
// (docs/fastdds.md#silent-mismatches). No Fast DDS here: unit tested on a hand-filled
// Directory.
#pragma once

#include "hil/dds/directory.hpp"

#include <string>

namespace hil::dds {

/// One endpoint of this process, as the explanation needs it.
struct LocalEndpoint {
  std::string topic;      ///< "hil/actuator_command"
  std::string type;       ///< "hil::ActuatorCommand"
  bool writer = false;
  bool reliable = true;   ///< offered (writer) or requested (reader) reliability
  int durability = 0;     ///< offered or requested durability (RemoteEndpoint's numbering)
  std::string partition;  ///< this process's partition
};

/// Why `peer` (a process name) has no endpoint matched with `mine`, for this process
/// `self` ("gateway"): "not discovered" when no participant of that name was seen,
/// else the first mismatch found (partition, type, reliability, durability), "discovered,
/// matching" when its endpoint looks compatible (the match is still on its way), or
/// that it has no endpoint on the topic. When it is not discovered, an endpoint on the
/// topic in this partition from a process of the peer's role under another name, or from
/// one that announces no role (another vendor's), is named too.
std::string explain_unmatched(const Directory& d, const LocalEndpoint& mine, const std::string& peer,
                              const std::string& self);

}  // namespace hil::dds
