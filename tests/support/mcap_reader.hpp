// An independent MCAP reader for the tests: npm's @mcap/core (the reference TypeScript
// implementation), run by Node.js with tests/support/mcap_read.mjs. It is installed
// before the tests by scripts/install-test-tools.sh (scripts/test.sh runs it), pinned by
// tests/support/mcap-reader/package-lock.json; a test never installs anything itself
// (nothing it does leaves the host). Without it the caller skips with the reason.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace hil::test {

/// The directory holding node_modules/@mcap/core, under the source tree `source_dir`;
/// "" when Node.js or the package is missing (*why says why and what installs it).
inline std::string mcap_reader_dir(const std::string& source_dir, std::string* why) {
  const std::filesystem::path dir = std::filesystem::path(source_dir) / "tests/support/mcap-reader";
  if (std::system("node --version > /dev/null 2>&1") != 0) {
    *why = "Node.js is not installed (scripts/install-test-tools.sh installs it): the MCAP file is not checked by "
           "an independent reader";
    return "";
  }
  std::error_code ec;
  if (!std::filesystem::exists(dir / "node_modules/@mcap/core/package.json", ec)) {
    *why = "@mcap/core is not installed in " + dir.string() +
           " (scripts/install-test-tools.sh installs it): the MCAP file is not checked by an independent reader";
    return "";
  }
  return dir.string();
}

}  // namespace hil::test
