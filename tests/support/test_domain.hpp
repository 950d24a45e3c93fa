// DDS domain ids for tests, from one allocator: every test that opens a participant (or
// starts processes that do) takes a domain here, so parallel ctest processes never
// share one. A domain is held with an advisory lock on a file in the temp directory
// for as long as the TestDomain lives (the process's lifetime for `shared()`).
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace hil::test {

class TestDomain {
 public:
  /// Domains 100..199 are the tests'; the shipped scenarios use 42.
  static constexpr int kFirst = 100;
  static constexpr int kLast = 199;

  TestDomain() {
    const auto dir = std::filesystem::temp_directory_path() / "hil-test-domains";
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    for (int id = kFirst; id <= kLast; ++id) {
      const std::string file = (dir / (std::to_string(id) + ".lock")).string();
      const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        fd_ = fd;
        id_ = id;
        return;
      }
      ::close(fd);
    }
    throw std::runtime_error("no free DDS test domain in 100..199 (every lock in " + dir.string() + " is held)");
  }
  ~TestDomain() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  TestDomain(const TestDomain&) = delete;
  TestDomain& operator=(const TestDomain&) = delete;

  int id() const { return id_; }
  std::string str() const { return std::to_string(id_); }

 private:
  int fd_ = -1;
  int id_ = -1;
};

}  // namespace hil::test
