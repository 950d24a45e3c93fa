// An independent MCAP reader for the tests: npm's @mcap/core (the reference TypeScript
// implementation), installed on first use into the build tree and run by Node.js with
// tests/support/mcap_read.mjs. When npm cannot install it (no network), the caller skips
// with the reason.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace hil::test {

/// The directory holding node_modules/@mcap/core, installed under `build_dir` if needed;
/// "" when it cannot be (*why says why).
inline std::string mcap_reader_dir(const std::string& build_dir, std::string* why) {
  const std::filesystem::path dir = std::filesystem::path(build_dir) / "npm-mcap";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  // One installer at a time (ctest -j runs several tests that need it).
  const int fd = ::open((dir / "install.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd >= 0) ::flock(fd, LOCK_EX);
  const bool have = std::filesystem::exists(dir / "node_modules/@mcap/core/package.json", ec);
  int rc = 0;
  if (!have) {
    const std::string cmd = "cd '" + dir.string() +
                            "' && timeout 180 npm install --no-audit --no-fund --loglevel=error @mcap/core@2 "
                            "> npm-install.log 2>&1";
    rc = std::system(cmd.c_str());
  }
  if (fd >= 0) ::close(fd);
  if (std::system("node --version > /dev/null 2>&1") != 0) {
    *why = "Node.js is not installed: the MCAP file is not checked by an independent reader";
    return "";
  }
  if (rc != 0 || !std::filesystem::exists(dir / "node_modules/@mcap/core/package.json", ec)) {
    *why = "npm could not install @mcap/core (offline?; see " + (dir / "npm-install.log").string() +
           "): the MCAP file is not checked by an independent reader";
    return "";
  }
  return dir.string();
}

}  // namespace hil::test
