#include "hil/runner/record.hpp"

#include "json_fields.hpp"

#include "hil/core/attitude.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace hil::runner {

namespace {

constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string fixed(double x, int prec) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", prec, x);
  return buf;
}

// Euler-angle differences wrapped to [-180, 180) deg: a yaw of 179 deg against a target
// of -179 deg is 2 deg off, not 358.
Eigen::Vector3d wrapped_deg(const Eigen::Vector3d& d) {
  return d.unaryExpr([](double x) { return x - 360.0 * std::floor((x + 180.0) / 360.0); });
}

}  // namespace

Summary summarize(const Record& r, const Eigen::Vector4d& target_q, double dt_s) {
  Summary s;
  if (r.rows.empty()) return s;
  const Eigen::Vector3d target_euler = att::euler321(target_q) * kRad2Deg;
  s.steps = static_cast<long>(r.rows.size()) - 1;
  s.duration_s = r.rows.back().state.t_s;
  s.min_euler_deg.setConstant(std::numeric_limits<double>::infinity());
  s.max_euler_deg.setConstant(-std::numeric_limits<double>::infinity());
  s.min_manipulability_R = s.min_manipulability_A = std::numeric_limits<double>::infinity();
  double last_outside = -1;
  for (const Row& row : r.rows) {
    const auto& st = row.state;
    const Eigen::Vector3d e = att::euler321(st.q_BN) * kRad2Deg;
    s.min_euler_deg = s.min_euler_deg.cwiseMin(e);
    s.max_euler_deg = s.max_euler_deg.cwiseMax(e);
    s.max_abs_omega_deg_s = s.max_abs_omega_deg_s.cwiseMax(st.omega_B.cwiseAbs() * kRad2Deg);
    if (wrapped_deg(e - target_euler).cwiseAbs().maxCoeff() >= 1.0) last_outside = st.t_s;
    if (row.has_status) {
      if (row.status.manipulability_R < s.min_manipulability_R) {
        s.min_manipulability_R = row.status.manipulability_R;
        s.min_manipulability_R_t_s = st.t_s;
      }
      if (row.status.manipulability_A < s.min_manipulability_A) {
        s.min_manipulability_A = row.status.manipulability_A;
        s.min_manipulability_A_t_s = st.t_s;
      }
      if (row.status.gimbal_rate_saturated) s.gimbal_saturated_s += dt_s;
      if (row.status.stepper_rate_saturated) s.stepper_saturated_s += dt_s;
    }
  }
  const Row& last = r.rows.back();
  const Eigen::Vector4d qe = att::error(target_q, last.state.q_BN);
  s.final_attitude_error_deg = 2.0 * std::acos(std::min(1.0, std::abs(qe[0]))) * kRad2Deg;
  s.final_euler_error_deg = wrapped_deg(att::euler321(last.state.q_BN) * kRad2Deg - target_euler);
  // Inside from the first row on: settled at the start.
  if (last_outside < 0) s.settle_1deg_s = r.rows.front().state.t_s;
  else s.settle_1deg_s = last_outside < s.duration_s ? last_outside + dt_s : -1;
  s.final_gimbal_deg = last.state.gimbal_angle * kRad2Deg;
  s.final_theta_z_deg = last.state.stepper_angle * kRad2Deg;
  // In realtime the last state may have no answer yet: take the last status there is.
  for (auto it = r.rows.rbegin(); it != r.rows.rend(); ++it)
    if (it->has_status) {
      s.final_manipulability_R = it->status.manipulability_R;
      s.final_manipulability_A = it->status.manipulability_A;
      break;
    }
  return s;
}

void write_csv_header(std::ostream& os, long n) {
  os << "step,t_s,q0,q1,q2,q3,roll_deg,pitch_deg,yaw_deg,omega_x_deg_s,omega_y_deg_s,omega_z_deg_s";
  for (long i = 1; i <= n; ++i) os << ",gimbal_" << i << "_deg";
  for (long i = 1; i <= n; ++i) os << ",gimbal_rate_" << i << "_deg_s";
  os << ",theta_z_deg,theta_z_rate_deg_s,h_x_Nms,h_y_Nms,h_z_Nms"
        ",torque_cmd_x_Nm,torque_cmd_y_Nm,torque_cmd_z_Nm,manipulability,manipulability_A,sigma_min"
        ",gimbal_rate_saturated,stepper_rate_saturated"
        ",torque_request_x_Nm,torque_request_y_Nm,torque_request_z_Nm"
        ",torque_produced_x_Nm,torque_produced_y_Nm,torque_produced_z_Nm"
        ",singular_direction_x,singular_direction_y,singular_direction_z"
        ",damping,command_error_Nm,has_reference,reference_error_Nm";
  // Gimbal-loop outputs: N columns like the gimbal rates, so the header depends on N only;
  // a row without them (rate steering, no status) leaves the cells empty, not 0.
  for (long i = 1; i <= n; ++i) os << ",gimbal_accel_cmd_" << i << "_deg_s2";
  for (long i = 1; i <= n; ++i) os << ",gimbal_torque_cmd_" << i << "_Nm";
  // The bench's health over the step: the gateway's answer (empty for the final step).
  os << ",safe,fault_bits,commands_accepted";
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i)
    os << ",rejected_" << reject_reason_name(static_cast<RejectReason>(i));
  // What torque-driven gimbal drives applied over the step (beside what was commanded:
  // they differ where a command was rejected or the gateway was SAFE); empty for rate drives.
  for (long i = 1; i <= n; ++i) os << ",gimbal_torque_applied_" << i << "_Nm";
  os << '\n';
}

void write_csv_row(std::ostream& os, const Row& row, long n) {
  auto cells = [&os, n](const Eigen::VectorXd& v, double scale) {
    for (long i = 0; i < n; ++i) {
      os << ',';
      if (i < v.size()) os << g17(v[i] * scale);
    }
  };
  const auto& st = row.state;
  const Eigen::Vector3d e = att::euler321(st.q_BN) * kRad2Deg;
  os << st.step << ',' << g17(st.t_s);
  for (int i = 0; i < 4; ++i) os << ',' << g17(st.q_BN[i]);
  for (int i = 0; i < 3; ++i) os << ',' << g17(e[i]);
  for (int i = 0; i < 3; ++i) os << ',' << g17(st.omega_B[i] * kRad2Deg);
  for (long i = 0; i < n; ++i) os << ',' << g17(st.gimbal_angle[i] * kRad2Deg);
  for (long i = 0; i < n; ++i) os << ',' << g17(i < st.gimbal_rate.size() ? st.gimbal_rate[i] * kRad2Deg : 0.0);
  os << ',' << g17(st.stepper_angle * kRad2Deg) << ',' << g17(st.stepper_rate * kRad2Deg);
  for (int i = 0; i < 3; ++i) os << ',' << g17(st.h_cluster_B[i]);
  const auto& c = row.status;
  for (int i = 0; i < 3; ++i) os << ',' << g17(c.torque_cmd_B[i]);
  os << ',' << g17(c.manipulability_R) << ',' << g17(c.manipulability_A) << ',' << g17(c.sigma_min) << ','
     << (c.gimbal_rate_saturated ? 1 : 0) << ',' << (c.stepper_rate_saturated ? 1 : 0);
  for (int i = 0; i < 3; ++i) os << ',' << g17(c.torque_request_B[i]);
  for (int i = 0; i < 3; ++i) os << ',' << g17(c.torque_produced_B[i]);
  for (int i = 0; i < 3; ++i) os << ',' << g17(c.singular_direction_B[i]);
  os << ',' << g17(c.damping) << ',' << g17(c.command_error_Nm) << ',' << (c.has_reference ? 1 : 0) << ','
     << g17(c.reference_error_Nm);
  cells(c.gimbal_accel_cmd, kRad2Deg);
  cells(c.gimbal_torque_cmd, 1.0);
  if (row.has_act) {
    const auto& a = row.act;
    os << ',' << (a.safe ? 1 : 0) << ',' << a.fault_bits << ',' << a.commands_accepted;
    for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) os << ',' << a.rejected[i];
    cells(a.gimbal_torque, 1.0);
  } else {
    for (long i = 0; i < 3 + static_cast<int>(RejectReason::kCount) + n; ++i) os << ',';
  }
  os << '\n';
}

void write_csv(std::ostream& os, const Record& r) {
  const long n = r.rows.empty() ? 0 : r.rows.front().state.gimbal_angle.size();
  write_csv_header(os, n);
  for (const Row& row : r.rows) write_csv_row(os, row, n);
}

nlohmann::ordered_json summary_fields(const Summary& s) {
  // Full double precision; JSON has no inf or NaN, so a figure that does not exist (no
  // controller status) is written as null (nlohmann_json's rule for non-finite numbers).
  auto vec = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  nlohmann::ordered_json j;
  j["duration_s"] = s.duration_s;
  j["steps"] = s.steps;
  j["final_attitude_error_deg"] = s.final_attitude_error_deg;
  j["final_euler_error_deg"] = vec(s.final_euler_error_deg);
  j["min_euler_deg"] = vec(s.min_euler_deg);
  j["max_euler_deg"] = vec(s.max_euler_deg);
  j["settle_1deg_s"] = s.settle_1deg_s;
  j["max_abs_omega_deg_s"] = vec(s.max_abs_omega_deg_s);
  j["final_gimbal_deg"] = vec(s.final_gimbal_deg);
  j["final_theta_z_deg"] = s.final_theta_z_deg;
  j["min_manipulability_R"] = s.min_manipulability_R;
  j["min_manipulability_R_t_s"] = s.min_manipulability_R_t_s;
  j["min_manipulability_A"] = s.min_manipulability_A;
  j["min_manipulability_A_t_s"] = s.min_manipulability_A_t_s;
  j["final_manipulability_R"] = s.final_manipulability_R;
  j["final_manipulability_A"] = s.final_manipulability_A;
  j["gimbal_saturated_s"] = s.gimbal_saturated_s;
  j["stepper_saturated_s"] = s.stepper_saturated_s;
  return j;
}

void write_summary_json(std::ostream& os, const Summary& s, const std::string& scenario,
                        const std::string& mode) {
  nlohmann::ordered_json j;
  j["scenario"] = scenario;
  j["mode"] = mode;
  j.update(summary_fields(s));
  // A scenario name that is not UTF-8 is written with replacement characters, never refused.
  os << j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
}

std::string format_table(const Summary& s, const std::string& scenario, const std::string& mode) {
  std::ostringstream o;
  auto line = [&](const std::string& k, const std::string& v) {
    o << "  " << k << std::string(k.size() < 34 ? 34 - k.size() : 1, ' ') << v << "\n";
  };
  auto vec = [](const Eigen::VectorXd& v, int prec) {
    std::string out = "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fixed(v[i], prec);
    return out + "]";
  };
  o << "Result: " << scenario << " (" << mode << ", " << s.steps << " steps, " << fixed(s.duration_s, 2)
    << " s)\n";
  line("final attitude error", fixed(s.final_attitude_error_deg, 3) + " deg");
  line("final roll/pitch/yaw error", vec(s.final_euler_error_deg, 3) + " deg");
  line("roll range", "[" + fixed(s.min_euler_deg[0], 2) + ", " + fixed(s.max_euler_deg[0], 2) + "] deg");
  line("max pitch deviation", "[" + fixed(s.min_euler_deg[1], 3) + ", " + fixed(s.max_euler_deg[1], 3) + "] deg");
  line("max yaw deviation", "[" + fixed(s.min_euler_deg[2], 3) + ", " + fixed(s.max_euler_deg[2], 3) + "] deg");
  line("within 1 deg of target from", s.settle_1deg_s < 0 ? "never" : fixed(s.settle_1deg_s, 2) + " s");
  line("max |omega| x/y/z", vec(s.max_abs_omega_deg_s, 2) + " deg/s");
  line("final gimbal angles", vec(s.final_gimbal_deg, 2) + " deg");
  line("final theta_z", fixed(s.final_theta_z_deg, 3) + " deg");
  line("min manipulability (R)", fixed(s.min_manipulability_R, 4) + " at " + fixed(s.min_manipulability_R_t_s, 2) + " s");
  line("min manipulability (A)", fixed(s.min_manipulability_A, 4) + " at " + fixed(s.min_manipulability_A_t_s, 2) + " s");
  line("final manipulability (R / A)", fixed(s.final_manipulability_R, 4) + " / " + fixed(s.final_manipulability_A, 4));
  line("gimbal / stepper rate saturated", fixed(s.gimbal_saturated_s, 2) + " s / " + fixed(s.stepper_saturated_s, 2) + " s");
  return o.str();
}

}  // namespace hil::runner
