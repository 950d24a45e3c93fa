// `hil security`: the lab's DDS-Security keystore (docs/security.md): `init DIR` makes
// the identity and permissions CAs and the signed governance, `add DIR ROLE NAME` an
// identity with the permissions of its role, `check DIR NAME` says whether a process
// can join with it, `list DIR` shows what the keystore holds.
#pragma once

#include "hil/cli/program.hpp"

namespace hil::tools {

/// Registers `hil security` on the hil command line (a build without DDS refuses it).
void add_security_command(cli::Program& hil);

}  // namespace hil::tools
