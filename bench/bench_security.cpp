// hil-bench-security: what DDS-Security costs, in one run, as ratios to security off.
//
// Three settings: off (no keystore), signed (a lab keystore made with payloads of the
// command topics signed, `hil security init --protection sign`) and encrypted (the
// default, `--protection encrypt`); both keystores are made here with the lab's grants.
// 1. Round trip between two processes on loopback: this process writes a PlantState
//    (as the plant) and waits for the ActuatorCommand (as the controller, a child
//    process of this executable) that answers it; the two samples of a lockstep step.
//    p50, p99, max over --samples round trips after a warm-up.
// 2. Lockstep step cost: `hil run` of the shipped P1 scenario (three processes and hil
//    run's recorder) at 20 s and at 5 s simulated; the marginal cost of one step is the
//    difference of the wall times over the difference of the steps (start-up cancels).
//
// Usage: hil-bench-security [--samples N] [--bin DIR] [--domain N] (--help)
#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/lab_security.hpp"
#include "hil/dds/participant.hpp"
#include "hil/runner/process.hpp"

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

struct Setting {
  const char* name;
  std::string keystore;  // "" = off
};

hil::dds::DdsConfig config(int domain, const Setting& s, const std::string& identity) {
  hil::dds::DdsConfig c;
  c.domain_id = domain;
  c.partition = "bench-security";
  if (!s.keystore.empty()) {
    c.security.given = true;
    c.security.keystore = s.keystore;
    c.security.identity = identity;
  }
  return c;
}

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

hil::PlantState state(std::uint64_t k) {
  hil::PlantState s;
  s.header(hil::convert::header(k, 0.01 * static_cast<double>(k), "plant"));
  s.q_BN({1.0, 0.0, 0.0, 0.0});
  s.omega_B_rad_s({0.1, -0.2, 0.3});
  s.h_cluster_B_Nms({1.1, 0.07, 0.01});
  s.gimbal_angle_rad({-1.2, 0.1, 1.3, -0.02});
  s.gimbal_rate_rad_s({0.5, -0.1, 0.2, 0.01});
  s.wheel_speed_rad_s({600.0, 600.0, 600.0, 600.0});
  return s;
}

// The child: the controller side, answering every plant state with a command of its step.
int echo(int domain, const Setting& s, std::size_t n) {
  hil::dds::Participant p(config(domain, s, "controller"), {"controller", hil::dds::Role::kController});
  auto in = p.reader<hil::PlantState>(hil::dds::Qos::kStream);
  auto out = p.writer<hil::ActuatorCommand>(hil::dds::Qos::kStream);
  hil::ActuatorCommandData c;
  c.gimbal_rate_cmd = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  for (std::size_t i = 0; i < n; ++i) {
    hil::PlantState m;
    if (!in->take(m, std::chrono::seconds(30))) return hil::cli::kProcessFailed;
    c.step = m.header().step();
    out->write(hil::convert::to_idl(c, "controller"));
  }
  out->wait_acked(std::chrono::seconds(5));
  return 0;
}

struct Figures {
  double p50_us = 0, p99_us = 0, max_us = 0;
  bool ok = false;
};

Figures ping_pong(const std::string& self, int domain, const Setting& s, std::size_t n) {
  const std::size_t warm = 200;
  auto child = hil::runner::spawn({self, "--echo", s.name, "--keystore", s.keystore.empty() ? "-" : s.keystore, "--domain",
                                   std::to_string(domain), "--samples", std::to_string(n + warm)},
                                  "echo");
  Figures f;
  {
    hil::dds::Participant p(config(domain, s, "plant"), {"plant", hil::dds::Role::kPlant});
    auto out = p.writer<hil::PlantState>(hil::dds::Qos::kStream);
    auto in = p.reader<hil::ActuatorCommand>(hil::dds::Qos::kStream);
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while ((out->matched() < 1 || in->matched() < 1) && Clock::now() < deadline) ::usleep(1000);
    if (out->matched() < 1 || in->matched() < 1) {
      std::fprintf(stderr, "hil-bench-security: %s: the echo process never matched\n", s.name);
      hil::runner::poll(child);
      return f;
    }
    std::vector<double> rtt;
    for (std::size_t k = 0; k < n + warm; ++k) {
      const auto t0 = Clock::now();
      out->write(state(k));
      hil::ActuatorCommand m;
      do {
        if (!in->take(m, std::chrono::seconds(10))) {
          std::fprintf(stderr, "hil-bench-security: %s: no answer to sample %zu\n", s.name, k);
          return f;
        }
      } while (m.header().step() != k);
      if (k >= warm) rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    std::sort(rtt.begin(), rtt.end());
    f.p50_us = rtt[rtt.size() / 2];
    f.p99_us = rtt[std::min(rtt.size() - 1, rtt.size() * 99 / 100)];
    f.max_us = rtt.back();
    f.ok = true;
  }
  while (!hil::runner::poll(child)) ::usleep(10000);
  return f;
}

/// Wall time of `hil run` of the P1 scenario at `duration_s` with setting `s`, s; < 0 on failure.
double lockstep_run(const std::string& bin, const std::string& dir, int domain, const Setting& s, double duration_s) {
  std::ifstream in(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  char dur[64];
  std::snprintf(dur, sizeof dur, "duration_s: %g ", duration_s);
  const auto d = text.find("duration_s: 20.0 ");
  const auto t = text.find("  transport: loopback");
  if (d == std::string::npos || t == std::string::npos) return -1;
  text.replace(d, 17, dur);
  if (!s.keystore.empty()) text.insert(text.find("  transport: loopback") + 21, "\n  security: {keystore: " + s.keystore + "}");
  const std::string file = dir + "/" + s.name + ".yaml";
  std::ofstream(file) << text;
  const auto t0 = Clock::now();
  auto c = hil::runner::spawn({bin + "/hil", "run", file, "--domain", std::to_string(domain), "--out", dir + "/out-" + s.name,
                               "--no-check"},
                              "hil-run", dir + "/" + s.name + ".out", dir + "/" + s.name + ".err");
  while (!hil::runner::poll(c)) ::usleep(2000);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  fs::remove_all(dir + "/out-" + s.name);
  return c.status == 0 ? wall : -1;
}

int bench(const std::string& self, const std::string& bin, int domain, std::size_t n) {
  char tmpl[] = "/tmp/hil-bench-security-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  const std::vector<Setting> settings = {{"off", ""}, {"signed", dir + "/keys-signed"}, {"encrypted", dir + "/keys-encrypted"}};
  make_keystore(settings[1].keystore, hil::security::Protection::kSign);
  make_keystore(settings[2].keystore, hil::security::Protection::kEncrypt);

  std::printf("hil-bench-security: DDS-Security off, signed, encrypted; loopback (shared memory + UDP on 127.0.0.1), domain %d\n",
              domain);
  std::printf("\n1. round trip: PlantState out, ActuatorCommand back, two processes, %zu samples\n", n);
  std::printf("  %-10s %10s %10s %10s %12s %12s\n", "security", "p50 us", "p99 us", "max us", "p50 / off", "p99 / off");
  std::vector<Figures> rt;
  for (const auto& s : settings) {
    rt.push_back(ping_pong(self, domain, s, n));
    const auto& f = rt.back();
    if (!f.ok) return hil::cli::kProcessFailed;
    std::printf("  %-10s %10.0f %10.0f %10.0f %12.2f %12.2f\n", s.name, f.p50_us, f.p99_us, f.max_us, f.p50_us / rt[0].p50_us,
                f.p99_us / rt[0].p99_us);
  }
  std::printf("\n2. lockstep step cost: hil run of the P1 scenario (dt 10 ms) at 20 s and 5 s simulated\n");
  std::printf("  %-10s %10s %10s %14s %12s\n", "security", "20 s run", "5 s run", "us per step", "step / off");
  double off_step = 0;
  for (const auto& s : settings) {
    const double a = lockstep_run(bin, dir, domain, s, 20.0), b = lockstep_run(bin, dir, domain, s, 5.0);
    if (a < 0 || b < 0) {
      std::fprintf(stderr, "hil-bench-security: hil run with security %s failed (logs in %s)\n", s.name, dir.c_str());
      return hil::cli::kProcessFailed;
    }
    const double step_us = (a - b) / 1500.0 * 1e6;
    if (off_step == 0) off_step = step_us;
    std::printf("  %-10s %9.2fs %9.2fs %14.0f %12.2f\n", s.name, a, b, step_us, step_us / off_step);
  }
  fs::remove_all(dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 2000;
  int domain = 200 + static_cast<int>(::getpid() % 30);
  std::string bin = fs::path(argv[0]).parent_path().string(), echo_as, keystore;
  hil::cli::Program p("hil-bench-security", "hil-bench-security: round trip and lockstep step cost with DDS-Security off, signed, encrypted");
  p.app().add_option("--samples", n, "round trips per setting (default 2000)")->check(CLI::Range(100, 1000000));
  p.app().add_option("--bin", bin, "where hil, hil-plant, hil-controller, hil-gateway are (default: beside this)");
  p.app().add_option("--domain", domain, "DDS domain (default 200 + pid % 30)")->check(hil::cli::integer_in(0, 232));
  p.app().add_option("--echo", echo_as, "internal: be the answering process of a round-trip setting");
  p.app().add_option("--keystore", keystore, "internal: the keystore of --echo ('-' = off)");
  if (auto code = p.parse(argc, argv)) return *code;
  const std::string self = fs::canonical("/proc/self/exe").string();
  return hil::cli::guarded("hil-bench-security", [&] {
    if (!echo_as.empty()) return echo(domain, {"echo", keystore == "-" ? "" : keystore}, n);
    return bench(self, bin, domain, n);
  });
}
