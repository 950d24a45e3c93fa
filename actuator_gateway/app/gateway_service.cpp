#include "gateway_service.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/service.hpp"
#include "hil/dds/sim_clock.hpp"
#include "hil/gateway/lockstep.hpp"
#include "hil/lockstep/sequencer.hpp"
#include "hil/run/shutdown.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

namespace hil::gateway {

using namespace std::chrono;
using dds::ProcessState;
using dds::Role;

struct GatewayService::Endpoints {
  std::unique_ptr<dds::Reader<hil::ActuatorCommand>> command;
  std::unique_ptr<dds::Writer<hil::ActuatorState>> state;
  std::unique_ptr<dds::Reader<hil::EmergencyStop>> estop;
};

namespace {
// "SAFE: watchdog: ... | rejected: over_limit 2, stale 1": what an operator needs first.
std::string health_text(const ActuatorStateData& s) {
  std::string rej;
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i)
    if (s.rejected[i])
      rej += (rej.empty() ? "" : ", ") + std::string(reject_reason_name(static_cast<RejectReason>(i))) + " " +
             std::to_string(s.rejected[i]);
  std::string m = s.safe ? "SAFE: " + s.safe_reason
                         : (s.fault_bits & kFaultArming) ? "arming: waiting for the first command" : std::string();
  if (!rej.empty()) m += (m.empty() ? "" : " | ") + std::string("rejected: ") + rej;
  return m;
}
}  // namespace

// Commands and e-stops from the topics into the core; what the drives did back out.
// A command's source is the identity of the process that wrote it (discovery; with
// DDS-Security its authenticated certificate), not the header's string; one not written
// by the run's controller never reaches submit().
class GatewayService::Io {
 public:
  Io(Gateway& gw, Endpoints& ep, dds::Service& svc) : gw_(gw), ep_(ep), svc_(svc) {}

  void take_estops(double now_s) {
    hil::EmergencyStop e;
    dds::Origin from;
    while (ep_.estop->take(e, nanoseconds(0), &from)) {
      const std::string who = !from.identity.empty() ? from.identity
                              : from.process.empty() ? e.header().source().to_string() : from.process;
      gw_.emergency_stop(e.engaged(), e.reason().to_string() + (who.empty() ? "" : " (" + who + ")"), now_s);
    }
  }

  /// The next command from the run's controller before `deadline`; others are refused
  /// as unexpected_source and counted. When it came in *arrived.
  bool next_command(steady_clock::time_point deadline, ActuatorCommandData& out,
                    steady_clock::time_point* arrived = nullptr) {
    for (;;) {
      const auto now = steady_clock::now();
      const auto wait = deadline > now ? deadline - now : steady_clock::duration::zero();
      hil::ActuatorCommand m;
      dds::Origin from;
      if (!ep_.command->take(m, duration_cast<nanoseconds>(wait), &from)) return false;
      out = convert::from_idl(m);
      // With DDS-Security the source is the certificate the writer authenticated with
      // (access control admits only controller identities as writers of this topic).
      const bool secured = svc_.participant().secured();
      out.source = secured ? from.identity : from.process;
      if (!svc_.is_peer(from.process, Role::kController) || (secured && from.identity_role != "controller")) {
        gw_.refuse(RejectReason::kUnexpectedSource);
        continue;
      }
      if (arrived) *arrived = dds::steady_time_of(from.received_ns);
      return true;
    }
  }

  /// False with *why when the state was not written.
  bool publish(const ActuatorStateData& s, std::string* why = nullptr) {
    const bool sent = ep_.state->write(convert::to_idl(s, svc_.participant().name()), why);
    svc_.health().set_step(s.step);
    svc_.health().set_faults(s.fault_bits);
    svc_.health().update([&s](dds::HealthFields& f) {
      f.safe = s.safe;
      f.safe_reason = s.safe_reason;
      f.commands_accepted = s.commands_accepted;
      for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) f.rejected[i] = s.rejected[i];
    });
    const std::string m = health_text(s);
    if (m != health_message_) {
      // A new SAFE cause or rejection is announced at once, not at the next heartbeat.
      health_message_ = m;
      svc_.health().set_message(m);
      svc_.health().publish();
    }
    return sent;
  }

 private:
  Gateway& gw_;
  Endpoints& ep_;
  dds::Service& svc_;
  std::string health_message_;
};

namespace {

// Lockstep: one answer per command, on simulation time (deterministic, see gateway.hpp).
class LockstepPorts final : public lockstep::ResponderPorts {
 public:
  LockstepPorts(Gateway& gw, GatewayService::Io& io, dds::Service& svc, double dt)
      : gw_(gw), io_(io), svc_(svc), dt_(dt) {}
  bool receive(lockstep::TimePoint deadline, std::uint64_t* step, bool* final) override {
    if (!io_.next_command(deadline, cmd_)) return false;
    // E-stops act on simulation time: at the step of the command that follows them.
    io_.take_estops(cmd_.t_s);
    *step = cmd_.step;
    *final = false;  // commands carry no end mark: the plant's heartbeat ends the run
    return true;
  }
  bool answer(std::string* why) override {
    ActuatorStateData s;
    // A command the core refuses as stale answers nothing: the drives must not move twice.
    return !execute_lockstep(gw_, cmd_, dt_, s) || io_.publish(s, why);
  }
  void set_aside(std::uint64_t, lockstep::Order why) override {
    gw_.refuse(why == lockstep::Order::kAhead ? RejectReason::kOutOfSequence : RejectReason::kStale);
  }
  std::string clock_ended() override { return svc_.clock_ended(&finished_); }
  bool clock_finished() override { return finished_; }
  bool interrupted() override { return shutdown_requested(); }
  lockstep::TimePoint now() override { return steady_clock::now(); }

 private:
  Gateway& gw_;
  GatewayService::Io& io_;
  dds::Service& svc_;
  double dt_;
  ActuatorCommandData cmd_;
  bool finished_ = false;
};

}  // namespace

GatewayService::GatewayService(dds::Participant& p, Gateway& gw, const RunConfig& run, std::vector<std::string> peers)
    : p_(p), gw_(gw), run_(run), peers_(std::move(peers)) {}

GatewayService::~GatewayService() = default;

int GatewayService::run() {
  Endpoints ep;
  ep.command = p_.reader<hil::ActuatorCommand>();
  ep.state = p_.writer<hil::ActuatorState>();
  ep.estop = p_.reader<hil::EmergencyStop>();
  dds::Service svc(p_, run_, peers_);
  int rc = svc.handshake(false);
  if (rc != 0) return rc;
  const std::string how = gw_.backend().describe();
  svc.say("ready: backend " + gw_.params().backend + (how.empty() ? "" : ": " + how));
  Io io(gw_, ep, svc);
  if (run_.clock == ClockMode::kLockstep) {
    LockstepPorts ports(gw_, io, svc, run_.dt_s);
    const lockstep::Result r = lockstep::run_responder(ports);
    switch (r.end) {
      case lockstep::Result::End::kFinished: rc = 0; break;
      case lockstep::Result::End::kInterrupted: rc = cli::kInterrupted; break;
      default: rc = svc.fail(r.reason);
    }
  } else {
    rc = run_realtime(io, svc);
  }
  // The drives stand still from here: the acknowledgements and heartbeats below take up to
  // seconds, far longer than a drive watchdog waits for the next write.
  gw_.park();
  ep.state->wait_acked(seconds(2));
  if (rc == 0) {
    svc.health().set_state(ProcessState::kFinished);
    svc.say("done: " + std::to_string(gw_.last().commands_accepted) + " commands accepted");
    svc.health().flush(milliseconds(200));
  }
  return rc;
}

// Realtime: once per gateway period, as soon as the first command of the period has come
// (or at the period's end without one), every command that came is checked (each
// rejection counted) and the newest accepted one drives the drives for one period. Acting
// on arrival, not at the period's end, keeps the gateway's share of the closed-loop
// latency at one hop instead of up to a period.
int GatewayService::run_realtime(Io& io, dds::Service& svc) {
  svc.schedule_loop();
  const double period_s = run_.gateway_period_s;
  // The drives' time: the wall clock, or the plant's clock when the run is scaled.
  const auto sched = dds::loop_schedule(p_, run_, period_s, run_.controller_period_s,
                                        [&svc](const dds::Origin& o) { return svc.is_peer(o.process, dds::Role::kPlant); });
  const bool sched_follows = run_.follows_clock();
  double last_advance = 0.0;
  bool advanced = false;
  for (;;) {
    if (shutdown_requested()) return cli::kInterrupted;
    io.take_estops(sched->now_s());
    ActuatorCommandData cmd;
    steady_clock::time_point arrived;
    const bool got = io.next_command(sched->period_end(), cmd, &arrived);
    if (got) sched->align(arrived);
    const double now = sched->now_s();
    io.take_estops(now);
    if (got) gw_.submit(cmd, now);
    while (got && io.next_command(steady_clock::now(), cmd)) gw_.submit(cmd, now);
    // Following the plant's clock, the drives move over the simulated time that passed
    // (periods the plant's clock jumped over included); on the wall clock, one period.
    const double moved_s = sched_follows && advanced ? std::max(0.0, now - last_advance) : period_s;
    last_advance = now;
    advanced = true;
    ActuatorStateData s = gw_.advance(moved_s, now);
    s.step = gw_.has_command() ? gw_.active_command().step : 0;
    s.t_s = gw_.has_command() ? gw_.active_command().t_s : 0.0;
    if (std::string why; !io.publish(s, &why)) return svc.fail(why);  // as the plant's: never silent
    bool finished = false;
    const std::string ended = svc.clock_ended(&finished);
    if (!ended.empty()) return finished ? 0 : svc.fail(ended);
    dds::pace(*sched, svc.health());
  }
}

}  // namespace hil::gateway
