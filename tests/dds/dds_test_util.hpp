// Shared helpers of the DDS tests: private domains, loopback only, bounded waits.
#pragma once

#include "hil/dds/participant.hpp"
#include "hil/run/dds_config.hpp"
#include "../support/test_domain.hpp"

#include <chrono>
#include <functional>
#include <string>
#include <thread>

namespace hil::dds::test {

/// A loopback-only configuration on a test-private domain (from hil::test::TestDomain).
inline DdsConfig private_cfg(int domain, const std::string& transport = "loopback",
                             const std::string& partition = "test") {
  DdsConfig c;
  c.domain_id = domain;
  c.transport = transport;
  c.partition = partition;
  return c;
}

/// A participant of `role` named `name` on `cfg`.
inline Identity as(const std::string& name, Role role) { return Identity{name, role}; }

/// Polls `pred` every 5 ms until it holds or `timeout` passes; returns the last result.
inline bool wait_until(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace hil::dds::test
