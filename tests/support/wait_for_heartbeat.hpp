// Waiting for a process's heartbeat to say something: the one helper the DDS and the
// multi-process tests share (a test waits for the event it needs, never sleeps to order).
#pragma once

#include "hil/dds/health.hpp"

#include <chrono>
#include <string>
#include <thread>

namespace hil::test {

/// Until `process`'s heartbeat in `table` says `pred`, at most `timeout_s`. `last`, if
/// given, holds the latest heartbeat heard from it (a default one if none came).
template <class Pred>
bool wait_for_heartbeat(dds::PeerTable& table, const std::string& process, Pred pred, double timeout_s = 20.0,
                        hil::Heartbeat* last = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    table.poll();
    hil::Heartbeat hb;
    const bool got = table.get(process, hb);
    if (got && last) *last = hb;
    if (got && pred(hb)) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace hil::test
