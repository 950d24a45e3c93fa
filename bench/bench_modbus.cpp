// hil-bench-modbus: what one realtime gateway cycle costs on Modbus TCP, on this machine,
// in one run, against hil-drive-sim on 127.0.0.1 (realtime clock).
//
// 1. Raw round trip: one read of the statusword of drive 1 (function 3, one register):
//    p50, p99, max. The floor of every request.
// 2. The modbus backend's realtime cycle (ModbusDriveBackend::cycle: five drives, each
//    written its setpoint and read its feedback) for the P1 scenario (velocity drives) and
//    P2 example 1 (torque drives), with the CiA 402 objects at their index (the default
//    layout) and in the process-data layout of scenarios/p2_example1_modbus.yaml (the
//    feedback objects adjacent, as drives that map their PDOs onto registers have them),
//    each with functions 3/16 and with function 23 (gateway.modbus.read_write_multiple),
//    and with every drive on a server of its own (gateway.modbus.connections, polled in
//    turn and at once): requests per cycle, cycle p50, p99, max, the p50 against the raw
//    round trip's p50, and the highest gateway rate its p99 allows.
// 3. Drives with slower Modbus interfaces (each answer --reply-delay-us after its request,
//    500 us by default): the five on one server, then each a device of its own (one
//    hil-drive-sim per server), polled in turn and at once (parallel_connections); the
//    cycle against the one server's.
//
// Usage: hil-bench-modbus [--cycles N] [--port N] [--reply-delay-us N] [--bin DIR] (--help)
#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/config/config.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/modbus/modbus_backend.hpp"
#include "hil/gateway/params.hpp"
#include "hil/run/run_config.hpp"
#include "hil/runner/process.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Figures {
  double p50_us = 0, p99_us = 0, max_us = 0;
};

Figures figures(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) { return us[std::min(us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(us.size())))]; };
  return {at(0.5), at(0.99), us.back()};
}

// `base` as a realtime scenario on `port`, written to `file`: in the process-data layout of
// scenarios/p2_example1_modbus.yaml (the feedback objects adjacent from 0x5100) or with the
// objects at their index (the defaults), with or without function 23; `servers`: each
// drive on a server of its own (gateway.modbus.connections, ports port+1, port+2, ...),
// polled at once or in turn (`parallel`).
void scenario(const std::string& base, const std::string& file, int port, bool pdo, bool fc23, bool servers = false,
              bool parallel = true) {
  YAML::Node doc = YAML::LoadFile(base);
  doc["run"]["clock"] = "realtime";
  YAML::Node m = doc["gateway"]["modbus"];
  m["port"] = port;
  m["read_write_multiple"] = fc23;
  m["parallel_connections"] = parallel;
  // The drives' watchdog (10 gateway periods by default, 10 ms in P2) would trip on the
  // slowest cycles of the slow layouts; this measures the cycle, not the watchdog.
  m["drive_watchdog_s"] = 5.0;
  if (pdo)
    m["layout"] = YAML::Clone(
        YAML::LoadFile(std::string(HIL_SCENARIO_DIR) + "/p2_example1_modbus.yaml")["gateway"]["modbus"]["layout"]);
  else
    m.remove("layout");
  if (servers) {
    const YAML::Node g = doc["gateway"];
    std::vector<int> units;
    for (int i = 0; i < doc["cluster"]["count"].as<int>(); ++i) units.push_back(g["gimbal"]["unit_id"].as<int>(1) + i);
    units.push_back(g["stepper"]["unit_id"].as<int>(5));
    for (std::size_t i = 0; i < units.size(); ++i) {
      YAML::Node c;
      c["host"] = "127.0.0.1";
      c["port"] = port + 1 + static_cast<int>(i);
      c["units"].push_back(units[i]);
      m["connections"].push_back(c);
    }
  }
  std::ofstream(file) << doc << "\n";
}

hil::gateway::GatewayParams params_of(const std::string& file) {
  const auto doc = hil::config::Document::load(file);
  return hil::gateway::loadGatewayParams(doc.root(), hil::loadRunConfig(doc.root()));
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// hil-drive-sim on `file` (realtime), with `extra` arguments; false with its stderr printed
// when it does not listen.
bool start_drives(const std::string& bin, const std::string& file, const std::string& err, hil::runner::Child& c,
                  const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {bin + "/hil-drive-sim", "--config", file, "--clock", "realtime"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  c = hil::runner::spawn(argv, "hil-drive-sim", err + ".out", err);
  for (int i = 0; i < 500; ++i) {
    if (read_all(err).find("drives on 127.0.0.1") != std::string::npos) return true;
    if (hil::runner::poll(c)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::fprintf(stderr, "hil-bench-modbus: hil-drive-sim did not start on %s: %s\n", file.c_str(), read_all(err).c_str());
  return false;
}

using clk = std::chrono::steady_clock;
double us_since(clk::time_point t0) { return std::chrono::duration<double, std::micro>(clk::now() - t0).count(); }

struct Cycle {
  Figures f;
  double requests = 0;  // per cycle
  std::string fault;    // the first fault of a cycle, "" when none
};

Cycle cycles(const hil::gateway::GatewayParams& p, int n) {
  hil::gateway::modbus::ModbusDriveBackend b(p);
  hil::gateway::DriveSetpoints sp;
  const int count = p.count;
  if (p.gimbal_mode == hil::gateway::GimbalMode::kTorque) sp.gimbal_torque = Eigen::VectorXd::Constant(count, 1e-3);
  else sp.gimbal_rate = Eigen::VectorXd::Constant(count, 0.01);
  sp.stepper_rate = 0.01;
  const double dt = p.period_s > 0 ? p.period_s : 0.001;
  Cycle r;
  for (int i = 0; i < 20; ++i) {  // enable every drive first
    b.write(sp);
    b.cycle(dt);
  }
  const std::uint64_t before = b.requests();
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto t0 = clk::now();
    b.write(sp);
    b.cycle(dt);
    us.push_back(us_since(t0));
    if (r.fault.empty() && !b.read().fault.empty()) r.fault = b.read().fault;
  }
  r.requests = static_cast<double>(b.requests() - before) / n;
  r.f = figures(us);
  return r;
}

Figures raw_round_trip(const hil::gateway::GatewayParams& p, int n, std::string* why) {
  hil::gateway::modbus::ModbusTransport bus(hil::gateway::modbus_params(p));
  if (!bus.connect(why)) return {};
  std::vector<std::int64_t> v;
  std::vector<double> us;
  const int unit = p.drive(0).map.unit_id;
  for (int i = 0; i < n; ++i) {
    const auto t0 = clk::now();
    if (const auto r = bus.read(unit, {hil::cia402::obj::kStatusword}, v); !r) {
      *why = r.what;
      return {};
    }
    us.push_back(us_since(t0));
  }
  return figures(us);
}

int bench(const std::string& bin, int port, int n, long reply_delay_us) {
  char tmpl[] = "/tmp/hil-bench-modbus-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  std::printf("hil-bench-modbus: the modbus backend's realtime cycle on Modbus TCP 127.0.0.1 against hil-drive-sim "
              "(%ld CPUs), %d cycles each\n",
              ::sysconf(_SC_NPROCESSORS_ONLN), n);
  const std::string p1 = std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90_modbus.yaml";
  const std::string p2 = std::string(HIL_SCENARIO_DIR) + "/p2_example1_modbus.yaml";

  // 1. The raw round trip, on the P1 bench.
  const std::string raw_file = dir + "/raw.yaml";
  scenario(p1, raw_file, port, false, false);
  hil::runner::Child drives;
  if (!start_drives(bin, raw_file, dir + "/raw.err", drives)) return hil::cli::kProcessFailed;
  std::string why;
  const Figures raw = raw_round_trip(params_of(raw_file), n, &why);
  std::vector<hil::runner::Child> all = {drives};
  hil::runner::terminate_all(all);
  if (!why.empty()) {
    std::fprintf(stderr, "hil-bench-modbus: raw round trip failed: %s\n", why.c_str());
    return hil::cli::kProcessFailed;
  }
  std::printf("\n1. raw round trip (function 3, one register), %d requests\n", n);
  std::printf("  %10s %10s %10s\n", "p50 us", "p99 us", "max us");
  std::printf("  %10.0f %10.0f %10.0f\n", raw.p50_us, raw.p99_us, raw.max_us);

  std::printf("\n2. realtime gateway cycle, five drives\n");
  std::printf("  %-20s %-14s %-9s %7s %9s %8s %8s %8s %9s %9s\n", "scenario", "layout", "functions", "servers",
              "requests", "p50 us", "p99 us", "max us", "p50/raw", "max Hz");
  struct Case {
    const char* name;
    const std::string* base;
    bool pdo, fc23;
    bool servers = false;  // each drive on a server of its own
    bool parallel = true;  // those servers polled at once
  };
  const std::vector<Case> cases = {{"P1 velocity drives", &p1, false, false}, {"P1 velocity drives", &p1, false, true},
                                   {"P1 velocity drives", &p1, true, false},  {"P1 velocity drives", &p1, true, true},
                                   {"P2 torque drives", &p2, false, false},   {"P2 torque drives", &p2, false, true},
                                   {"P2 torque drives", &p2, true, false},    {"P2 torque drives", &p2, true, true},
                                   {"P2 torque drives", &p2, true, true, true, false},
                                   {"P2 torque drives", &p2, true, true, true, true}};
  int failed = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string file = dir + "/case" + std::to_string(i) + ".yaml";
    scenario(*c.base, file, port, c.pdo, c.fc23, c.servers, c.parallel);
    hil::runner::Child d;
    if (!start_drives(bin, file, file + ".err", d)) return hil::cli::kProcessFailed;
    const Cycle r = cycles(params_of(file), n);
    std::vector<hil::runner::Child> one = {d};
    hil::runner::terminate_all(one);
    std::printf("  %-20s %-14s %-9s %7s %9.1f %8.0f %8.0f %8.0f %8.1fx %9.0f\n", c.name, c.pdo ? "process data" : "index",
                c.fc23 ? "3/16/23" : "3/16", !c.servers ? "1" : c.parallel ? "5 once" : "5 turn", r.requests, r.f.p50_us,
                r.f.p99_us, r.f.max_us, r.f.p50_us / raw.p50_us, 1e6 / r.f.p99_us);
    if (!r.fault.empty()) {
      std::printf("    fault: %s\n", r.fault.c_str());
      ++failed;
    }
  }
  std::printf("\n  p50/raw: the cycle's median in raw round trips; max Hz: 1 / p99, the highest gateway rate "
              "(run.gateway_period_s) the cycle keeps at its p99; servers: 5 turn / 5 once, five polled in turn / at "
              "once\n");

  // 3. Slower drives: the five on one server, then five devices (one emulator each).
  const int slow_n = std::max(100, n / 5);
  std::printf("\n3. drives answering %ld us after each request, P2 torque drives, process data, 3/16/23, %d cycles\n",
              reply_delay_us, slow_n);
  std::printf("  %-34s %9s %8s %8s %8s %12s\n", "servers", "requests", "p50 us", "p99 us", "max us", "p50/one");
  struct Slow {
    const char* name;
    bool servers, parallel;
  };
  double one_p50 = 0;
  const std::string delay = std::to_string(reply_delay_us);
  for (const Slow& c : {Slow{"one, every drive on it", false, false}, Slow{"five devices, in turn", true, false},
                        Slow{"five devices, at once", true, true}}) {
    const std::string file = dir + "/slow-" + std::to_string(c.servers) + std::to_string(c.parallel) + ".yaml";
    scenario(p2, file, port, true, true, c.servers, c.parallel);
    std::vector<hil::runner::Child> emulators;
    // One emulator per server: a device's delay does not hold up another's answers. With
    // servers of their own, host:port has no drive and is never connected in realtime.
    for (int k = c.servers ? 1 : 0; k <= (c.servers ? 5 : 0); ++k) {
      hil::runner::Child d;
      std::vector<std::string> extra = {"--reply-delay-us", delay};
      if (c.servers) extra.insert(extra.end(), {"--connection", std::to_string(k)});
      if (!start_drives(bin, file, file + ".err" + std::to_string(k), d, extra)) {
        hil::runner::terminate_all(emulators);
        return hil::cli::kProcessFailed;
      }
      emulators.push_back(d);
    }
    const Cycle r = cycles(params_of(file), slow_n);
    hil::runner::terminate_all(emulators);
    if (!c.servers) one_p50 = r.f.p50_us;
    std::printf("  %-34s %9.1f %8.0f %8.0f %8.0f %11.2fx\n", c.name, r.requests, r.f.p50_us, r.f.p99_us, r.f.max_us,
                r.f.p50_us / one_p50);
    if (!r.fault.empty()) {
      std::printf("    fault: %s\n", r.fault.c_str());
      ++failed;
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (failed) {
    std::fprintf(stderr, "hil-bench-modbus: %d case(s) had drive faults (above): figures not valid\n", failed);
    return hil::cli::kProcessFailed;
  }
  return hil::cli::kDone;
}

}  // namespace

int main(int argc, char** argv) {
  int cycles_n = 5000, port = 15160;
  long reply_delay_us = 500;
  std::string bin;
  hil::cli::Program p("hil-bench-modbus",
                      "hil-bench-modbus: the modbus backend's realtime cycle against hil-drive-sim, on this machine");
  auto& app = p.app();
  app.add_option("--cycles", cycles_n, "cycles (and raw round trips) per case")->check(hil::cli::integer_in(100, 10000000));
  app.add_option("--port", port, "TCP port on 127.0.0.1 for hil-drive-sim")->check(hil::cli::integer_in(1, 65535));
  app.add_option("--reply-delay-us", reply_delay_us, "part 3: each emulated drive's answer this long after its request")
      ->check(hil::cli::integer_in(0, 100000));
  app.add_option("--bin", bin, "directory of hil-drive-sim (default: this program's)")->type_name("DIR");
  if (const auto exit = p.parse(argc, argv)) return *exit;
  if (bin.empty()) bin = fs::canonical("/proc/self/exe").parent_path().string();
  return bench(bin, port, cycles_n, reply_delay_us);
}
