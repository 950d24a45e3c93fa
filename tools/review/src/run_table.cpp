#include "hil/review/run_table.hpp"

#include "hil/core/attitude.hpp"
#include "hil/recording/recording.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace hil::review {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// As tools/runner/src/record.cpp converts for timeseries.csv, so both give the same bits.
constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

std::optional<RunTable> load_csv(const std::string& file, RunTable t, std::string* why) {
  std::ifstream f(file);
  if (!f) {
    *why = file + ": cannot open";
    return std::nullopt;
  }
  std::string line;
  if (!std::getline(f, line) || line.empty()) {
    *why = file + ": empty (no header line)";
    return std::nullopt;
  }
  t.names = split_csv_line(line);
  if (t.names.size() < 2 || t.names[1] != "t_s") {
    *why = file + ": expected a timeseries.csv (header step,t_s,...), found '" + line.substr(0, 40) + "'";
    return std::nullopt;
  }
  t.cols.assign(t.names.size(), {});
  std::size_t n = 1;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    if (cells.size() != t.names.size()) {
      // A run killed mid-write leaves a partial last line: read up to it.
      t.note = file + ": line " + std::to_string(n) + " has " + std::to_string(cells.size()) + " cells, expected " +
               std::to_string(t.names.size()) + "; read up to line " + std::to_string(n - 1);
      break;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (cells[c].empty()) {
        t.cols[c].push_back(kNaN);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      t.cols[c].push_back(end && *end == '\0' ? v : kNaN);
    }
  }
  return t;
}

double number(const fields::Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&v)) return static_cast<double>(*u);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? 1.0 : 0.0;
  return kNaN;
}

/// The rows of one recorded topic by step (the last sample of a step wins).
struct ByStep {
  std::map<std::string, std::size_t> index;
  std::map<std::uint64_t, std::vector<fields::Value>> rows;
  double at(std::uint64_t step, const std::string& column) const {
    const auto r = rows.find(step);
    const auto c = index.find(column);
    if (r == rows.end() || c == index.end()) return kNaN;
    return number(r->second[c->second]);
  }
  bool present(std::uint64_t step) const { return rows.count(step) != 0; }
};

std::optional<ByStep> read_topic(const recording::Reader& r, const std::string& topic, std::string* note) {
  const auto* t = r.topic(topic);
  if (!t) return std::nullopt;
  ByStep b;
  for (std::size_t i = 0; i < t->columns.size(); ++i) b.index[t->columns[i].name] = i;
  const auto step = b.index.find("step");
  if (step == b.index.end()) return std::nullopt;
  const auto end = r.scan(*t, [&](const recording::Row& row) {
    const auto* k = std::get_if<std::uint64_t>(&row.values[step->second]);
    if (k) b.rows[*k] = row.values;
    return true;
  }, false);
  if (!end && note->empty()) *note = end.where;
  return b;
}

std::optional<RunTable> load_recording(const std::string& file, RunTable t, std::string* why) {
  std::unique_ptr<recording::Reader> r;
  try {
    r = std::make_unique<recording::Reader>(file);
  } catch (const recording::Error& e) {
    *why = e.what();
    return std::nullopt;
  }
  t.kind = "recording";
  t.meta = r->meta();
  const auto states = read_topic(*r, "hil/plant_state", &t.note);
  if (!states || states->rows.empty()) {
    *why = file + ": no hil/plant_state recorded: nothing to align by sim time";
    return std::nullopt;
  }
  const auto status = read_topic(*r, "hil/controller_status", &t.note);
  const auto act = read_topic(*r, "hil/actuator_state", &t.note);
  if (!r->damage().empty() && t.note.empty()) t.note = r->damage();
  const ByStep& s = *states;
  const auto first = s.rows.begin()->first;
  const long n = static_cast<long>(s.at(first, "gimbal_angle_rad_count"));
  std::vector<std::uint64_t> steps;
  for (const auto& [k, row] : s.rows) steps.push_back(k);
  auto column = [&](const std::string& name, auto&& f) {
    auto& c = t.add(name);
    c.reserve(steps.size());
    for (auto k : steps) c.push_back(f(k));
  };
  auto plant = [&](const std::string& name, const std::string& from, double scale) {
    column(name, [&, from, scale](std::uint64_t k) { return s.at(k, from) * scale; });
  };
  auto from = [&](const std::optional<ByStep>& b, const std::string& name, const std::string& col, double scale) {
    column(name, [&, col, scale](std::uint64_t k) { return b && b->present(k) ? b->at(k, col) * scale : kNaN; });
  };
  const char* xyz[] = {"x", "y", "z"};
  column("step", [](std::uint64_t k) { return static_cast<double>(k); });
  plant("t_s", "sim_time_s", 1.0);
  for (int i = 0; i < 4; ++i) plant("q" + std::to_string(i), "q_BN_" + std::to_string(i), 1.0);
  std::vector<Eigen::Vector3d> euler;
  for (auto k : steps) {
    const att::Quat q(s.at(k, "q_BN_0"), s.at(k, "q_BN_1"), s.at(k, "q_BN_2"), s.at(k, "q_BN_3"));
    euler.push_back(att::euler321(q) * kRad2Deg);
  }
  const char* angles[] = {"roll_deg", "pitch_deg", "yaw_deg"};
  for (int a = 0; a < 3; ++a) {
    auto& c = t.add(angles[a]);
    for (const auto& e : euler) c.push_back(e[a]);
  }
  for (int a = 0; a < 3; ++a) plant(std::string("omega_") + xyz[a] + "_deg_s", std::string("omega_B_rad_s_") + xyz[a], kRad2Deg);
  for (long i = 1; i <= n; ++i) plant("gimbal_" + std::to_string(i) + "_deg", "gimbal_angle_rad_" + std::to_string(i), kRad2Deg);
  for (long i = 1; i <= n; ++i)  // timeseries.csv writes 0 for a rate the sample lacks
    column("gimbal_rate_" + std::to_string(i) + "_deg_s", [&, i](std::uint64_t k) {
      const double v = s.at(k, "gimbal_rate_rad_s_" + std::to_string(i));
      return std::isnan(v) && s.at(k, "gimbal_rate_rad_s_count") < static_cast<double>(i) ? 0.0 : v * kRad2Deg;
    });
  plant("theta_z_deg", "stepper_angle_rad", kRad2Deg);
  plant("theta_z_rate_deg_s", "stepper_rate_rad_s", kRad2Deg);
  for (int a = 0; a < 3; ++a) plant(std::string("h_") + xyz[a] + "_Nms", std::string("h_cluster_B_Nms_") + xyz[a], 1.0);
  for (int a = 0; a < 3; ++a) from(status, std::string("torque_cmd_") + xyz[a] + "_Nm", std::string("torque_cmd_B_Nm_") + xyz[a], 1.0);
  from(status, "manipulability", "manipulability_R", 1.0);
  for (const char* c : {"manipulability_A", "sigma_min", "gimbal_rate_saturated", "stepper_rate_saturated"}) from(status, c, c, 1.0);
  for (int a = 0; a < 3; ++a)
    from(status, std::string("torque_request_") + xyz[a] + "_Nm", std::string("torque_request_B_Nm_") + xyz[a], 1.0);
  for (int a = 0; a < 3; ++a)
    from(status, std::string("torque_produced_") + xyz[a] + "_Nm", std::string("torque_produced_B_Nm_") + xyz[a], 1.0);
  for (int a = 0; a < 3; ++a)
    from(status, std::string("singular_direction_") + xyz[a], std::string("singular_direction_B_") + xyz[a], 1.0);
  for (const char* c : {"damping", "command_error_Nm", "has_reference", "reference_error_Nm"}) from(status, c, c, 1.0);
  for (long i = 1; i <= n; ++i)
    from(status, "gimbal_accel_cmd_" + std::to_string(i) + "_deg_s2", "gimbal_accel_cmd_rad_s2_" + std::to_string(i), kRad2Deg);
  for (long i = 1; i <= n; ++i)
    from(status, "gimbal_torque_cmd_" + std::to_string(i) + "_Nm", "gimbal_torque_cmd_Nm_" + std::to_string(i), 1.0);
  // The gateway's answer; none for the final step (timeseries.csv leaves it empty too).
  const std::uint64_t final_step = steps.back();
  const bool has_final = s.at(final_step, "final_sample") == 1.0;
  auto answer = [&](const std::string& name, const std::string& col) {
    column(name, [&, col](std::uint64_t k) {
      return (has_final && k == final_step) || !act || !act->present(k) ? kNaN : act->at(k, col);
    });
  };
  answer("safe", "safe");
  answer("fault_bits", "fault_bits");
  answer("commands_accepted", "commands_accepted");
  for (const char* c : {"not_finite", "wrong_size", "over_limit", "stale", "unexpected_source", "out_of_sequence"})
    answer(std::string("rejected_") + c, std::string("rejected_") + c);
  for (long i = 1; i <= n; ++i)
    answer("gimbal_torque_applied_" + std::to_string(i) + "_Nm", "gimbal_torque_Nm_" + std::to_string(i));
  // Not in timeseries.csv: the flywheel speeds (VSCMG, P1 Fig. 6).
  const long w = static_cast<long>(s.at(first, "wheel_speed_rad_s_count"));
  for (long i = 1; i <= w; ++i) plant("wheel_speed_" + std::to_string(i) + "_rad_s", "wheel_speed_rad_s_" + std::to_string(i), 1.0);
  return t;
}

bool is_sqlite(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  char head[16] = {0};
  f.read(head, sizeof head);
  return f.gcount() == 16 && std::string(head, 15) == "SQLite format 3";
}

}  // namespace

const std::vector<double>* RunTable::col(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return &cols[i];
  return nullptr;
}

bool RunTable::has(const std::string& name) const {
  const auto* c = col(name);
  if (!c) return false;
  for (double v : *c)
    if (!std::isnan(v)) return true;
  return false;
}

int RunTable::gimbals() const {
  int n = 0;
  while (col("gimbal_" + std::to_string(n + 1) + "_deg")) ++n;
  return n;
}

std::vector<double>& RunTable::add(const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return cols[i] = {};
  names.push_back(name);
  cols.emplace_back();
  return cols.back();
}

std::optional<RunTable> load_run(const std::string& path, std::string* why) {
  RunTable t;
  t.source = path;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    *why = path + ": no such file or directory";
    return std::nullopt;
  }
  if (fs::is_directory(path, ec)) {
    const std::string csv = (fs::path(path) / "timeseries.csv").string();
    if (!fs::exists(csv, ec)) {
      *why = path + ": no timeseries.csv (expected a run folder of hil run, a timeseries.csv or a recording)";
      return std::nullopt;
    }
    t.kind = "run folder";
    const std::string summary = (fs::path(path) / "summary.json").string();
    if (fs::exists(summary, ec)) t.summary_json = read_text(summary);
    const std::string check = (fs::path(path) / "paper_check.txt").string();
    if (fs::exists(check, ec)) t.paper_check = read_text(check);
    return load_csv(csv, t, why);
  }
  if (is_sqlite(path)) return load_recording(path, t, why);
  t.kind = "timeseries.csv";
  return load_csv(path, t, why);
}

}  // namespace hil::review
