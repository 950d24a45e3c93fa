#include "hil/gateway/modbus/bus_threads.hpp"

namespace hil::gateway::modbus {

BusThreads::~BusThreads() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  go_.notify_all();
  for (auto& t : threads_) t.join();
}

void BusThreads::run(const std::function<void(std::size_t)>& job) {
  if (buses_ <= 1) {
    if (buses_ == 1) job(0);
    return;
  }
  if (threads_.empty())
    for (std::size_t b = 1; b < buses_; ++b) threads_.emplace_back([this, b] { serve(b); });
  {
    std::lock_guard<std::mutex> lock(m_);
    job_ = &job;
    pending_ = buses_ - 1;
    ++round_;
  }
  go_.notify_all();
  job(0);
  std::unique_lock<std::mutex> lock(m_);
  done_.wait(lock, [this] { return pending_ == 0; });
  job_ = nullptr;
}

void BusThreads::serve(std::size_t bus) {
  std::uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(m_);
  for (;;) {
    go_.wait(lock, [&] { return stop_ || round_ != seen; });
    if (stop_) return;
    seen = round_;
    const auto* job = job_;
    lock.unlock();
    (*job)(bus);
    lock.lock();
    if (--pending_ == 0) done_.notify_one();
  }
}

}  // namespace hil::gateway::modbus
