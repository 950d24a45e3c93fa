// Runs one job per bus at once: bus 0 on the calling thread, each other bus on a thread of
// its own, kept for the backend's life. A realtime cycle over drives on Modbus servers of
// their own then costs the slowest server's exchanges, not their sum. The threads start
// on the first run(), from the loop's thread, so they inherit its scheduling (SCHED_FIFO
// and priority when run.scheduling raised it).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hil::gateway::modbus {

class BusThreads {
 public:
  explicit BusThreads(std::size_t buses) : buses_(buses) {}
  ~BusThreads();
  BusThreads(const BusThreads&) = delete;
  BusThreads& operator=(const BusThreads&) = delete;

  /// job(b) for every bus b in [0, buses), at once; returns when every one returned.
  /// The job must not throw (the backend's cycle never does).
  void run(const std::function<void(std::size_t)>& job);
  std::size_t buses() const { return buses_; }

 private:
  void serve(std::size_t bus);

  std::size_t buses_;
  std::mutex m_;
  std::condition_variable go_, done_;
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::uint64_t round_ = 0;   // incremented by each run(): a thread's cue
  std::size_t pending_ = 0;   // threads still in this round's job
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace hil::gateway::modbus
