// Child processes of `hil run`: started with their own argv, ended with the parent.
#pragma once

#include <cstdio>
#include <string>
#include <sys/types.h>
#include <vector>

namespace hil::runner {

struct Child {
  std::string name;   ///< e.g. "hil-plant"
  pid_t pid = -1;
  bool exited = false;
  int status = 0;     ///< exit code, or 128 + signal
  int output_fd = -1; ///< spawn_relayed: the read end of the child's stdout and stderr
};

/// Starts `argv[0]` with `argv`. The child gets SIGTERM if this process dies
/// (PR_SET_PDEATHSIG), so even a SIGKILLed `hil run` leaves no orphans.
Child spawn(const std::vector<std::string>& argv, const std::string& name);
/// Same, with stdout and stderr of the child redirected to files (tests, logs).
Child spawn(const std::vector<std::string>& argv, const std::string& name, const std::string& out_file,
            const std::string& err_file);
/// Same, with the child's stdout and stderr on a pipe (Child::output_fd) for a Relay.
Child spawn_relayed(const std::vector<std::string>& argv, const std::string& name);

/// What the children of a run write: each line goes on to this process's stderr (when
/// `echo`) and into the child's log file, and the last lines are kept to explain a failure.
class Relay {
 public:
  ~Relay();
  /// Follows `c` (spawned with spawn_relayed); its lines go to `log_file` ("" for none).
  void add(const Child& c, const std::string& log_file);
  /// Moves whatever the children wrote so far; never blocks. Returns the lines moved.
  std::size_t pump();
  /// The last lines `child` wrote (at most 50).
  const std::vector<std::string>& lines(const std::string& child) const;
  bool echo = true;

 private:
  struct Stream {
    std::string name;
    int fd = -1;
    std::FILE* log = nullptr;
    std::string partial;
    std::vector<std::string> lines;
  };
  std::vector<Stream> streams_;
};

/// Non-blocking check; true if the child has exited (fills status).
bool poll(Child& c);
/// SIGTERM to every live child, then SIGKILL after `grace_s`; reaps them all.
void terminate_all(std::vector<Child>& children, double grace_s = 3.0);

}  // namespace hil::runner
