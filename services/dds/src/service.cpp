#include "hil/dds/service.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/run/shutdown.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace hil::dds {

using namespace std::chrono;

namespace {
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}
}  // namespace

Service::Service(Participant& p, const RunConfig& run, std::vector<std::string> peers)
    : p_(p), run_(run), peers_(std::move(peers)) {
  if (role_of(p_.name()) != p_.role())
    throw std::invalid_argument(std::string("expected a process name of role ") + role_name(p_.role()) + " (" +
                                role_name(p_.role()) + " or " + role_name(p_.role()) + "-SUFFIX), got '" + p_.name() +
                                "' (--name)");
  for (const auto& peer : peers_)
    if (!role_of(peer))
      throw std::invalid_argument("expected process names whose role (the name up to '-') is one of " +
                                  role_names() + ", got '" + peer + "' (--peers)");
  health_ = std::make_unique<Health>(p_);
  table_ = std::make_unique<PeerTable>(p_);
  health_->set_state(ProcessState::kStarting);
}

Service::~Service() = default;

std::vector<std::string> Service::peers_with(Role r) const {
  std::vector<std::string> out;
  for (const auto& peer : peers_)
    if (peer != p_.name() && role_of(peer) == r) out.push_back(peer);
  return out;
}

bool Service::is_peer(const std::string& process, Role r) const {
  return process != p_.name() && role_of(process) == r &&
         std::find(peers_.begin(), peers_.end(), process) != peers_.end();
}

std::string Service::not_ready() const {
  std::string m;
  for (const auto& peer : peers_) {
    if (peer == p_.name() || table_->ready(peer)) continue;
    hil::Heartbeat hb;
    const bool heard = table_->get(peer, hb);
    m += (m.empty() ? "" : "; ") + peer +
         (heard ? " not ready (its endpoints are not matched yet" +
                      (hb.message().to_string().empty() ? std::string() : ": " + hb.message().to_string()) + ")"
                : std::string(" never heard"));
  }
  return m;
}

std::string Service::conflict() const {
  const GuidPrefix self = p_.prefix();
  std::string c;
  for (const PeerInfo& other : p_.directory().participants()) {
    if (other.prefix == self || other.partition != p_.config().partition) continue;
    if (std::find(peers_.begin(), peers_.end(), other.name) == peers_.end() && other.name != p_.name()) continue;
    // A peer's name announced twice, or this process's own name by someone else.
    int same = 0;
    for (const PeerInfo& q : p_.directory().participants())
      if (q.name == other.name && q.partition == other.partition) ++same;
    if (other.name != p_.name() && same < 2) continue;
    c += (c.empty() ? "" : "; ") + std::string("another ") + other.name + " is on domain " +
         std::to_string(p_.config().domain_id) + ", partition " + p_.config().partition + ": " + other.str();
  }
  return c;
}

std::string Service::handshake_round(bool all_ready, std::string* conflict_out) {
  table_->poll();
  *conflict_out = conflict();
  // Computed once per round: what the heartbeat says is what the decision is based on.
  std::string own;
  for (const auto& u : p_.unmatched(peers_)) own += (own.empty() ? "" : "; ") + u;
  if (own != last_own_) {
    // The heartbeat says what this process still waits for, so its peers can name it.
    last_own_ = own;
    health_->set_matched(own.empty());
    health_->set_message(own.empty() ? "" : "waiting: " + own);
    health_->set_state(own.empty() ? ProcessState::kReady : ProcessState::kStarting);
  }
  std::string m = own;
  if (all_ready) {
    const std::string others = not_ready();
    if (!others.empty()) m += (m.empty() ? "" : "; ") + others;
  }
  return m;
}

int Service::handshake(bool all_ready) {
  const auto start = steady_clock::now();
  const auto deadline = start + duration<double>(run_.start_timeout_s);
  auto next_note = start + seconds(5);
  for (;;) {
    std::string clash;
    const std::string m = handshake_round(all_ready, &clash);
    if (!clash.empty()) {
      // Not a failure of the bench it found: its heartbeat carries the same name, and a
      // "failed" one would be taken for the running bench's own process failing.
      say("refusing to start: " + clash);
      return cli::kProcessFailed;
    }
    if (m.empty()) return 0;
    if (shutdown_requested()) return cli::kInterrupted;
    const auto now = steady_clock::now();
    if (now > deadline)
      return fail("peers not ready after " + seconds_text(run_.start_timeout_s) + " on domain " +
                  std::to_string(p_.config().domain_id) + ", partition " + p_.config().partition + ": " + m);
    if (now > next_note) {
      say("waiting for " + m);
      next_note = now + seconds(5);
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
}

std::string Service::clock_ended(bool* finished) {
  const auto plants = peers_with(Role::kPlant);
  *finished = false;
  if (plants.empty()) return "";
  const std::string& plant = plants.front();
  const double limit = std::max(3.0, run_.step_timeout_s);
  // Realtime: a plant silent past the limit (killed, crashed, hung) may be restarted and
  // rejoin (docs/interface.md#rejoin); lockstep cannot resume a sequence, so it fails.
  const double wait_s = run_.clock == ClockMode::kRealtime ? std::max(limit, run_.rejoin_timeout_s) : limit;
  std::string ended = dds::clock_ended(*table_, plant, wait_s, finished);
  if (wait_s <= limit) return ended;
  const double silent = table_->silence_s(plant);  // infinite: never heard, not waited for
  if (!ended.empty()) {
    if (silent > wait_s) ended += ": no plant rejoined within run.rejoin_timeout_s (" + seconds_text(wait_s) + ")";
    return ended;
  }
  const bool waiting = std::isfinite(silent) && silent > limit;
  if (waiting) {
    if (!plant_waiting_)
      say(plant + " silent for " + seconds_text(std::floor(silent * 10) / 10) + ": waiting up to " +
          seconds_text(wait_s) + " for it to rejoin (run.rejoin_timeout_s)");
    // Once a second: the heartbeat says how long it has waited, without a message per period.
    const long whole = static_cast<long>(silent);
    if (whole != plant_note_)
      health_->set_message("waiting for " + plant + " to rejoin: silent for " + std::to_string(whole) + " s of up to " +
                           seconds_text(wait_s));
    plant_note_ = whole;
    plant_silent_s_ = silent;
  } else if (plant_waiting_) {
    char b[96];
    std::snprintf(b, sizeof b, "%s heard again after %.1f s of silence", plant.c_str(), plant_silent_s_);
    say(b);
    health_->set_message(b);
    plant_note_ = -1;
  }
  plant_waiting_ = waiting;
  return "";
}

int Service::fail(const std::string& message) { return report_failure(*health_, role_name(p_.role()), message); }

void Service::say(const std::string& text) const { std::fprintf(stderr, "hil-%s: %s\n", p_.name().c_str(), text.c_str()); }

void Service::schedule_loop() {
  const SchedulingOutcome got = apply_scheduling(run_.scheduling, role_name(p_.role()));
  if (!got.applied.empty()) say("realtime loop: " + got.applied);
  for (const auto& r : got.refused) say("warning: " + r.warning);
  if (!got.refused.empty()) health().set_message("warning: " + got.refused.front().warning);
  // The run's result and summary say what each loop got and which keys were refused.
  health().set_scheduling(got.summary());
}

}  // namespace hil::dds
