#include "hil/dds/health.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"

#include <algorithm>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <limits>

namespace hil::dds {

const char* to_string(ProcessState s) {
  switch (s) {
    case ProcessState::kStarting: return "starting";
    case ProcessState::kReady: return "ready";
    case ProcessState::kRunning: return "running";
    case ProcessState::kFinished: return "finished";
    case ProcessState::kFailed: return "failed";
  }
  return "?";
}

Health::Health(Participant& p, double period_s)
    : p_(p), writer_(p.writer<hil::Heartbeat>()), name_(p.name()), role_(role_name(p.role())),
      period_s_(period_s) {
  char host[256] = {0};
  host_ = ::gethostname(host, sizeof host - 1) == 0 ? host : "?";
  rate_t_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { loop(); });
}

Health::~Health() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Health::set_state(ProcessState s) {
  state_ = static_cast<std::uint32_t>(s);
  publish();
}

void Health::set_message(const std::string& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  message_ = m;
}

namespace {
hil::Timing timing(const TimingStats& t) {
  hil::Timing out;
  out.p50_s(t.p50_s);
  out.p99_s(t.p99_s);
  out.max_s(t.max_s);
  out.count(t.count);
  return out;
}
}  // namespace

void Health::set_scheduling(const std::string& s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    scheduling_ = s;
  }
  publish();
}

void Health::publish() {
  hil::Heartbeat hb;
  hil::SampleHeader h;
  h.step(step_);
  h.sim_time_s(0.0);
  h.source_time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count());
  convert::set_bounded(h.source(), name_);
  hb.header(h);
  convert::set_bounded(hb.role(), role_);
  hb.pid(static_cast<std::uint32_t>(::getpid()));
  hb.state(state_);
  hb.endpoints_matched(matched_);
  hb.last_step(step_);
  hb.fault_bits(faults_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    convert::set_bounded(hb.message(), message_);
    convert::set_bounded(hb.scheduling(), scheduling_);
    convert::set_bounded(hb.host(), host_);
    hb.loop_rate_hz(rate_hz_);
    hb.period(timing(fields_.period));
    hb.overruns(fields_.overruns);
    hb.missed_deadlines(fields_.missed_deadlines);
    hb.latency(timing(fields_.latency));
    hb.set_aside(fields_.set_aside);
    hb.refused(fields_.refused);
    hb.safe(fields_.safe);
    convert::set_bounded(hb.safe_reason(), fields_.safe_reason);
    hb.commands_accepted(fields_.commands_accepted);
    hil::RejectCounts r;
    r.not_finite(fields_.rejected[static_cast<int>(RejectReason::kNotFinite)]);
    r.wrong_size(fields_.rejected[static_cast<int>(RejectReason::kWrongSize)]);
    r.over_limit(fields_.rejected[static_cast<int>(RejectReason::kOverLimit)]);
    r.stale(fields_.rejected[static_cast<int>(RejectReason::kStale)]);
    r.unexpected_source(fields_.rejected[static_cast<int>(RejectReason::kUnexpectedSource)]);
    r.out_of_sequence(fields_.rejected[static_cast<int>(RejectReason::kOutOfSequence)]);
    hb.rejected(r);
  }
  // Keep-last: a write never waits for room, so a failure is Fast DDS refusing; the peers
  // then see this process fall silent, and stderr says why.
  std::string why;
  if (!writer_->write(hb, &why)) {
    if (failed_++ == 0) std::fprintf(stderr, "hil-%s: warning: %s\n", name_.c_str(), why.c_str());
  } else if (const auto n = failed_.exchange(0)) {
    std::fprintf(stderr, "hil-%s: heartbeat written again after %llu that were not\n", name_.c_str(),
                 static_cast<unsigned long long>(n));
  }
}

void Health::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - rate_t_).count();
    const std::uint64_t k = step_;
    if (dt > 0.0) rate_hz_ = static_cast<double>(k >= rate_step_ ? k - rate_step_ : 0) / dt;
    rate_step_ = k;
    rate_t_ = now;
    lock.unlock();
    publish();
    lock.lock();
    cv_.wait_for(lock, std::chrono::duration<double>(period_s_), [this] { return stop_; });
  }
}

PeerTable::PeerTable(Participant& p) : reader_(p.reader<hil::Heartbeat>()) {}

void PeerTable::poll() {
  hil::Heartbeat hb;
  while (reader_->take(hb)) {
    const std::string src = hb.header().source().to_string();
    latest_[src] = hb;
    heard_[src] = std::chrono::steady_clock::now();
  }
}

bool PeerTable::get(const std::string& source, hil::Heartbeat& out) const {
  auto it = latest_.find(source);
  if (it == latest_.end()) return false;
  out = it->second;
  return true;
}

double PeerTable::silence_s(const std::string& source) const {
  auto it = heard_.find(source);
  if (it == heard_.end()) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second).count();
}

bool PeerTable::ready(const std::string& source) const {
  hil::Heartbeat hb;
  if (!get(source, hb)) return false;
  const auto s = static_cast<ProcessState>(hb.state());
  return hb.endpoints_matched() && (s == ProcessState::kReady || s == ProcessState::kRunning);
}

int report_failure(Health& health, const std::string& process, const std::string& message) {
  std::fprintf(stderr, "hil-%s: %s\n", process.c_str(), message.c_str());
  health.set_message(message);
  health.set_state(ProcessState::kFailed);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return cli::kProcessFailed;
}

std::string clock_ended(PeerTable& peers, const std::string& plant, double silence_limit_s, bool* finished) {
  peers.poll();
  *finished = false;
  hil::Heartbeat hb;
  if (!peers.get(plant, hb)) return "";
  const auto s = static_cast<ProcessState>(hb.state());
  if (s == ProcessState::kFinished) {
    *finished = true;
    return plant + " finished";
  }
  if (s == ProcessState::kFailed) return plant + " failed: " + hb.message().to_string();
  // The plant publishes its heartbeat from its own thread even while it waits.
  const double silent = peers.silence_s(plant);
  if (silent > silence_limit_s) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " silent for %.1f s", silent);
    return plant + buf;
  }
  return "";
}

void pace(Schedule& pacer, Health& health) {
  const bool late = pacer.wait() > 0;
  const std::uint64_t n = pacer.overruns();
  const TimingStats periods = pacer.periods();
  // Deadlines missed while the loop runs; once it ends, its peers stop too and the
  // readers' deadlines would go on expiring.
  const std::uint64_t missed = health.participant().missed_deadlines();
  health.update([&](HealthFields& f) {
    f.overruns = n;
    f.period = periods;
    f.missed_deadlines = missed;
  });
  if (late) health.set_message("realtime overruns: " + std::to_string(n) + " periods dropped");
}

}  // namespace hil::dds
