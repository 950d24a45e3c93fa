#include "rejoin.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/config/params.hpp"
#include "hil/convert/convert.hpp"
#include "hil/run/shutdown.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

namespace hil::plant {

using namespace std::chrono;

namespace {
std::string degrees(double rad) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", rad / config::units::kDeg);
  return b;
}

std::string degrees(const Eigen::VectorXd& rad) {
  std::string s;
  for (Eigen::Index i = 0; i < rad.size(); ++i) s += (i ? ", " : "") + degrees(rad[i]);
  return "[" + s + "]";
}
}  // namespace

int rejoin_running_bench(Plant& plant, dds::Service& svc, dds::Reader<hil::ActuatorState>& actuators,
                         std::uint64_t final_step) {
  const auto gateways = svc.peers_with(dds::Role::kGateway);
  if (gateways.empty()) return 0;
  const std::string& gateway = gateways.front();
  svc.peer_table().poll();
  hil::Heartbeat hb;
  if (!svc.peer_table().get(gateway, hb) || hb.commands_accepted() == 0) return 0;

  // The newest state the gateway published: it publishes every period, SAFE or not.
  const auto deadline = steady_clock::now() + duration_cast<steady_clock::duration>(
                                                  duration<double>(svc.run().start_timeout_s));
  ActuatorStateData a;
  bool got = false;
  for (;;) {
    hil::ActuatorState m;
    dds::Origin from;
    const bool taken = actuators.take(m, got ? nanoseconds(0) : nanoseconds(milliseconds(10)), &from);
    if (taken) {
      ActuatorStateData s;
      if (svc.is_peer(from.process, dds::Role::kGateway) && convert::from_idl(m, s)) {
        a = s;
        got = true;
      }
      continue;
    }
    if (got) break;
    if (shutdown_requested()) return cli::kInterrupted;
    if (steady_clock::now() > deadline) {
      char b[64];
      std::snprintf(b, sizeof b, "%g s", svc.run().start_timeout_s);
      return svc.fail("rejoining a running bench (" + gateway + " has accepted " +
                      std::to_string(hb.commands_accepted()) + " commands): no actuator state from " + gateway +
                      " within " + b + " (run.start_timeout_s)");
    }
  }

  // After the newest step the bench has seen: the gateway's (it refuses commands not newer
  // than the one it executes) and the controller's (it answered the last states it got).
  std::uint64_t seen = a.step;
  for (const auto& controller : svc.peers_with(dds::Role::kController)) {
    hil::Heartbeat c;
    if (svc.peer_table().get(controller, c)) seen = std::max<std::uint64_t>(seen, c.last_step());
  }
  const std::uint64_t k = std::min<std::uint64_t>(seen + 1, final_step);
  plant.resume_at(k, a);
  const PlantStateData& s = plant.state();
  const bool angles = a.gimbal_angle.size() == s.gimbal_angle.size();
  const bool wheels = plant.params().cluster.type == core::ClusterType::kVscmg && a.wheel_speed.size() == s.wheel_speed.size();
  char head[128];
  std::snprintf(head, sizeof head, "rejoining a running bench at step %llu (t = %.2f s): ",
                static_cast<unsigned long long>(k), s.t_s);
  const std::string what = std::string(head) + "actuators from " + gateway + "'s state of step " +
                           std::to_string(a.step) + " (gimbals " + degrees(s.gimbal_angle) + " deg" +
                           (angles ? "" : " from the scenario: the drives report no angles") + ", stepper " +
                           degrees(s.stepper_angle) + " deg" + (wheels ? ", wheel speeds" : "") +
                           "), body from the scenario's initial conditions (spacecraft.q0, spacecraft.omega0_deg_s)";
  svc.say(what);
  svc.health().set_message(std::string(head) + "actuators from " + gateway + ", body from the scenario");
  return 0;
}

}  // namespace hil::plant
