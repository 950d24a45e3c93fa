// Builds a plant, a controller and a gateway from code, runs a few lockstep steps of
// P1's roll, reads an installed scenario, and (with DDS) starts a participant on loopback.
// Exits 0 only if every part answered as it does inside the testbed.
#include "hil/config/config.hpp"
#include "hil/controller/controller.hpp"
#include "hil/core/attitude.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/lockstep.hpp"
#include "hil/plant/plant.hpp"
#include "hil/runner/scenario.hpp"
#ifdef CONSUMER_WITH_DDS
#include "hil/convert/convert.hpp"
#include "hil/dds/participant.hpp"
#include "test_domain.hpp"  // the tests' domain allocator (tests/support)
#endif

#include <cstdio>
#include <string>

int main() {
  const auto plant = hil::plant::make_plant(hil::plant::PlantParams{});
  hil::controller::ControllerParams cp;
  cp.targets = {hil::AttitudeTargetData{0.0, hil::att::from_axis_angle(Eigen::Vector3d::UnitX(), -90.0 * hil::att::kDeg)}};
  const auto controller = hil::controller::make_controller(cp);
  auto gateway = hil::gateway::make_gateway(hil::gateway::GatewayParams{});
  const double dt = 0.01;
  for (int k = 0; k < 10; ++k) {
    const hil::ActuatorCommandData cmd = controller->compute(plant->state());
    hil::ActuatorStateData a;
    std::string why;
    if (!hil::gateway::execute_lockstep(gateway, cmd, dt, a) || !plant->step(a, &why)) {
      std::fprintf(stderr, "consumer: step %d refused: %s\n", k, why.c_str());
      return 1;
    }
  }
  const auto& s = plant->state();
  if (s.step != 10 || !(s.omega_B.norm() > 0.0)) {
    std::fprintf(stderr, "consumer: after 10 steps: step %llu, |omega| %g\n",
                 static_cast<unsigned long long>(s.step), s.omega_B.norm());
    return 1;
  }
  std::printf("consumer: 10 steps, t %.2f s, omega_x %.6f rad/s\n", s.t_s, s.omega_B.x());

  const auto doc = hil::config::Document::parse("run:\n  dt_s: 0.01\n", "inline");
  if (doc.root().child("run").number("dt_s") != 0.01) return 1;
  const auto scenario = hil::runner::loadScenario(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  std::printf("consumer: installed scenario %s, %ld steps\n", scenario.run.name.c_str(), scenario.run.steps());

#ifdef CONSUMER_WITH_DDS
  hil::test::TestDomain domain;
  hil::dds::DdsConfig dds;  // loopback transport by default: nothing leaves the host
  dds.domain_id = domain.id();
  hil::dds::Participant participant(dds, {"plant-consumer", hil::dds::Role::kPlant});
  auto writer = participant.writer<hil::PlantState>(hil::dds::Qos::kStream);
  if (!writer->write(hil::convert::to_idl(s, "consumer"))) return 1;
  std::printf("consumer: DDS participant on domain %d (%s), wrote one plant state\n", dds.domain_id,
              dds.transport.c_str());
#endif
  return 0;
}
