#include "hil/runner/figures.hpp"

#include "hil/config/params.hpp"
#include "hil/core/attitude.hpp"
#include "hil/core/format.hpp"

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

/// Largest (or smallest) of `value` over the rows with a status for which it has one
/// (nullopt: the row does not count); nullopt when no row counts. A NaN is returned
/// as it is, so the check misses instead of skipping the row.
template <class F>
std::optional<double> over_status(const Record& r, bool largest, F value) {
  std::optional<double> best;
  for (const Row& row : r.rows) {
    if (!row.has_status) continue;
    const std::optional<double> x = value(row.status);
    if (!x) continue;
    if (std::isnan(*x)) return x;
    if (!best || (largest ? *x > *best : *x < *best)) best = x;
  }
  return best;
}

/// What the steering law was asked minus what the cluster produced (P2 Fig. 3-4).
Eigen::Vector3d torque_error(const ControllerStatusData& c) { return c.torque_request_B - c.torque_produced_B; }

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

    // Steering-law figures of P2 (request vs produced torque, SR vs SDA), from the status.
    auto status_max = [](auto value) {
      return [value](const Record& r, const Summary&, double) { return over_status(r, true, value); };
    };
    m["max_torque_error_Nm"] = {"N m", status_max([](const ControllerStatusData& c) -> std::optional<double> {
      return torque_error(c).norm();
    })};
    // Split along the singular direction u (P2 Fig. 3, second row): the part along u,
    // which the cluster cannot produce at a singularity, and the part orthogonal to it.
    m["max_torque_error_inplane_Nm"] = {"N m", status_max([](const ControllerStatusData& c) -> std::optional<double> {
      const Eigen::Vector3d& u = c.singular_direction_B;
      const Eigen::Vector3d e = torque_error(c);
      return (e - u * u.dot(e)).norm();  // |(I - u u^T) e|
    })};
    m["max_torque_error_singular_Nm"] = {"N m", status_max([](const ControllerStatusData& c) -> std::optional<double> {
      return std::abs(c.singular_direction_B.dot(torque_error(c)));
    })};
    // Smoothness of the produced torque (P2 example 2): sum of |L_p,k - L_p,k-1| over
    // consecutive status rows; 0 for a single one.
    m["torque_total_variation_Nm"] = {"N m", [](const Record& r, const Summary&, double) -> std::optional<double> {
      std::optional<double> sum;
      const Eigen::Vector3d* prev = nullptr;
      for (const Row& row : r.rows) {
        if (!row.has_status) continue;
        if (prev) *sum += (row.status.torque_produced_B - *prev).norm();
        else sum = 0.0;
        prev = &row.status.torque_produced_B;
      }
      return sum;
    }};
    // P2 eq. 80: SDA's command error never exceeds SR's for the same J and request.
    // Counts the rows where it does, beyond rounding; nullopt without a reference law.
    m["eq80_violations"] = {"-", [](const Record& r, const Summary&, double) -> std::optional<double> {
      std::optional<double> n;
      for (const Row& row : r.rows) {
        if (!row.has_status || !row.status.has_reference) continue;
        if (!n) n = 0.0;
        const ControllerStatusData& c = row.status;
        if (c.command_error_Nm > c.reference_error_Nm * (1 + 1e-9) + 1e-12) *n += 1;
      }
      return n;
    }};
    // Rows where the reference law is exact (error ~ 0) have no meaningful ratio.
    m["max_command_error_ratio_to_reference"] = {"-", status_max([](const ControllerStatusData& c) -> std::optional<double> {
      if (!c.has_reference || !(c.reference_error_Nm > 1e-12)) return std::nullopt;
      return c.command_error_Nm / c.reference_error_Nm;
    })};
    m["min_sigma_min"] = {"N m s", [](const Record& r, const Summary&, double) {
      return over_status(r, false, [](const ControllerStatusData& c) -> std::optional<double> { return c.sigma_min; });
    }};
    m["max_damping"] = {"(N m s)^2", status_max([](const ControllerStatusData& c) -> std::optional<double> {
      return c.damping;
    })};
    // Gimbal-axis torque of the gimbal loop (P2 eq. 57); rows without it do not count.
    m["max_gimbal_torque_Nm"] = {"N m", status_max([](const ControllerStatusData& c) -> std::optional<double> {
      if (c.gimbal_torque_cmd.size() == 0) return std::nullopt;
      return c.gimbal_torque_cmd.cwiseAbs().maxCoeff();
    })};
    return m;
  }();
  return reg;
}

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

/// Times are k * dt: a window edge written as a decimal may miss its row by rounding.
constexpr double kWindowSlack_s = 1e-9;

/// The rows of `r` inside `w`.
Record in_window(const Record& r, const Window& w) {
  Record out;
  for (const Row& row : r.rows)
    if (w.contains(row.state.t_s)) out.rows.push_back(row);
  return out;
}

/// A figure over the rows inside `w`, with their own summary; nullopt for no row.
std::optional<double> windowed(const Entry& e, const Record& r, const Eigen::Vector4d& target_q, double dt_s,
                               const Window& w) {
  if (!w.whole_run()) return windowed(e, in_window(r, w), target_q, dt_s, Window{});
  if (r.rows.empty()) return std::nullopt;
  return e.fn(r, summarize(r, target_q, dt_s), dt_s);
}

}  // namespace

bool Window::contains(double t_s) const {
  return (!from_s || t_s >= *from_s - kWindowSlack_s) && (!to_s || t_s <= *to_s + kWindowSlack_s);
}

std::string Window::label() const {
  if (whole_run()) return "";
  return "[" + (from_s ? fmt(*from_s) : std::string("start")) + ", " + (to_s ? fmt(*to_s) : std::string("end")) +
         "] s";
}

std::vector<std::pair<std::string, std::string>> figure_names() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [k, e] : registry()) out.emplace_back(k, e.unit);
  return out;
}

std::optional<double> figure(const Record& r, const Eigen::Vector4d& target_q, double dt_s, const std::string& name,
                             const Window& w) {
  auto it = registry().find(name);
  if (it == registry().end()) return std::nullopt;
  return windowed(it->second, r, target_q, dt_s, w);
}

void visit(config::Visitor& v, PaperCheck& pc) {
  using config::Opt;
  v.optional_section("expect", "the paper's figures this run should reproduce, checked by hil run", [&] {
    v.text("source", pc.source, "where the paper gives them (\"P1 section 5, Figures 7 and 8\")");
    v.list<Expectation>("figures", pc.figures, config::Size::between(1, 100), "the expected figures",
                        [&](Expectation& e) {
                          v.text("figure", e.figure, "a figure of the run by name (an unknown one is refused with the list)",
                                 Opt::req());
                          v.number("paper", e.paper, {}, "", "the paper's value, in the figure's unit", Opt::req());
                          v.number("tol", e.tol, {0.0, 1e9}, "", "accepted |this run - paper|", Opt::req());
                          v.text("note", e.note, "where the paper says it (\"Fig. 7c\")");
                          v.number("from_s", e.window.from_s, {0.0, 1e9}, "s",
                                   "window start: the figure of the rows from then on");
                          v.number("to_s", e.window.to_s, {0.0, 1e9}, "s", "window end: the rows up to then");
                        });
  });
}

std::vector<config::Issue> check(const PaperCheck& pc) {
  auto out = config::check(visit, pc);
  for (std::size_t i = 0; i < pc.figures.size(); ++i) {
    const Expectation& e = pc.figures[i];
    const std::string at = "expect.figures[" + std::to_string(i) + "].";
    if (e.window.from_s && e.window.to_s && *e.window.from_s > *e.window.to_s)
      out.push_back({"", at + "from_s", "a window start <= to_s (" + core::num(*e.window.to_s) + " s)",
                     core::num(*e.window.from_s) + " s"});
    if (!e.figure.empty() && !registry().count(e.figure)) {
      std::string known;
      for (const auto& [k, x] : registry())
        if (k.rfind("final_gimbal_", 0) != 0 || k == "final_gimbal_1_deg") known += (known.empty() ? "" : ", ") + k;
      out.push_back({"", at + "figure", "a known figure (" + known + ", final_gimbal_N_deg)", "'" + e.figure + "'"});
    }
  }
  return out;
}

PaperCheck loadPaperCheck(const hil::config::Node& root) {
  PaperCheck pc;
  config::read(root, visit, pc);
  config::record(root, check(pc));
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
    // The whole-run summary serves every expectation without a window.
    if (it != registry().end())
      row.value = e.window.whole_run() ? it->second.fn(r, s, dt_s) : windowed(it->second, r, target_q, dt_s, e.window);
    row.ok = row.value && std::isfinite(*row.value) && std::abs(*row.value - e.paper) <= e.tol;
    rows.push_back(row);
  }
  return rows;
}

std::string format_check(const PaperCheck& pc, const std::vector<CheckRow>& rows) {
  std::ostringstream o;
  int missed = 0;
  o << "Paper check" << (pc.source.empty() ? "" : " (" + pc.source + ")") << ":\n";
  // The figure column shows the window after the name; it widens for long labels.
  auto label = [](const Expectation& e) {
    return e.window.whole_run() ? e.figure : e.figure + " " + e.window.label();
  };
  int width = 32;
  for (const auto& r : rows) width = std::max(width, static_cast<int>(label(r.e).size()));
  char line[512];
  std::snprintf(line, sizeof line, "  %-*s %10s %10s %10s  %s\n", width, "figure", "paper", "this run", "tol", "verdict");
  o << line;
  for (const auto& r : rows) {
    if (!r.ok) ++missed;
    std::snprintf(line, sizeof line, "  %-*s %10s %10s %10s  %s%s\n", width, label(r.e).c_str(), fmt(r.e.paper).c_str(),
                  r.value ? fmt(*r.value).c_str() : "n/a", ("+-" + fmt(r.e.tol)).c_str(), r.ok ? "ok" : "MISSED",
                  r.e.note.empty() ? "" : ("  " + r.e.note).c_str());
    o << line;
  }
  o << "  " << rows.size() - static_cast<std::size_t>(missed) << " of " << rows.size() << " figures within tolerance\n";
  return o.str();
}

}  // namespace hil::runner
