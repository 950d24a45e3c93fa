#include "hil/runner/output.hpp"

#include "json_fields.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hil::runner {

namespace fs = std::filesystem;

namespace {

nlohmann::ordered_json health_json(const BenchHealth& h) {
  nlohmann::ordered_json j;
  auto episodes = nlohmann::ordered_json::array();
  for (const auto& e : h.safe) {
    nlohmann::ordered_json x;
    x["from_s"] = e.from_s;
    x["to_s"] = e.to_s ? nlohmann::ordered_json(*e.to_s) : nlohmann::ordered_json(nullptr);
    x["reason"] = e.reason;
    episodes.push_back(x);
  }
  j["safe_episodes"] = episodes;
  auto faults = nlohmann::ordered_json::array();
  for (const auto& [bit, t] : h.first_fault_s) faults.push_back({{"fault", fault_bit_name(bit)}, {"first_s", t}});
  j["faults"] = faults;
  j["fault_bits"] = h.fault_bits;
  j["commands_accepted"] = h.accepted;
  nlohmann::ordered_json rej;
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i)
    rej[reject_reason_name(static_cast<RejectReason>(i))] = h.rejected[i];
  j["rejected"] = rej;
  j["actuator_states"] = h.actuator_states;
  j["lost_samples"] = h.lost;
  j["lost_detail"] = h.lost_detail;
  auto stalls = nlohmann::ordered_json::array();
  for (const auto& s : h.stalls)
    stalls.push_back({{"process", s.process}, {"from_s", s.from_s}, {"silent_s", s.silent_s}, {"to_end", s.to_end}});
  j["stalls"] = stalls;
  auto timing = nlohmann::ordered_json::array();
  auto dist = [](const TimeDistribution& d) -> nlohmann::ordered_json {
    if (!d.count) return nullptr;
    return {{"p50_s", d.p50_s}, {"p99_s", d.p99_s}, {"max_s", d.max_s}, {"count", d.count}};
  };
  for (const auto& t : h.timing)
    timing.push_back({{"process", t.process},
                      {"overruns", t.overruns},
                      {"missed_deadlines", t.missed_deadlines},
                      {"set_aside", t.set_aside},
                      {"refused", t.refused},
                      {"period", dist(t.period)},
                      {"closed_loop_latency", dist(t.latency)},
                      {"scheduling", t.scheduling}});
  j["timing"] = timing;
  if (h.stepping_s > 0)
    j["wall"] = {{"start_s", h.start_s}, {"stepping_s", h.stepping_s}, {"steps", h.steps},
                 {"steps_per_s", static_cast<double>(h.steps) / h.stepping_s}};
  return j;
}

}  // namespace

void write_summary_json(std::ostream& os, const Summary* s, const BenchHealth* h, const Verdict& v,
                        const std::string& scenario, const std::string& mode) {
  nlohmann::ordered_json j;
  j["scenario"] = scenario;
  j["mode"] = mode;
  if (s) j.update(summary_fields(*s));
  nlohmann::ordered_json verdict;
  verdict["status"] = v.status;
  verdict["complete"] = v.complete;
  verdict["reason"] = v.reason;
  verdict["exit_code"] = v.exit_code;
  j["verdict"] = verdict;
  if (h) j["health"] = health_json(*h);
  os << j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
}

std::unique_ptr<RunOutput> RunOutput::open(const std::string& dir, std::string* why) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    *why = dir + ": exists and is not a directory";
    return nullptr;
  }
  fs::create_directories(dir, ec);
  if (ec) {
    *why = dir + ": cannot create: " + ec.message();
    return nullptr;
  }
  // Writable now, not only in its permission bits (a read-only mount, a full disk).
  const std::string probe = (fs::path(dir) / ".hil-write-check").string();
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f || std::fputs("ok\n", f) < 0 || std::fflush(f) != 0) {
    const int e = errno;
    if (f) std::fclose(f);
    fs::remove(probe, ec);
    *why = dir + ": cannot write: " + std::strerror(e);
    return nullptr;
  }
  std::fclose(f);
  fs::remove(probe, ec);
  return std::unique_ptr<RunOutput>(new RunOutput(dir));
}

RunOutput::~RunOutput() {
  if (csv_) std::fclose(csv_);
}

bool RunOutput::put(std::FILE* f, const std::string& text, const std::string& name) {
  if (!error_.empty()) return false;
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size()) {
    error_ = (fs::path(dir_) / name).string() + ": " + std::strerror(errno) + " after " + std::to_string(rows_) +
             " rows (those are kept)";
    return false;
  }
  return true;
}

void RunOutput::begin(const std::string& scenario, const std::string& mode, const std::string& scenario_file) {
  scenario_ = scenario;
  mode_ = mode;
  scenario_file_ = scenario_file;
  write_summary(nullptr, nullptr, Verdict{});
  const std::string path = (fs::path(dir_) / "timeseries.csv").string();
  csv_ = std::fopen(path.c_str(), "w");
  if (!csv_) error_ = path + ": cannot write: " + std::strerror(errno);
}

void RunOutput::row(const Row& r) {
  if (!csv_ || !error_.empty()) return;
  std::ostringstream o;
  if (n_cmg_ < 0) {
    n_cmg_ = r.state.gimbal_angle.size();
    write_csv_header(o, n_cmg_);
  }
  write_csv_row(o, r, n_cmg_);
  if (!put(csv_, o.str(), "timeseries.csv")) return;
  ++rows_;
  if (++unflushed_ >= flush_every) flush();
}

void RunOutput::flush() {
  if (!csv_ || !error_.empty()) return;
  unflushed_ = 0;
  if (std::fflush(csv_) != 0)
    error_ = (fs::path(dir_) / "timeseries.csv").string() + ": " + std::strerror(errno) + " after " +
             std::to_string(rows_) + " rows (those are kept)";
}

void RunOutput::write_summary(const Summary* s, const BenchHealth* h, const Verdict& v) {
  // Written beside and renamed: a summary.json is always whole, never half-written.
  const std::string path = (fs::path(dir_) / "summary.json").string();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream js(tmp);
    write_summary_json(js, s, h, v, scenario_, mode_);
    js.flush();
    if (!js) {
      if (error_.empty()) error_ = path + ": cannot write: " + std::strerror(errno);
      return;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec && error_.empty()) error_ = path + ": cannot write: " + ec.message();
}

void RunOutput::finish(const Summary* s, const BenchHealth& h, const Verdict& v) {
  flush();
  if (csv_) {
    std::fclose(csv_);
    csv_ = nullptr;
  }
  write_summary(s, &h, v);
}

}  // namespace hil::runner
