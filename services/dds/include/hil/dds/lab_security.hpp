// The lab's DDS-Security documents as the topology table implies them (docs/security.md):
// what each role may write and read, and one governance rule per topic. A grant can never
// say more than the table, and a new topic is protected as soon as it has a row.
#pragma once

#include "hil/dds/topology.hpp"
#include "hil/security/keystore.hpp"

#include <string>
#include <vector>

namespace hil::dds {

/// The topics role `r` writes and reads (its rows of the topology table).
security::Grant lab_grant(Role r);

/// Governance of a lab: access control on every topic of the table, the payloads (and
/// submessages) of the command topics protected with `payload`, discovery and liveliness
/// protected likewise; anything else on the domain needs a grant that none has.
security::InitOptions lab_governance(security::Protection payload);

/// The grants as markdown (docs/security.md#roles, kept equal by a test): per role, the
/// topics it writes and reads besides hil/heartbeat, which every role writes and reads.
std::string lab_grants_markdown();

}  // namespace hil::dds
