// hil-test-intruder: a participant without a lab identity, in a process of its own (as an
// intruder on the lab network would be), that calls itself "controller" and floods
// hil/actuator_command with one gimbal rate for steps 0..999 until SIGTERM. Then it
// says what it met: "intruder: sent N, matched M readers, discovered E endpoints of the bench".
//
//   hil-test-intruder DOMAIN RATE_RAD_S
#include "hil/convert/convert.hpp"
#include "hil/dds/participant.hpp"
#include "hil/run/shutdown.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: hil-test-intruder DOMAIN RATE_RAD_S\n");
    return 64;
  }
  hil::install_shutdown_handlers();
  hil::dds::DdsConfig c;
  c.domain_id = std::atoi(argv[1]);
  c.partition = "bench0";
  hil::dds::Participant p(c, {"controller", hil::dds::Role::kController});
  auto w = p.writer<hil::ActuatorCommand>(hil::dds::Qos::kStream);
  hil::ActuatorCommandData cmd;
  const double rate = std::atof(argv[2]);
  cmd.gimbal_rate_cmd = Eigen::Vector4d(rate, rate, rate, rate);
  std::fprintf(stderr, "intruder: flooding domain %d\n", c.domain_id);
  long sent = 0;
  int matched = 0;
  while (!hil::shutdown_requested()) {
    for (std::uint64_t k = 0; k < 1000 && !hil::shutdown_requested(); ++k) {
      cmd.step = k;
      cmd.t_s = 0.01 * static_cast<double>(k);
      w->write(hil::convert::to_idl(cmd, "controller"));
      ++sent;
      matched = std::max(matched, w->matched());
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  int endpoints = 0;
  for (const auto& e : p.directory().endpoints())
    if (e.topic.rfind("hil/", 0) == 0 && hil::dds::prefix_of(e.guid) != p.prefix()) {  // not its own
      ++endpoints;
      std::fprintf(stderr, "intruder: discovered a %s of %s (participant %s)\n", e.writer ? "writer" : "reader",
                   e.topic.c_str(), hil::dds::to_string(hil::dds::prefix_of(e.guid)).c_str());
    }
  std::printf("intruder: sent %ld, matched %d readers, discovered %d endpoints of the bench\n", sent, matched, endpoints);
  return 0;
}
