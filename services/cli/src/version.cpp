#include "hil/cli/program.hpp"

namespace hil::cli {

namespace detail {
extern const char* const kGitCommit;  // generated at build time (cmake/HilGitCommit.cmake)
}

std::string version() { return std::string(HIL_VERSION) + " (git " + detail::kGitCommit + ")"; }

std::string version_line(const std::string& program) { return program + " " + version(); }

}  // namespace hil::cli
