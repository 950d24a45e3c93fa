// hil-bench-recorder: what recording costs, and whether the recorder keeps up.
//
// 1. Per sample, in this process: the recorder's path (decode the IDL sample into its
//    columns and serialize it, insert the row into the SQLite recording, commit every
//    500 samples as the recorder commits every 0.5 s at 1 kHz) against the raw write of
//    the same serialized bytes to a file (fwrite, fflush every 500), measured in the
//    same run; printed as ns per sample, samples/s and the ratio to the raw write.
// 2. Live: a realtime run at 1 kHz (the shipped P1 scenario with dt 1 ms) through the
//    three processes with `hil run --record`; per stream: samples recorded, their rate
//    against the plant's, samples lost (plant states: steps missing; commands: those the
//    gateway counted, accepted or rejected, that the recording lacks; statuses: fewer
//    than commands), and the recorder's own per-sample cost (from the recording's
//    metadata) against the raw write of the recorded bytes.
//
// Usage: hil-bench-recorder [--samples N] [--seconds S] [--bin DIR] [--no-live] (--help)
#include "hil/cli/exit_codes.hpp"
#include "hil/cli/program.hpp"
#include "hil/fields/fields.hpp"
#include "hil/recording/recording.hpp"
#include "hil/runner/process.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double ns_since(Clock::time_point t0, std::size_t n) {
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / static_cast<double>(n);
}

hil::PlantState sample(std::uint64_t k) {
  hil::PlantState s;
  hil::SampleHeader h;
  h.step(k);
  h.sim_time_s(static_cast<double>(k) * 1e-3);
  h.source_time_ns(static_cast<long long>(k) * 1000000);
  h.source("plant");
  s.header(h);
  const double t = static_cast<double>(k) * 1e-3;
  s.q_BN({std::cos(t), std::sin(t), 0.0, 0.0});
  s.omega_B_rad_s({0.1 * t, -0.2, 0.3});
  s.h_cluster_B_Nms({1.1, 0.07, 0.01});
  s.gimbal_angle_rad({-1.2 + t, 0.1, 1.3, -0.02});
  s.gimbal_rate_rad_s({0.5, -0.1, 0.2, 0.01});
  s.stepper_angle_rad(-t);
  s.stepper_rate_rad_s(-0.7);
  s.wheel_speed_rad_s({600.0, 600.0, 600.0, 600.0});
  return s;
}

/// Raw write of `bytes` rows to a file, fflush every `commit_every`: ns per sample.
double raw_write(const std::vector<std::vector<std::uint8_t>>& bytes, std::size_t commit_every, const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) return NAN;
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const std::uint32_t n = static_cast<std::uint32_t>(bytes[i].size());
    std::fwrite(&n, sizeof n, 1, f);
    std::fwrite(bytes[i].data(), 1, bytes[i].size(), f);
    if ((i + 1) % commit_every == 0) std::fflush(f);
  }
  std::fflush(f);
  const double ns = ns_since(t0, bytes.size());
  std::fclose(f);
  return ns;
}

std::string read_text(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string self_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

int run(std::size_t n, double seconds, const std::string& bin, bool live);

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 20000;
  double seconds = 5.0;
  std::string bin = self_dir();
  bool no_live = false;
  hil::cli::Program p("hil-bench-recorder",
                      "hil-bench-recorder: the recorder's cost per sample against a raw write, and a live 1 kHz run recorded");
  p.app().add_option("--samples", n, "samples for the per-sample figures (default 20000)")->check(CLI::Range(100, 10000000));
  p.app().add_option("--seconds", seconds, "length of the live 1 kHz run, s (default 5)")->check(CLI::Range(1.0, 600.0));
  p.app().add_option("--bin", bin, "where hil, hil-plant, hil-controller, hil-gateway are (default: beside this)");
  p.app().add_flag("--no-live", no_live, "the per-sample figures only");
  if (const auto exit = p.parse(argc, argv)) return *exit;
  return hil::cli::guarded("hil-bench-recorder", [&] { return run(n, seconds, bin, !no_live); });
}

namespace {

int run(std::size_t n, double seconds, const std::string& bin, bool live) {
  char tmpl[] = "/tmp/hil-bench-recorder-XXXXXX";
  if (!::mkdtemp(tmpl)) return hil::cli::kOutputIncomplete;
  const std::string dir = tmpl;
  const std::size_t commit_every = 500;

  // ---- 1. per sample, in this process
  std::vector<hil::PlantState> samples;
  for (std::size_t k = 0; k < n; ++k) samples.push_back(sample(k));
  std::vector<std::vector<std::uint8_t>> bytes;
  for (const auto& s : samples) bytes.push_back(hil::fields::serialize(s));
  const double raw_ns = raw_write(bytes, commit_every, dir + "/raw.bin");

  const auto* schema = hil::fields::schema("hil::PlantState");
  hil::recording::Writer w(dir + "/bench.db", {{"hil/plant_state", "hil::PlantState", schema->columns}}, {{"created_by", "hil-bench-recorder"}});
  // One row reused, as the recorder takes, decodes and hands on one sample at a time.
  hil::recording::Row one;
  one.writer = "plant";
  double decode_total = 0, insert_total = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto t0 = Clock::now();
    one.values = hil::fields::values(samples[k]);
    one.sample = hil::fields::serialize(samples[k]);
    const auto t1 = Clock::now();
    one.seq = static_cast<std::int64_t>(k + 1);
    one.receive_time_ns = static_cast<std::int64_t>(k);
    w.add(0, one);
    if ((k + 1) % commit_every == 0) w.commit();
    const auto t2 = Clock::now();
    decode_total += std::chrono::duration<double, std::nano>(t1 - t0).count();
    insert_total += std::chrono::duration<double, std::nano>(t2 - t1).count();
  }
  const auto t3 = Clock::now();
  w.commit();
  insert_total += std::chrono::duration<double, std::nano>(Clock::now() - t3).count();
  const double decode_ns = decode_total / static_cast<double>(n);
  const double insert_ns = insert_total / static_cast<double>(n);
  w.close();
  const double rec_ns = decode_ns + insert_ns;
  std::printf("hil-bench-recorder: hil::PlantState, %zu samples of %zu bytes, commit/flush every %zu\n", n, bytes[0].size(),
              commit_every);
  std::printf("  %-34s %10s %14s %10s\n", "", "ns/sample", "samples/s", "x raw");
  std::printf("  %-34s %10.0f %14.0f %10.2f\n", "raw write (fwrite, baseline)", raw_ns, 1e9 / raw_ns, 1.0);
  std::printf("  %-34s %10.0f %14.0f %10.2f\n", "decode (columns + serialize)", decode_ns, 1e9 / decode_ns, decode_ns / raw_ns);
  std::printf("  %-34s %10.0f %14.0f %10.2f\n", "insert (SQLite, WAL)", insert_ns, 1e9 / insert_ns, insert_ns / raw_ns);
  std::printf("  %-34s %10.0f %14.0f %10.2f\n", "recorder total", rec_ns, 1e9 / rec_ns, rec_ns / raw_ns);
  // Every topic of a 1 kHz run: 4 streams at 1 kHz plus heartbeats at 2 Hz per process.
  std::printf("  headroom at 1 kHz x 4 streams: %.0fx (samples/s the recorder sustains / 4000)\n", 1e9 / rec_ns / 4000.0);

  if (!live) {
    fs::remove_all(dir);
    return 0;
  }

  // ---- 2. live, 1 kHz realtime
  std::string text = read_text(std::string(HIL_SCENARIO_DIR) + "/gcmg_roll90.yaml");
  auto edit = [&text](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return at != std::string::npos;
  };
  char dur[64];
  std::snprintf(dur, sizeof dur, "duration_s: %g ", seconds);
  if (!edit("dt_s: 0.01 ", "dt_s: 0.001 ") || !edit("duration_s: 20.0 ", dur) || !edit("clock: lockstep ", "clock: realtime ")) {
    std::fprintf(stderr, "hil-bench-recorder: the shipped scenario changed: cannot set dt_s, duration_s, clock\n");
    return hil::cli::kConfigRefused;
  }
  std::ofstream(dir + "/rt1k.yaml") << text;
  const int domain = 200 + static_cast<int>(::getpid() % 30);
  auto c = hil::runner::spawn({bin + "/hil", "run", dir + "/rt1k.yaml", "--domain", std::to_string(domain), "--out",
                               dir + "/run", "--record", dir + "/run.db", "--no-check"},
                              "hil-run", dir + "/run.out", dir + "/run.err");
  while (!hil::runner::poll(c)) ::usleep(20000);
  if (!fs::exists(dir + "/run.db")) {
    std::fprintf(stderr, "hil-bench-recorder: hil run exited %d without a recording:\n%s", c.status, read_text(dir + "/run.err").c_str());
    return hil::cli::kProcessFailed;
  }
  hil::recording::Reader r(dir + "/run.db");
  std::printf("\nlive: realtime run at 1 kHz for %g s, hil run --record (exit %d)\n", seconds, c.status);
  std::int64_t steps = -1;
  if (const auto* t = r.topic("hil/plant_state"))
    r.scan(*t, [&](const hil::recording::Row& row) {
      steps = std::max<std::int64_t>(steps, static_cast<std::int64_t>(std::get<std::uint64_t>(row.values[0])));
      return true;
    }, false);
  std::printf("  plant steps published: %lld\n", static_cast<long long>(steps + 1));
  // The witness of the commands: the gateway's own count of the commands it received
  // (accepted + rejected, on its last answer). The controller publishes one status per
  // command. Plant states: every step from 0 on, so a missing step is a lost sample.
  long long gateway_received = -1;
  if (const auto* t = r.topic("hil/actuator_state")) {
    std::vector<std::size_t> cols;
    for (std::size_t i = 0; i < t->columns.size(); ++i)
      if (t->columns[i].name == "commands_accepted" || t->columns[i].name.rfind("rejected_", 0) == 0) cols.push_back(i);
    r.scan(*t, [&](const hil::recording::Row& row) {
      long long got = 0;
      for (auto i : cols)
        if (const auto* u = std::get_if<std::uint64_t>(&row.values[i])) got += static_cast<long long>(*u);
      gateway_received = std::max(gateway_received, got);
      return true;
    }, false);
  }
  long long commands = -1;
  std::printf("  %-24s %9s %12s %14s %14s\n", "topic", "recorded", "rate, Hz", "x plant rate", "lost");
  std::vector<std::vector<std::uint8_t>> recorded;
  double plant_rate = 0;
  for (const char* topic : {"hil/plant_state", "hil/actuator_command", "hil/actuator_state", "hil/controller_status"}) {
    const auto* t = r.topic(topic);
    if (!t) continue;
    std::int64_t rows_n = 0, first = 0, last = 0, prev_step = -1, gaps = 0;
    r.scan(*t, [&](const hil::recording::Row& row) {
      if (rows_n++ == 0) first = row.receive_time_ns;
      last = row.receive_time_ns;
      const auto k = static_cast<std::int64_t>(std::get<std::uint64_t>(row.values[0]));
      if (prev_step >= 0 && k > prev_step + 1) gaps += k - prev_step - 1;
      prev_step = k;
      recorded.push_back(row.sample);
      return true;
    });
    const double span = static_cast<double>(last - first) * 1e-9;
    const double rate = span > 0 ? static_cast<double>(rows_n - 1) / span : 0.0;
    if (plant_rate == 0) plant_rate = rate;
    std::string lost;
    const std::string name = topic;
    if (name == "hil/plant_state") lost = std::to_string(gaps) + " (steps missing)";
    else if (name == "hil/actuator_command") {
      commands = rows_n;
      lost = std::to_string(gateway_received - rows_n) + " (vs gateway)";
    } else if (name == "hil/controller_status") lost = std::to_string(commands - rows_n) + " (vs commands)";
    else lost = "- (own period)";
    std::printf("  %-24s %9lld %12.1f %14.3f %14s\n", topic, static_cast<long long>(rows_n), rate, rate / plant_rate,
                lost.c_str());
  }
  const double rec_decode = std::strtod(r.meta("decode_ns_per_sample", "nan").c_str(), nullptr);
  const double rec_insert = std::strtod(r.meta("insert_ns_per_sample", "nan").c_str(), nullptr);
  const double raw_live = raw_write(recorded, commit_every, dir + "/raw-live.bin");
  std::printf("  recorder per sample (its own figures): decode %.0f ns, insert %.0f ns; raw write of the same bytes %.0f ns:"
              " %.2f x raw\n",
              rec_decode, rec_insert, raw_live, (rec_decode + rec_insert) / raw_live);
  std::printf("  (lost: plant steps missing; commands the gateway counted and the recording lacks; statuses fewer than\n"
              "   commands. A realtime controller answers the newest state it has, so it may answer fewer steps than the\n"
              "   plant makes: that is the run's health (summary.json), not the recorder's loss)\n");
  fs::remove_all(dir);
  return 0;
}

}  // namespace
