#include "hil/runner/figures.hpp"

#include "hil/config/config.hpp"
#include "hil/core/attitude.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

namespace hil::runner {

namespace {

constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;

using Fn = std::function<std::optional<double>(const Record&, const Summary&, double dt_s)>;

struct Entry {
  std::string unit;
  Fn fn;
};

/// Last time a flag was set (plus one step: the interval it covers ends there); 0 if never.
std::optional<double> until(const Record& r, double dt_s, bool ControllerStatusData::*flag) {
  double last = -1;
  for (const Row& row : r.rows)
    if (row.has_status && row.status.*flag) last = row.state.t_s;
  return last < 0 ? 0.0 : last + dt_s;
}

std::optional<double> manip_at(const Record& r, double t_s, bool use_R) {
  for (const Row& row : r.rows)
    if (row.has_status && row.state.t_s >= t_s - 1e-9)
      return use_R ? row.status.manipulability_R : row.status.manipulability_A;
  return std::nullopt;
}

const std::map<std::string, Entry>& registry() {
  static const std::map<std::string, Entry> reg = [] {
    std::map<std::string, Entry> m;
    const char* axes[3] = {"x", "y", "z"};
    const char* euler[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
      m[std::string("max_abs_omega_") + axes[i] + "_deg_s"] = {
          "deg/s", [i](const Record&, const Summary& s, double) { return std::optional<double>(s.max_abs_omega_deg_s[i]); }};
      m[std::string("final_") + euler[i] + "_error_deg"] = {
          "deg", [i](const Record&, const Summary& s, double) { return std::optional<double>(std::abs(s.final_euler_error_deg[i])); }};
      m[std::string("min_") + euler[i] + "_deg"] = {
          "deg", [i](const Record&, const Summary& s, double) { return std::optional<double>(s.min_euler_deg[i]); }};
      m[std::string("max_") + euler[i] + "_deg"] = {
          "deg", [i](const Record&, const Summary& s, double) { return std::optional<double>(s.max_euler_deg[i]); }};
    }
    for (int i = 0; i < kMaxCmgs; ++i)
      m["final_gimbal_" + std::to_string(i + 1) + "_deg"] = {
          "deg", [i](const Record&, const Summary& s, double) -> std::optional<double> {
            if (i >= s.final_gimbal_deg.size()) return std::nullopt;
            return s.final_gimbal_deg[i];
          }};
    auto summary_field = [](double Summary::*f, const char* unit) {
      return Entry{unit, [f](const Record&, const Summary& s, double) { return std::optional<double>(s.*f); }};
    };
    m["final_attitude_error_deg"] = summary_field(&Summary::final_attitude_error_deg, "deg");
    m["settle_1deg_s"] = summary_field(&Summary::settle_1deg_s, "s");
    m["final_theta_z_deg"] = summary_field(&Summary::final_theta_z_deg, "deg");
    m["min_manipulability_R"] = summary_field(&Summary::min_manipulability_R, "-");
    m["min_manipulability_R_t_s"] = summary_field(&Summary::min_manipulability_R_t_s, "s");
    m["min_manipulability_A"] = summary_field(&Summary::min_manipulability_A, "-");
    m["min_manipulability_A_t_s"] = summary_field(&Summary::min_manipulability_A_t_s, "s");
    m["final_manipulability_R"] = summary_field(&Summary::final_manipulability_R, "-");
    m["final_manipulability_A"] = summary_field(&Summary::final_manipulability_A, "-");
    m["initial_manipulability_R"] = {"-", [](const Record& r, const Summary&, double) { return manip_at(r, 0.0, true); }};
    m["initial_manipulability_A"] = {"-", [](const Record& r, const Summary&, double) { return manip_at(r, 0.0, false); }};
    m["gimbal_rate_saturated_until_s"] = {
        "s", [](const Record& r, const Summary&, double dt) { return until(r, dt, &ControllerStatusData::gimbal_rate_saturated); }};
    m["stepper_rate_saturated_until_s"] = {
        "s", [](const Record& r, const Summary&, double dt) { return until(r, dt, &ControllerStatusData::stepper_rate_saturated); }};
    // Largest relative change of any flywheel speed from its start value, in percent.
    m["max_wheel_deviation_pct"] = {"%", [](const Record& r, const Summary&, double) -> std::optional<double> {
      if (r.rows.empty() || r.rows.front().state.wheel_speed.size() == 0) return std::nullopt;
      const Eigen::VectorXd w0 = r.rows.front().state.wheel_speed;
      double worst = 0;
      for (const Row& row : r.rows) {
        if (row.state.wheel_speed.size() != w0.size()) continue;
        for (Eigen::Index i = 0; i < w0.size(); ++i)
          if (w0[i] != 0) worst = std::max(worst, std::abs(row.state.wheel_speed[i] / w0[i] - 1.0) * 100.0);
      }
      return worst;
    }};
    return m;
  }();
  return reg;
}

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> figure_names() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, e] : registry()) out.emplace_back(k, e.unit);
  return out;
}

std::optional<double> figure(const Record& r, const Eigen::Vector4d& target_q, double dt_s, const std::string& name) {
  auto it = registry().find(name);
  if (it == registry().end() || r.rows.empty()) return std::nullopt;
  const Summary s = summarize(r, target_q, dt_s);
  return it->second.fn(r, s, dt_s);
}

PaperCheck loadPaperCheck(const hil::config::Node& root) {
  PaperCheck pc;
  const auto ex = root.optional_child("expect");
  if (!ex.present()) return pc;
  pc.source = ex.text("source", "");
  for (const auto& f : ex.list("figures", 1, 100)) {
    Expectation e;
    e.figure = f.text("figure");
    e.paper = f.number("paper");
    e.tol = f.number("tol", {0.0, 1e9});
    e.note = f.text("note", "");
    if (!e.figure.empty() && !registry().count(e.figure)) {
      std::string known;
      for (const auto& [k, v] : registry())
        if (k.rfind("final_gimbal_", 0) != 0 || k == "final_gimbal_1_deg") known += (known.empty() ? "" : ", ") + k;
      f.fail("figure", "a known figure (" + known + ", final_gimbal_N_deg)", "'" + e.figure + "'");
    }
    pc.figures.push_back(e);
  }
  return pc;
}

std::vector<CheckRow> check(const PaperCheck& pc, const Record& r, const Eigen::Vector4d& target_q, double dt_s) {
  std::vector<CheckRow> rows;
  if (r.rows.empty()) return rows;
  const Summary s = summarize(r, target_q, dt_s);
  for (const auto& e : pc.figures) {
    CheckRow row;
    row.e = e;
    auto it = registry().find(e.figure);
    if (it != registry().end()) row.value = it->second.fn(r, s, dt_s);
    row.ok = row.value && std::isfinite(*row.value) && std::abs(*row.value - e.paper) <= e.tol;
    rows.push_back(row);
  }
  return rows;
}

std::string format_check(const PaperCheck& pc, const std::vector<CheckRow>& rows) {
  std::ostringstream o;
  int missed = 0;
  o << "Paper check" << (pc.source.empty() ? "" : " (" + pc.source + ")") << ":\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-32s %10s %10s %10s  %s\n", "figure", "paper", "this run", "tol", "verdict");
  o << line;
  for (const auto& r : rows) {
    if (!r.ok) ++missed;
    std::snprintf(line, sizeof line, "  %-32s %10s %10s %10s  %s%s\n", r.e.figure.c_str(), fmt(r.e.paper).c_str(),
                  r.value ? fmt(*r.value).c_str() : "n/a", ("+-" + fmt(r.e.tol)).c_str(), r.ok ? "ok" : "MISSED",
                  r.e.note.empty() ? "" : ("  " + r.e.note).c_str());
    o << line;
  }
  o << "  " << rows.size() - static_cast<std::size_t>(missed) << " of " << rows.size() << " figures within tolerance\n";
  return o.str();
}

}  // namespace hil::runner
