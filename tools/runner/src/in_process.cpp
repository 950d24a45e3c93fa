#include "hil/runner/in_process.hpp"

#include "hil/gateway/backends.hpp"
#include "hil/gateway/lockstep.hpp"
#include "hil/lockstep/sequencer.hpp"

#include <stdexcept>
#include <string>

namespace hil::runner {

namespace {

// The lockstep clock's ports with the controller and the gateway called in place of the
// topics: publishing state k computes the command and the drives' answer at once.
class InProcessPorts final : public lockstep::ClockPorts {
 public:
  InProcessPorts(plant::Plant& plant, controller::Controller& ctrl, gateway::Gateway& gw, double dt, Record& rec,
                 const RowSink& sink)
      : plant_(plant), ctrl_(ctrl), gw_(gw), dt_(dt), rec_(rec), sink_(sink) {}

  bool publish(std::uint64_t, bool final, std::string*) override {
    Row row;
    row.state = plant_.state();
    row.state.final_sample = final;
    const ActuatorCommandData cmd = ctrl_.compute(row.state, &row.status);
    row.has_status = true;
    // A stale command would get no answer; the clock then names the gateway.
    if (!final) answered_ = gateway::execute_lockstep(gw_, cmd, dt_, answer_);
    row.act = answer_;
    row.has_act = !final && answered_;
    rec_.rows.push_back(row);
    if (sink_) sink_(row);
    return true;  // nothing to write: the three cores run in this process
  }
  bool receive(lockstep::TimePoint, std::uint64_t* step) override {
    if (!answered_) return false;
    answered_ = false;
    *step = answer_.step;
    return true;
  }
  bool apply(std::uint64_t k, std::string* why) override {
    // A refused state would leave the plant where it is while the run goes on, e.g. the
    // gateway's torque mode (no gimbal angles) with a plant that integrates gimbal rates.
    std::string reason;
    if (plant_.step(answer_, &reason)) return true;
    *why = "the plant refused the actuator state for step " + std::to_string(k) + ": " + reason;
    return false;
  }
  std::string silent_peer(std::uint64_t) override { return "gateway"; }
  bool interrupted() override { return false; }
  lockstep::TimePoint now() override { return lockstep::Clock_t::now(); }

 private:
  plant::Plant& plant_;
  controller::Controller& ctrl_;
  gateway::Gateway& gw_;
  double dt_;
  Record& rec_;
  const RowSink& sink_;
  ActuatorStateData answer_;
  bool answered_ = false;
};

}  // namespace

Record run_in_process(const Scenario& s, const RowSink& sink) {
  const auto plant = plant::make_plant(s.plant);
  const auto ctrl = controller::make_controller(s.controller);
  auto gw = gateway::make_gateway(s.gateway);
  Record rec;
  rec.rows.reserve(static_cast<std::size_t>(s.run.steps() + 1));
  InProcessPorts ports(*plant, *ctrl, gw, s.run.dt_s, rec, sink);
  lockstep::ClockSettings cs;
  cs.final_step = static_cast<std::uint64_t>(s.run.steps());
  cs.step_timeout = std::chrono::seconds(0);  // an answer is there at once or never
  cs.dt_s = s.run.dt_s;
  const lockstep::Result r = lockstep::run_clock(ports, cs);
  if (r.end != lockstep::Result::End::kFinished) throw InProcessFailure(r.reason, std::move(rec));
  return rec;
}

}  // namespace hil::runner
