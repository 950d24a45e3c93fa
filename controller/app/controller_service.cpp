#include "controller_service.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/service.hpp"
#include "hil/dds/sim_clock.hpp"
#include "hil/lockstep/sequencer.hpp"
#include "hil/run/shutdown.hpp"

#include <chrono>
#include <cstdio>
#include <thread>

namespace hil::controller {

using namespace std::chrono;
using dds::ProcessState;
using dds::Role;

struct ControllerService::Endpoints {
  std::unique_ptr<dds::Reader<hil::PlantState>> state;
  std::unique_ptr<dds::Writer<hil::ActuatorCommand>> command;
  std::unique_ptr<dds::Writer<hil::ControllerStatus>> status;
  std::unique_ptr<dds::Reader<hil::AttitudeTarget>> target;
};

// Inputs from the topics: plant states from the run's plant (anything else, or a state
// the converter refuses, is counted and reported, never answered), targets from anyone
// allowed to write them.
class ControllerService::Inputs {
 public:
  Inputs(Controller& ctrl, Endpoints& ep, dds::Service& svc) : ctrl_(ctrl), ep_(ep), svc_(svc) {}

  void take_targets() {
    hil::AttitudeTarget tm;
    while (ep_.target->take(tm)) {
      AttitudeTargetData t;
      std::string why;
      if (convert::from_idl(tm, t, &why)) ctrl_.set_target(t);
      else report("refused attitude target: " + why);
    }
  }

  /// The next usable plant state before `deadline`, into `out`.
  /// The next usable state of the run's plant before `deadline`; when it came in *arrived.
  bool next_state(steady_clock::time_point deadline, PlantStateData& out, steady_clock::time_point* arrived = nullptr) {
    for (;;) {
      take_targets();
      const auto now = steady_clock::now();
      const auto wait = deadline > now ? deadline - now : steady_clock::duration::zero();
      hil::PlantState m;
      dds::Origin from;
      if (!ep_.state->take(m, duration_cast<nanoseconds>(wait), &from)) return false;
      if (!svc_.is_peer(from.process, Role::kPlant)) {
        ++foreign_;
        count_refused();
        report("ignored " + std::to_string(foreign_) + " plant states not from the plant (last from '" + from.process +
               "')");
        continue;
      }
      std::string why;
      if (arrived) *arrived = dds::steady_time_of(from.received_ns);
      if (!convert::from_idl(m, out, &why)) {
        // Refused, counted, reported; the plant names us silent if this persists.
        ++refused_;
        count_refused();
        report("refused plant state " + std::to_string(m.header().step()) + ": " + why);
        std::fprintf(stderr, "hil-controller: refused plant state %llu: %s\n",
                     static_cast<unsigned long long>(m.header().step()), why.c_str());
        continue;
      }
      return true;
    }
  }

  /// Computes and publishes the answer to `s`; false with *why when a sample of it was
  /// not written.
  bool answer(const PlantStateData& s, std::string* why = nullptr) {
    ControllerStatusData st;
    const ActuatorCommandData cmd = ctrl_.compute(s, &st);
    const bool sent = ep_.command->write(convert::to_idl(cmd, svc_.participant().name()), why) &&
                      ep_.status->write(convert::to_idl(st, svc_.participant().name()), why);
    svc_.health().set_step(s.step);
    return sent;
  }

  void report(const std::string& m) { svc_.health().set_message(m); }
  void count_refused() {
    const std::uint64_t n = refused_ + foreign_;
    svc_.health().update([n](dds::HealthFields& f) { f.refused = n; });
  }

 private:
  Controller& ctrl_;
  Endpoints& ep_;
  dds::Service& svc_;
  std::uint64_t refused_ = 0;
  std::uint64_t foreign_ = 0;
};

namespace {

class LockstepPorts final : public lockstep::ResponderPorts {
 public:
  LockstepPorts(ControllerService::Inputs& in, dds::Service& svc) : in_(in), svc_(svc) {}
  bool receive(lockstep::TimePoint deadline, std::uint64_t* step, bool* final) override {
    if (!in_.next_state(deadline, s_)) return false;
    *step = s_.step;
    *final = s_.final_sample;
    return true;
  }
  bool answer(std::string* why) override { return in_.answer(s_, why); }
  void set_aside(std::uint64_t step, lockstep::Order why) override {
    ++aside_;
    const std::uint64_t n = aside_;
    svc_.health().update([n](dds::HealthFields& f) { f.set_aside = n; });
    in_.report("set aside " + std::to_string(aside_) + " plant states out of order (last: step " + std::to_string(step) +
               ", " + lockstep::order_name(why) + ")");
  }
  std::string clock_ended() override { return svc_.clock_ended(&finished_); }
  bool clock_finished() override { return finished_; }
  bool interrupted() override { return shutdown_requested(); }
  lockstep::TimePoint now() override { return steady_clock::now(); }

 private:
  ControllerService::Inputs& in_;
  dds::Service& svc_;
  PlantStateData s_;
  std::uint64_t aside_ = 0;
  bool finished_ = false;
};

}  // namespace

ControllerService::ControllerService(dds::Participant& p, Controller& ctrl, const RunConfig& run,
                                     std::vector<std::string> peers)
    : p_(p), ctrl_(ctrl), run_(run), peers_(std::move(peers)) {}

ControllerService::~ControllerService() = default;

int ControllerService::run() {
  Endpoints ep;
  ep.state = p_.reader<hil::PlantState>();
  ep.command = p_.writer<hil::ActuatorCommand>();
  ep.status = p_.writer<hil::ControllerStatus>();
  ep.target = p_.reader<hil::AttitudeTarget>();
  dds::Service svc(p_, run_, peers_);
  int rc = svc.handshake(false);
  if (rc != 0) return rc;
  svc.say("ready");
  Inputs in(ctrl_, ep, svc);
  if (run_.clock == ClockMode::kLockstep) {
    LockstepPorts ports(in, svc);
    const lockstep::Result r = lockstep::run_responder(ports);
    switch (r.end) {
      case lockstep::Result::End::kFinished: rc = 0; break;
      case lockstep::Result::End::kInterrupted: rc = cli::kInterrupted; break;
      default: rc = svc.fail(r.reason);
    }
  } else {
    rc = run_realtime(in, svc);
  }
  if (rc != 0) return rc;
  ep.command->wait_acked(seconds(5));
  ep.status->wait_acked(seconds(5));
  svc.health().set_state(ProcessState::kFinished);
  svc.say("done");
  svc.health().flush(milliseconds(200));
  return 0;
}

// Realtime: once per period, answer the newest state as soon as one has come (every
// one is taken, none displaces another unseen). Waiting for it within the period, not
// for the period's end, keeps the controller's share of the closed-loop latency at one
// hop instead of up to a period.
int ControllerService::run_realtime(Inputs& in, dds::Service& svc) {
  svc.schedule_loop();
  const auto sched = dds::loop_schedule(p_, run_, run_.controller_period_s, run_.dt_s,
                                        [&svc](const dds::Origin& o) { return svc.is_peer(o.process, dds::Role::kPlant); });
  for (;;) {
    if (shutdown_requested()) return cli::kInterrupted;
    PlantStateData s, newest;
    steady_clock::time_point arrived;
    bool have = in.next_state(sched->period_end(), s, &arrived);
    if (have) {
      newest = s;
      sched->align(arrived);
    }
    while (have && in.next_state(steady_clock::now(), s)) newest = s;
    in.take_targets();
    if (have) {
      if (std::string why; !in.answer(newest, &why)) return svc.fail(why);  // as the plant's: never silent
      if (newest.final_sample) return 0;
    }
    bool finished = false;
    const std::string ended = svc.clock_ended(&finished);
    if (!ended.empty()) return finished ? 0 : svc.fail(ended);
    dds::pace(*sched, svc.health());
  }
}

}  // namespace hil::controller
