#include "hil/dds/stall_guard.hpp"

#include "hil/cli/exit_codes.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <errno.h>
#include <mutex>
#include <thread>

namespace hil::dds {
namespace {

// One slot per thread that makes marked calls (a service has a handful).
constexpr int kSlots = 32;
struct Slot {
  std::atomic<bool> owned{false};
  std::atomic<std::int64_t> since_ns{0};  // 0: not inside a marked call
  std::atomic<const char*> what{""};
  std::atomic<const char*> name{""};
};
Slot slots[kSlots];

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void watch() {
  const auto limit_ns = static_cast<std::int64_t>(kStallLimit_s * 1e9);
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const std::int64_t now = now_ns();
    for (const Slot& s : slots) {
      const std::int64_t since = s.since_ns.load(std::memory_order_acquire);
      if (since == 0 || now - since < limit_ns) continue;
      std::fprintf(stderr,
                   "%s: stuck %.0f s inside Fast DDS %s %s (a Fast DDS 2.9 deadlock, docs/fastdds.md#monitor-deadlock); "
                   "giving up\n",
                   program_invocation_short_name, static_cast<double>(now - since) * 1e-9, s.what.load(), s.name.load());
      std::fflush(stderr);
      std::_Exit(cli::kProcessFailed);
    }
  }
}

// This thread's slot, claimed on its first marked call and given back when the thread
// ends; -1 when all are taken (the call then goes unwatched rather than shared).
struct SlotOwner {
  int slot = -2;  // -2: not claimed yet
  ~SlotOwner() {
    if (slot >= 0) slots[slot].owned.store(false, std::memory_order_release);
  }
};

int own_slot() {
  thread_local SlotOwner owner;
  if (owner.slot != -2) return owner.slot;
  owner.slot = -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (slots[i].owned.compare_exchange_strong(expected, true)) {
      owner.slot = i;
      break;
    }
  }
  static std::once_flag started;
  std::call_once(started, [] { std::thread(watch).detach(); });
  return owner.slot;
}

}  // namespace

StallScope::StallScope(const char* what, const char* name) : slot_(own_slot()) {
  if (slot_ < 0 || slots[slot_].since_ns.load(std::memory_order_relaxed) != 0) {  // unwatched, or nested
    slot_ = -1;
    return;
  }
  slots[slot_].what.store(what, std::memory_order_relaxed);
  slots[slot_].name.store(name, std::memory_order_relaxed);
  slots[slot_].since_ns.store(now_ns(), std::memory_order_release);
}

StallScope::~StallScope() {
  if (slot_ >= 0) slots[slot_].since_ns.store(0, std::memory_order_release);
}

}  // namespace hil::dds
