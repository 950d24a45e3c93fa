// Child processes of `hil run`: started with their own argv, ended with the parent.
#pragma once

#include <string>
#include <sys/types.h>
#include <vector>

namespace hil::runner {

struct Child {
  std::string name;   ///< e.g. "hil-plant"
  pid_t pid = -1;
  bool exited = false;
  int status = 0;     ///< exit code, or 128 + signal
};

/// Starts `argv[0]` with `argv`. The child gets SIGTERM if this process dies
/// (PR_SET_PDEATHSIG), so even a SIGKILLed `hil run` leaves no orphans.
Child spawn(const std::vector<std::string>& argv, const std::string& name);
/// Same, with stdout and stderr of the child redirected to files (tests, logs).
Child spawn(const std::vector<std::string>& argv, const std::string& name, const std::string& out_file,
            const std::string& err_file);
/// Non-blocking check; true if the child has exited (fills status).
bool poll(Child& c);
/// SIGTERM to every live child, then SIGKILL after `grace_s`; reaps them all.
void terminate_all(std::vector<Child>& children, double grace_s = 3.0);

}  // namespace hil::runner
