#include "plant_service.hpp"

#include "rejoin.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/service.hpp"
#include "hil/dds/timing.hpp"
#include "hil/lockstep/sequencer.hpp"
#include "hil/run/shutdown.hpp"

#include <chrono>
#include <cstdio>
#include <thread>
#include <utility>
#include <vector>

namespace hil::plant {

using namespace std::chrono;
using dds::ProcessState;
using dds::Role;

struct PlantService::Endpoints {
  std::unique_ptr<dds::Writer<hil::PlantState>> state;
  std::unique_ptr<dds::Reader<hil::ActuatorState>> actuators;
  std::unique_ptr<dds::Reader<hil::ActuatorCommand>> commands;  // observed, to name a silent peer
  std::unique_ptr<dds::Writer<hil::SimClock>> clock;            // realtime: the run's clock
};

namespace {

// The lockstep clock over the topics: publishes PlantState k, takes the gateway's
// ActuatorState for k (from the run's gateway only), integrates.
class LockstepPorts final : public lockstep::ClockPorts {
 public:
  LockstepPorts(Plant& plant, PlantService::Endpoints& ep, dds::Service& svc) : plant_(plant), ep_(ep), svc_(svc) {}

  bool publish(std::uint64_t k, bool final, std::string* why) override {
    PlantStateData s = plant_.state();
    s.final_sample = final;
    if (!ep_.state->write(convert::to_idl(s, svc_.participant().name()), why)) return false;
    svc_.health().set_step(k);
    return true;
  }

  bool receive(lockstep::TimePoint deadline, std::uint64_t* step) override {
    for (;;) {
      observe_commands();
      const auto now = steady_clock::now();
      const auto wait = deadline > now ? deadline - now : steady_clock::duration::zero();
      dds::Origin from;
      if (ep_.actuators->take(held_, duration_cast<nanoseconds>(wait), &from)) {
        if (!svc_.is_peer(from.process, Role::kGateway)) {
          // Only the run's gateway answers; anything else is counted and shown, never used.
          ++foreign_;
          const std::uint64_t n = foreign_;
          svc_.health().update([n](dds::HealthFields& f) { f.refused = n; });
          svc_.health().set_message("ignored " + std::to_string(foreign_) + " actuator states not from the gateway (last from '" +
                                    from.process + "')");
          continue;
        }
        *step = held_.header().step();
        return true;
      }
      if (steady_clock::now() >= deadline) return false;
    }
  }

  bool apply(std::uint64_t k, std::string* why) override {
    ActuatorStateData a;
    std::string reason;
    if (!convert::from_idl(held_, a, &reason)) {
      *why = "refused actuator state for step " + std::to_string(k) + ": " + reason;
      return false;
    }
    if (!plant_.step(a, &reason)) {
      *why = "actuator state for step " + std::to_string(k) + ": " + reason;
      return false;
    }
    return true;
  }

  void set_aside(std::uint64_t step, lockstep::Order why) override {
    ++aside_;
    const std::uint64_t n = aside_;
    svc_.health().update([n](dds::HealthFields& f) { f.set_aside = n; });
    svc_.health().set_message("set aside " + std::to_string(n) + " actuator states out of order (last: step " +
                              std::to_string(step) + ", " + lockstep::order_name(why) + ")");
  }

  // Which peer stopped the lockstep. A process that is stopped or hung also stops its
  // heartbeat (published from its own thread), so a peer silent on the heartbeat topic
  // is named first. Otherwise the command stream tells: no command for the step means
  // the controller, a command without an answer the gateway. (A controller stopped in
  // the middle of a write may have reached the plant's reader and not the gateway's:
  // the heartbeat settles that case.)
  std::string silent_peer(std::uint64_t k) override {
    // A state that Fast DDS never sent (its writer deadlocked, docs/fastdds.md#monitor-deadlock)
    // also goes unanswered: that is the plant's fault, said by the stall guard, not a peer's.
    ep_.state->probe();
    observe_commands();
    svc_.peer_table().poll();
    constexpr double kSilent_s = 1.5;  // three heartbeat periods
    std::vector<std::string> silent;
    for (Role r : {Role::kController, Role::kGateway})
      for (const auto& peer : svc_.peers_with(r))
        if (svc_.peer_table().silence_s(peer) > kSilent_s) silent.push_back(peer);
    if (silent.size() == 1) return silent.front();
    const bool no_command = !commanded_ || last_command_ < k;
    const auto blamed = svc_.peers_with(no_command ? Role::kController : Role::kGateway);
    return blamed.empty() ? (no_command ? "controller" : "gateway") : blamed.front();
  }

  bool interrupted() override {
    svc_.peer_table().poll();  // keeps each peer's last-heard time current while we wait
    return shutdown_requested();
  }
  lockstep::TimePoint now() override { return steady_clock::now(); }

 private:
  void observe_commands() {
    hil::ActuatorCommand cmd;
    dds::Origin from;
    while (ep_.commands->take(cmd, nanoseconds(0), &from))
      if (svc_.is_peer(from.process, Role::kController)) {
        last_command_ = std::max(last_command_, cmd.header().step());
        commanded_ = true;
      }
  }

  Plant& plant_;
  PlantService::Endpoints& ep_;
  dds::Service& svc_;
  hil::ActuatorState held_;
  std::uint64_t last_command_ = 0;
  bool commanded_ = false;
  std::uint64_t foreign_ = 0;
  std::uint64_t aside_ = 0;
};

}  // namespace

PlantService::PlantService(dds::Participant& p, Plant& plant, const RunConfig& run, std::vector<std::string> peers)
    : p_(p), plant_(plant), run_(run), peers_(std::move(peers)) {}

PlantService::~PlantService() = default;

int PlantService::run() {
  ep_ = std::make_unique<Endpoints>();
  ep_->state = p_.writer<hil::PlantState>();
  ep_->actuators = p_.reader<hil::ActuatorState>();
  ep_->commands = p_.reader<hil::ActuatorCommand>();
  if (run_.clock == ClockMode::kRealtime) ep_->clock = p_.writer<hil::SimClock>();
  dds::Service svc(p_, run_, peers_);
  // The clock starts step 0 only when every peer is matched both ways (matching is
  // one-sided in Fast DDS, docs/fastdds.md#one-sided-matching).
  int rc = svc.handshake(true);
  if (rc != 0) return rc;
  char what[64];
  std::snprintf(what, sizeof what, "ready: %ld steps of %g s, ", run_.steps(), run_.dt_s);
  svc.say(what + run_.clock_text() + (run_.follows_clock() ? " (the others follow hil/clock)" : ""));
  svc.health().set_state(ProcessState::kRunning);
  rc = run_.clock == ClockMode::kLockstep ? run_lockstep(svc) : run_realtime(svc);
  if (rc == 0) {
    // Every reader must have the final sample before we go.
    ep_->state->wait_acked(seconds(5));
    svc.health().set_state(ProcessState::kFinished);
    svc.say("done: " + std::to_string(run_.steps()) + " steps");
    // Leave once the peers have the finished heartbeat (with the run's figures).
    svc.health().flush(milliseconds(300));
  }
  return rc;
}

int PlantService::run_lockstep(dds::Service& svc) {
  LockstepPorts ports(plant_, *ep_, svc);
  lockstep::ClockSettings cs;
  cs.final_step = static_cast<std::uint64_t>(run_.steps());
  cs.step_timeout = duration_cast<lockstep::Duration>(duration<double>(run_.step_timeout_s));
  cs.dt_s = run_.dt_s;
  const lockstep::Result r = lockstep::run_clock(ports, cs);
  switch (r.end) {
    case lockstep::Result::End::kFinished: return 0;
    case lockstep::Result::End::kInterrupted: return cli::kInterrupted;
    default: return svc.fail(r.reason);
  }
}

int PlantService::run_realtime(dds::Service& svc) {
  svc.schedule_loop();
  auto& ep = *ep_;
  const long n = run_.steps();
  // A restarted plant continues its bench's steps (docs/interface.md#rejoin).
  if (const int rc = rejoin_running_bench(plant_, svc, *ep.actuators, static_cast<std::uint64_t>(n)); rc != 0) return rc;
  // run.time_scale: a step of dt_s takes dt_s / time_scale on the wall (0: no wait).
  Pacer pacer(run_.dt_s, run_.time_scale);
  // Torque-driven gimbals (plant.gimbal_input torque): the drives report the torque they
  // apply, the gimbal motion is the plant's own; hold the latest torque, zero until heard.
  const bool torque = plant_.params().gimbal_input == GimbalInput::kTorque;
  const Eigen::Index n_cmg = plant_.state().gimbal_angle.size();
  ActuatorStateData latest;
  latest.gimbal_rate = Eigen::VectorXd::Zero(n_cmg);
  if (torque) latest.gimbal_torque = Eigen::VectorXd::Zero(n_cmg);
  // Closed-loop latency: from writing state k to receiving the first actuator state that
  // answers step k (controller and gateway in between), both on CLOCK_REALTIME as the
  // reader stamps reception. The last kSent writes are remembered by step.
  constexpr std::size_t kSent = 4096;
  std::vector<std::pair<std::int64_t, std::int64_t>> sent(kSent, {-1, 0});  // step, ns
  std::int64_t answered = -1;
  dds::TimingHistogram latency;
  auto realtime_ns = [] {
    return std::chrono::duration_cast<nanoseconds>(system_clock::now().time_since_epoch()).count();
  };
  for (long k = static_cast<long>(plant_.state().step); k <= n; ++k) {
    PlantStateData s = plant_.state();
    s.final_sample = (k == n);
    sent[static_cast<std::size_t>(k) % kSent] = {k, realtime_ns()};
    // A write fails only if Fast DDS cannot take it (the realtime writers keep the last
    // samples and never wait for a reader); a step that never left is never silent.
    const SimClockData clock{s.step, s.t_s, run_.time_scale};
    if (std::string why; !ep.state->write(convert::to_idl(s, p_.name()), &why) ||
                         !ep.clock->write(convert::to_idl(clock, p_.name()), &why))
      return svc.fail(why);
    svc.health().set_step(static_cast<std::uint64_t>(k));
    if (s.final_sample) break;
    hil::ActuatorCommand cmd;
    while (ep.commands->take(cmd)) {
    }
    // Hold the latest actuator state; re-sync angles whenever a new one arrives.
    hil::ActuatorState m;
    dds::Origin from;
    bool fresh = false;
    while (ep.actuators->take(m, nanoseconds(0), &from)) {
      ActuatorStateData a;
      if (svc.is_peer(from.process, Role::kGateway) && convert::from_idl(m, a) &&
          (torque ? a.gimbal_torque.size() : a.gimbal_angle.size()) == n_cmg) {
        latest = a;
        fresh = true;
        const auto step = static_cast<std::int64_t>(a.step);
        const auto& w = sent[static_cast<std::size_t>(a.step) % kSent];
        if (step > answered && w.first == step && from.received_ns >= w.second) {
          answered = step;
          latency.add(static_cast<double>(from.received_ns - w.second) * 1e-9);
        }
      }
    }
    if (fresh) svc.health().update([&latency](dds::HealthFields& f) { f.latency = latency.stats(); });
    if (fresh && !torque) plant_.sync_actuators(latest.gimbal_angle, latest.stepper_angle);
    // Hold the latest rates over this step: the drives are where the last
    // measurement plus rate * dt puts them (exact for held rates).
    const PlantStateData& now = plant_.state();
    ActuatorStateData held = latest;
    held.step = now.step;
    if (!torque) held.gimbal_angle = now.gimbal_angle + latest.gimbal_rate * run_.dt_s;
    held.stepper_angle = now.stepper_angle + latest.stepper_rate * run_.dt_s;
    std::string why;
    if (!plant_.step(held, &why)) return svc.fail("realtime step " + std::to_string(k) + ": " + why);
    if (shutdown_requested()) return cli::kInterrupted;
    dds::pace(pacer, svc.health());
  }
  return 0;
}

}  // namespace hil::plant
