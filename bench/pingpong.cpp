#include "pingpong.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/convert/convert.hpp"
#include "hil/dds/participant.hpp"
#include "hil/runner/process.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hil::bench {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

dds::DdsConfig config(int domain, const Link& l, const std::string& identity) {
  dds::DdsConfig c;
  c.domain_id = domain;
  c.partition = "bench-" + l.name;
  c.transport = l.transport;
  if (!l.keystore.empty()) {
    c.security.given = true;
    c.security.keystore = l.keystore;
    c.security.identity = identity;
  }
  return c;
}

hil::PlantState state(std::uint64_t k) {
  hil::PlantState s;
  s.header(convert::header(k, 0.01 * static_cast<double>(k), "plant"));
  s.q_BN({1.0, 0.0, 0.0, 0.0});
  s.omega_B_rad_s({0.1, -0.2, 0.3});
  s.h_cluster_B_Nms({1.1, 0.07, 0.01});
  s.gimbal_angle_rad({-1.2, 0.1, 1.3, -0.02});
  s.gimbal_rate_rad_s({0.5, -0.1, 0.2, 0.01});
  s.wheel_speed_rad_s({600.0, 600.0, 600.0, 600.0});
  return s;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::vector<std::string> echo_args(const Link& link, int domain, std::size_t n) {
  return {"--echo", link.name, "--echo-transport", link.transport, "--keystore", link.keystore.empty() ? "-" : link.keystore,
          "--domain", std::to_string(domain), "--samples", std::to_string(n)};
}

int echo(int domain, const Link& link, std::size_t n) {
  dds::Participant p(config(domain, link, "controller"), {"controller", dds::Role::kController});
  auto in = p.reader<hil::PlantState>(dds::Qos::kStream);
  auto out = p.writer<hil::ActuatorCommand>(dds::Qos::kStream);
  ActuatorCommandData c;
  c.gimbal_rate_cmd = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  for (std::size_t i = 0; i < n; ++i) {
    hil::PlantState m;
    if (!in->take(m, std::chrono::seconds(30))) return cli::kProcessFailed;
    c.step = m.header().step();
    out->write(convert::to_idl(c, "controller"));
  }
  out->wait_acked(std::chrono::seconds(5));
  return 0;
}

RoundTrip round_trip(const std::string& self, int domain, const Link& link, std::size_t n) {
  const std::size_t warm = 200;
  std::vector<std::string> argv = {self};
  for (const auto& a : echo_args(link, domain, n + warm)) argv.push_back(a);
  auto child = runner::spawn(argv, "echo");
  RoundTrip f;
  {
    dds::Participant p(config(domain, link, "plant"), {"plant", dds::Role::kPlant});
    auto out = p.writer<hil::PlantState>(dds::Qos::kStream);
    auto in = p.reader<hil::ActuatorCommand>(dds::Qos::kStream);
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while ((out->matched() < 1 || in->matched() < 1) && Clock::now() < deadline) ::usleep(1000);
    if (out->matched() < 1 || in->matched() < 1) {
      std::fprintf(stderr, "bench: %s: the echo process never matched\n", link.name.c_str());
      return f;
    }
    std::vector<double> rtt;
    for (std::size_t k = 0; k < n + warm; ++k) {
      const auto t0 = Clock::now();
      out->write(state(k));
      hil::ActuatorCommand m;
      do {
        if (!in->take(m, std::chrono::seconds(10))) {
          std::fprintf(stderr, "bench: %s: no answer to sample %zu\n", link.name.c_str(), k);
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
  while (!runner::poll(child)) ::usleep(10000);
  return f;
}

double timed_run(const std::string& bin, const std::string& dir, const std::string& tag, int domain,
                 const std::vector<std::pair<std::string, std::string>>& edits, const std::vector<std::string>& args,
                 int* status, std::string* err) {
  *status = -1;
  std::string text = read_text(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    if (at == std::string::npos) {
      if (err) *err = "the shipped scenario has no '" + from + "'";
      return 0;
    }
    text.replace(at, from.size(), to);
  }
  const std::string file = dir + "/" + tag + ".yaml";
  std::ofstream(file) << text;
  std::vector<std::string> argv = {bin + "/hil", "run", file, "--domain", std::to_string(domain), "--out", dir + "/" + tag};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto t0 = Clock::now();
  auto c = runner::spawn(argv, "hil-run", dir + "/" + tag + ".out", dir + "/" + tag + ".err");
  while (!runner::poll(c)) ::usleep(2000);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  *status = c.status;
  if (c.status != 0 && err) *err = read_text(dir + "/" + tag + ".err");
  return wall;
}

double step_us(const std::string& dir, const std::string& tag) {
  std::ifstream in(dir + "/" + tag + "/summary.json");
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("health") || !j["health"].contains("wall")) return -1;
  const auto& w = j["health"]["wall"];
  const double steps = w.value("steps", 0.0);
  return steps > 0 ? w.value("stepping_s", 0.0) / steps * 1e6 : -1;
}

}  // namespace hil::bench
