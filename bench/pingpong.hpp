// What the DDS benchmarks share: the raw round trip of the two samples of a lockstep
// step between two processes (this one as the plant, a child as the controller), and
// timed `hil run`s of the shipped P1 scenario.
#pragma once

#include "hil/run/dds_config.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace hil::bench {

struct RoundTrip {
  double p50_us = 0, p99_us = 0, max_us = 0;
  bool ok = false;
};

/// The participant settings of a measurement: transport and (optionally) a keystore.
struct Link {
  std::string name;       ///< for the tables: "shm", "udp", "signed", ...
  std::string transport;  ///< dds.transport: loopback | shm | udp_loopback
  std::string keystore;   ///< "" = security off
};

/// `n` round trips (after a warm-up): a PlantState written by this process, the
/// ActuatorCommand of its step written back by `self --echo ...` (the same executable,
/// which must call echo_main() for --echo). p50, p99, max.
RoundTrip round_trip(const std::string& self, int domain, const Link& link, std::size_t n);
/// The answering side; returns the exit code.
int echo(int domain, const Link& link, std::size_t n);
/// The child's command line arguments for `link` (parsed back by the bench's own CLI).
std::vector<std::string> echo_args(const Link& link, int domain, std::size_t n);

/// Wall time of `hil run` of scenarios/gcmg_roll90.yaml with `edits` (text replacements,
/// each must occur) and extra arguments, s, its output folder DIR/TAG; *status is its exit
/// code (-1 when the scenario could not be edited), its stderr in *err when not 0.
double timed_run(const std::string& bin, const std::string& dir, const std::string& tag, int domain,
                 const std::vector<std::pair<std::string, std::string>>& edits, const std::vector<std::string>& args,
                 int* status, std::string* err = nullptr);

/// From the summary.json of a distributed run in DIR/TAG: the wall time per step of its
/// stepping phase (state 0 to the final state; start-up excluded), us; < 0 when absent.
double step_us(const std::string& dir, const std::string& tag);

}  // namespace hil::bench
