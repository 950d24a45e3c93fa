// hil-bench-security: what DDS-Security costs, in one run, as ratios to security off.
//
// Four settings: off (no keystore) on loopback and on udp_loopback, signed (a lab keystore
// made with payloads of the command topics signed, `hil security init --protection sign`)
// and encrypted (the default, `--protection encrypt`); both keystores are made here with
// the lab's grants. Secured participants on loopback carry UDP only, so the ratios are to
// off on udp_loopback.
// 1. Round trip between two processes on loopback: this process writes a PlantState
//    (as the plant) and waits for the ActuatorCommand (as the controller, a child
//    process of this executable) that answers it; the two samples of a lockstep step.
//    p50, p99, max over --samples round trips after a warm-up.
// 2. Lockstep step cost: `hil run` of the shipped P1 scenario (three processes and hil
//    run's recorder), the wall time of its stepping phase (state 0 to the final state,
//    start-up and authentication excluded) per step, the fastest of three runs.
//
// Usage: hil-bench-security [--samples N] [--bin DIR] [--domain N] (--help)
#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/lab_security.hpp"
#include "hil/dds/participant.hpp"
#include "hil/runner/process.hpp"
#include "pingpong.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

void make_keystore(const std::string& dir, hil::security::Protection p) {
  hil::security::init(dir, hil::dds::lab_governance(p));
  for (int i = 0; i < hil::dds::kRoleCount; ++i) {
    const auto r = static_cast<hil::dds::Role>(i);
    hil::security::AddOptions a;
    a.role = hil::dds::role_name(r);
    a.name = a.role;
    a.grant = hil::dds::lab_grant(r);
    hil::security::add(dir, a);
  }
}

/// Wall time of one lockstep step of P1 with the link's keystore, us (the stepping phase
/// of hil run, start-up and authentication excluded; the fastest of three runs); < 0 on failure.
double step_cost_us(const std::string& bin, const std::string& dir, int domain, const hil::bench::Link& l) {
  std::vector<std::pair<std::string, std::string>> sec;
  std::string dds = "  transport: " + l.transport;
  if (!l.keystore.empty()) dds += "\n  security: {keystore: " + l.keystore + "}";
  if (dds != "  transport: loopback") sec.push_back({"  transport: loopback", dds});
  double best = 1e9;
  for (int rep = 0; rep < 3; ++rep) {
    int status = 0;
    std::string err;
    hil::bench::timed_run(bin, dir, l.name, domain, sec, {"--no-check"}, &status, &err);
    const double us = hil::bench::step_us(dir, l.name);
    if (status != 0 || us < 0) {
      std::fprintf(stderr, "hil-bench-security: hil run with security %s failed: %s\n", l.name.c_str(), err.c_str());
      return -1;
    }
    best = std::min(best, us);
  }
  return best;
}

}  // namespace

namespace {

int bench(const std::string& self, const std::string& bin, int domain, std::size_t n) {
  char tmpl[] = "/tmp/hil-bench-security-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  // A secured participant on loopback carries UDP only (docs/fastdds.md#security-handshake-stall),
  // so the ratios are to security off over UDP alone, the same transport; off on loopback
  // (shared memory + UDP) is shown beside it.
  const std::vector<hil::bench::Link> settings = {{"off", "loopback", ""},
                                                  {"off-udp", "udp_loopback", ""},
                                                  {"signed", "loopback", dir + "/keys-signed"},
                                                  {"encrypted", "loopback", dir + "/keys-encrypted"}};
  const std::size_t base = 1;
  make_keystore(settings[2].keystore, hil::security::Protection::kSign);
  make_keystore(settings[3].keystore, hil::security::Protection::kEncrypt);

  std::printf("hil-bench-security: DDS-Security off, signed, encrypted, domain %d\n", domain);
  std::printf("  off: loopback (shared memory + UDP on 127.0.0.1); off-udp: udp_loopback; signed and encrypted:\n"
              "  loopback, which with security carries UDP only. Ratios are to off-udp.\n");
  std::printf("\n1. round trip: PlantState out, ActuatorCommand back, two processes, %zu samples\n", n);
  std::printf("  %-10s %10s %10s %10s %12s %12s\n", "security", "p50 us", "p99 us", "max us", "p50 / base", "p99 / base");
  std::vector<hil::bench::RoundTrip> rt;
  for (const auto& s : settings) {
    rt.push_back(hil::bench::round_trip(self, domain, s, n));
    if (!rt.back().ok) return hil::cli::kProcessFailed;
  }
  for (std::size_t i = 0; i < settings.size(); ++i) {
    const auto& f = rt[i];
    std::printf("  %-10s %10.0f %10.0f %10.0f %12.2f %12.2f\n", settings[i].name.c_str(), f.p50_us, f.p99_us, f.max_us,
                f.p50_us / rt[base].p50_us, f.p99_us / rt[base].p99_us);
  }
  std::printf("\n2. lockstep step cost: hil run of the P1 scenario (2000 steps), stepping phase, fastest of 3\n");
  std::printf("  %-10s %14s %12s\n", "security", "us per step", "step / base");
  std::vector<double> steps;
  for (const auto& s : settings) {
    steps.push_back(step_cost_us(bin, dir, domain, s));
    if (steps.back() < 0) return hil::cli::kProcessFailed;
  }
  for (std::size_t i = 0; i < settings.size(); ++i)
    std::printf("  %-10s %14.0f %12.2f\n", settings[i].name.c_str(), steps[i], steps[i] / steps[base]);
  fs::remove_all(dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 2000;
  int domain = 200 + static_cast<int>(::getpid() % 30);
  std::string bin = fs::path(argv[0]).parent_path().string(), echo_as, keystore, transport = "loopback";
  hil::cli::Program p("hil-bench-security", "hil-bench-security: round trip and lockstep step cost with DDS-Security off, signed, encrypted");
  p.app().add_option("--samples", n, "round trips per setting (default 2000)")->check(CLI::Range(100, 1000000));
  p.app().add_option("--bin", bin, "where hil, hil-plant, hil-controller, hil-gateway are (default: beside this)");
  p.app().add_option("--domain", domain, "DDS domain (default 200 + pid % 30)")->check(hil::cli::integer_in(0, 232));
  p.app().add_option("--echo", echo_as, "internal: be the answering process of a round-trip setting");
  p.app().add_option("--keystore", keystore, "internal: the keystore of --echo ('-' = off)");
  p.app().add_option("--echo-transport", transport, "internal: the transport of --echo");
  if (auto code = p.parse(argc, argv)) return *code;
  const std::string self = fs::canonical("/proc/self/exe").string();
  return hil::cli::guarded("hil-bench-security", [&] {
    if (!echo_as.empty()) return hil::bench::echo(domain, {echo_as, transport, keystore == "-" ? "" : keystore}, n);
    return bench(self, bin, domain, n);
  });
}
