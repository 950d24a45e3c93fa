#include "hil/convert/convert.hpp"

#include <chrono>
#include <cmath>
#include <vector>

namespace hil::convert {

namespace {

std::vector<double> vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
Eigen::VectorXd eig(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
template <std::size_t N>
std::array<double, N> arr(const Eigen::Matrix<double, static_cast<int>(N), 1>& v) {
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = v[static_cast<Eigen::Index>(i)];
  return a;
}
template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> eig(const std::array<double, N>& a) {
  Eigen::Matrix<double, static_cast<int>(N), 1> v;
  for (std::size_t i = 0; i < N; ++i) v[static_cast<Eigen::Index>(i)] = a[i];
  return v;
}

/// Collects the first reason a sample is refused.
struct Check {
  std::string* why;
  bool ok = true;
  void fail(const std::string& r) {
    if (ok && why) *why = r;
    ok = false;
  }
  void finite(double x, const char* field) {
    if (!std::isfinite(x)) fail(std::string(field) + " is not finite");
  }
  template <class Seq>
  void finite_all(const Seq& s, const char* field) {
    for (double x : s) finite(x, field);
  }
  void size(std::size_t n, std::size_t expected, const char* field) {
    if (n != expected)
      fail(std::string(field) + " has " + std::to_string(n) + " entries, expected " +
           std::to_string(expected));
  }
  /// Optional per-CMG sequences: empty, or at most kMaxCmgs entries.
  void at_most_cmgs(std::size_t n, const char* field) {
    if (n > static_cast<std::size_t>(kMaxCmgs))
      fail(std::string(field) + " has " + std::to_string(n) + " entries, expected at most " +
           std::to_string(kMaxCmgs));
  }
  void cmg_count(std::size_t n, const char* field) {
    if (n < 1 || n > static_cast<std::size_t>(kMaxCmgs))
      fail(std::string(field) + " has " + std::to_string(n) + " entries, expected 1.." +
           std::to_string(kMaxCmgs));
  }
};

}  // namespace

std::int64_t wall_time_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

SampleHeader header(std::uint64_t step, double t_s, const std::string& source) {
  SampleHeader h;
  h.step(step);
  h.sim_time_s(t_s);
  h.source_time_ns(wall_time_ns());
  set_bounded(h.source(), source);
  return h;
}

PlantState to_idl(const PlantStateData& s, const std::string& source) {
  PlantState m;
  m.header(header(s.step, s.t_s, source));
  m.q_BN(arr<4>(s.q_BN));
  m.omega_B_rad_s(arr<3>(s.omega_B));
  m.h_cluster_B_Nms(arr<3>(s.h_cluster_B));
  m.gimbal_angle_rad(vec(s.gimbal_angle));
  m.gimbal_rate_rad_s(vec(s.gimbal_rate));
  m.stepper_angle_rad(s.stepper_angle);
  m.stepper_rate_rad_s(s.stepper_rate);
  m.wheel_speed_rad_s(vec(s.wheel_speed));
  m.final_sample(s.final_sample);
  m.measured(s.measured);
  m.q_BN_meas(arr<4>(s.q_BN_meas));
  m.omega_B_meas_rad_s(arr<3>(s.omega_B_meas));
  return m;
}

bool from_idl(const PlantState& m, PlantStateData& out, std::string* why) {
  Check c{why};
  const std::size_t n = m.gimbal_angle_rad().size();
  c.cmg_count(n, "gimbal_angle_rad");
  c.size(m.gimbal_rate_rad_s().size(), n, "gimbal_rate_rad_s");
  c.size(m.wheel_speed_rad_s().size(), n, "wheel_speed_rad_s");
  c.finite(m.header().sim_time_s(), "header.sim_time_s");
  c.finite_all(m.q_BN(), "q_BN");
  c.finite_all(m.omega_B_rad_s(), "omega_B_rad_s");
  c.finite_all(m.h_cluster_B_Nms(), "h_cluster_B_Nms");
  c.finite_all(m.gimbal_angle_rad(), "gimbal_angle_rad");
  c.finite_all(m.gimbal_rate_rad_s(), "gimbal_rate_rad_s");
  c.finite(m.stepper_angle_rad(), "stepper_angle_rad");
  c.finite(m.stepper_rate_rad_s(), "stepper_rate_rad_s");
  c.finite_all(m.wheel_speed_rad_s(), "wheel_speed_rad_s");
  c.finite_all(m.q_BN_meas(), "q_BN_meas");
  c.finite_all(m.omega_B_meas_rad_s(), "omega_B_meas_rad_s");
  if (c.ok) {
    const double qn = eig<4>(m.q_BN()).norm();
    if (std::abs(qn - 1.0) > 1e-6) c.fail("q_BN is not a unit quaternion (|q| = " + std::to_string(qn) + ")");
  }
  if (!c.ok) return false;
  out.step = m.header().step();
  out.t_s = m.header().sim_time_s();
  out.q_BN = eig<4>(m.q_BN());
  out.omega_B = eig<3>(m.omega_B_rad_s());
  out.h_cluster_B = eig<3>(m.h_cluster_B_Nms());
  out.gimbal_angle = eig(m.gimbal_angle_rad());
  out.gimbal_rate = eig(m.gimbal_rate_rad_s());
  out.stepper_angle = m.stepper_angle_rad();
  out.stepper_rate = m.stepper_rate_rad_s();
  out.wheel_speed = eig(m.wheel_speed_rad_s());
  out.final_sample = m.final_sample();
  out.measured = m.measured();
  out.q_BN_meas = eig<4>(m.q_BN_meas());
  out.omega_B_meas = eig<3>(m.omega_B_meas_rad_s());
  return true;
}

ActuatorCommand to_idl(const ActuatorCommandData& c, const std::string& source) {
  ActuatorCommand m;
  m.header(header(c.step, c.t_s, source));
  m.gimbal_rate_cmd_rad_s(vec(c.gimbal_rate_cmd));
  m.stepper_rate_cmd_rad_s(c.stepper_rate_cmd);
  m.wheel_speed_cmd_rad_s(vec(c.wheel_speed_cmd));
  m.gimbal_torque_cmd_Nm(vec(c.gimbal_torque_cmd));
  return m;
}

ActuatorCommandData from_idl(const ActuatorCommand& m) {
  ActuatorCommandData c;
  c.step = m.header().step();
  c.t_s = m.header().sim_time_s();
  c.gimbal_rate_cmd = eig(m.gimbal_rate_cmd_rad_s());
  c.stepper_rate_cmd = m.stepper_rate_cmd_rad_s();
  c.wheel_speed_cmd = eig(m.wheel_speed_cmd_rad_s());
  c.gimbal_torque_cmd = eig(m.gimbal_torque_cmd_Nm());
  c.source = m.header().source().to_string();
  return c;
}

ActuatorState to_idl(const ActuatorStateData& s, const std::string& source) {
  ActuatorState m;
  m.header(header(s.step, s.t_s, source));
  m.gimbal_angle_rad(vec(s.gimbal_angle));
  m.gimbal_rate_rad_s(vec(s.gimbal_rate));
  m.stepper_angle_rad(s.stepper_angle);
  m.stepper_rate_rad_s(s.stepper_rate);
  m.stepper_microsteps(s.stepper_microsteps);
  m.wheel_speed_rad_s(vec(s.wheel_speed));
  m.fault_bits(s.fault_bits);
  m.safe(s.safe);
  m.commands_accepted(s.commands_accepted);
  RejectCounts r;
  r.not_finite(s.rejected[static_cast<int>(RejectReason::kNotFinite)]);
  r.wrong_size(s.rejected[static_cast<int>(RejectReason::kWrongSize)]);
  r.over_limit(s.rejected[static_cast<int>(RejectReason::kOverLimit)]);
  r.stale(s.rejected[static_cast<int>(RejectReason::kStale)]);
  r.unexpected_source(s.rejected[static_cast<int>(RejectReason::kUnexpectedSource)]);
  r.out_of_sequence(s.rejected[static_cast<int>(RejectReason::kOutOfSequence)]);
  m.rejected(r);
  set_bounded(m.safe_reason(), s.safe_reason);
  m.gimbal_torque_Nm(vec(s.gimbal_torque));
  return m;
}

bool from_idl(const ActuatorState& m, ActuatorStateData& out, std::string* why) {
  Check c{why};
  // N from the measured angles; torque-driven gimbals whose drives measure no motion
  // (sim) send no angles and rates, and then the applied torques give N.
  const std::size_t n_angle = m.gimbal_angle_rad().size();
  const std::size_t n_torque = m.gimbal_torque_Nm().size();
  const bool torque_only = n_angle == 0 && n_torque > 0;
  const std::size_t n = torque_only ? n_torque : n_angle;
  c.at_most_cmgs(n_torque, "gimbal_torque_Nm");
  if (torque_only)
    c.cmg_count(n, "gimbal_torque_Nm");
  else
    c.cmg_count(n, "gimbal_angle_rad");
  c.size(m.gimbal_rate_rad_s().size(), n_angle, "gimbal_rate_rad_s");
  if (n_torque != 0) c.size(n_torque, n, "gimbal_torque_Nm");
  if (!m.wheel_speed_rad_s().empty()) c.size(m.wheel_speed_rad_s().size(), n, "wheel_speed_rad_s");
  c.finite(m.header().sim_time_s(), "header.sim_time_s");
  c.finite_all(m.gimbal_angle_rad(), "gimbal_angle_rad");
  c.finite_all(m.gimbal_rate_rad_s(), "gimbal_rate_rad_s");
  c.finite(m.stepper_angle_rad(), "stepper_angle_rad");
  c.finite(m.stepper_rate_rad_s(), "stepper_rate_rad_s");
  c.finite_all(m.wheel_speed_rad_s(), "wheel_speed_rad_s");
  c.finite_all(m.gimbal_torque_Nm(), "gimbal_torque_Nm");
  if (!c.ok) return false;
  out.step = m.header().step();
  out.t_s = m.header().sim_time_s();
  out.gimbal_angle = eig(m.gimbal_angle_rad());
  out.gimbal_rate = eig(m.gimbal_rate_rad_s());
  out.stepper_angle = m.stepper_angle_rad();
  out.stepper_rate = m.stepper_rate_rad_s();
  out.stepper_microsteps = m.stepper_microsteps();
  out.wheel_speed = eig(m.wheel_speed_rad_s());
  out.gimbal_torque = eig(m.gimbal_torque_Nm());
  out.fault_bits = m.fault_bits();
  out.safe = m.safe();
  out.commands_accepted = m.commands_accepted();
  out.rejected[static_cast<int>(RejectReason::kNotFinite)] = m.rejected().not_finite();
  out.rejected[static_cast<int>(RejectReason::kWrongSize)] = m.rejected().wrong_size();
  out.rejected[static_cast<int>(RejectReason::kOverLimit)] = m.rejected().over_limit();
  out.rejected[static_cast<int>(RejectReason::kStale)] = m.rejected().stale();
  out.rejected[static_cast<int>(RejectReason::kUnexpectedSource)] = m.rejected().unexpected_source();
  out.rejected[static_cast<int>(RejectReason::kOutOfSequence)] = m.rejected().out_of_sequence();
  out.safe_reason = m.safe_reason().to_string();
  return true;
}

ControllerStatus to_idl(const ControllerStatusData& s, const std::string& source) {
  ControllerStatus m;
  m.header(header(s.step, s.t_s, source));
  m.torque_cmd_B_Nm(arr<3>(s.torque_cmd_B));
  m.attitude_error_B(arr<3>(s.attitude_error_B));
  m.manipulability_R(s.manipulability_R);
  m.manipulability_A(s.manipulability_A);
  m.sigma_min(s.sigma_min);
  m.torque_request_B_Nm(arr<3>(s.torque_request_B));
  m.torque_produced_B_Nm(arr<3>(s.torque_produced_B));
  m.singular_direction_B(arr<3>(s.singular_direction_B));
  m.damping(s.damping);
  m.command_error_Nm(s.command_error_Nm);
  m.has_reference(s.has_reference);
  m.reference_error_Nm(s.reference_error_Nm);
  m.gimbal_accel_cmd_rad_s2(vec(s.gimbal_accel_cmd));
  m.gimbal_torque_cmd_Nm(vec(s.gimbal_torque_cmd));
  m.gimbal_rate_saturated(s.gimbal_rate_saturated);
  m.stepper_rate_saturated(s.stepper_rate_saturated);
  m.stepper_angle_limited(s.stepper_angle_limited);
  m.damped_inverse(s.damped_inverse);
  m.invalid_state(s.invalid_state);
  return m;
}

bool from_idl(const ControllerStatus& m, ControllerStatusData& out, std::string* why) {
  // The older diagnostics (manipulability, sigma_min) may legitimately be non-finite and
  // pass as they are. The torque fields, damping, errors and gimbal-loop outputs feed
  // the paper figures, so a non-finite one (or a malformed per-CMG sequence) is refused.
  Check c{why};
  c.finite_all(m.torque_request_B_Nm(), "torque_request_B_Nm");
  c.finite_all(m.torque_produced_B_Nm(), "torque_produced_B_Nm");
  c.finite_all(m.singular_direction_B(), "singular_direction_B");
  c.finite(m.damping(), "damping");
  c.finite(m.command_error_Nm(), "command_error_Nm");
  c.finite(m.reference_error_Nm(), "reference_error_Nm");
  const auto& accel = m.gimbal_accel_cmd_rad_s2();
  const auto& torque = m.gimbal_torque_cmd_Nm();
  c.at_most_cmgs(accel.size(), "gimbal_accel_cmd_rad_s2");
  c.at_most_cmgs(torque.size(), "gimbal_torque_cmd_Nm");
  // Either may be empty (gimbal loop off); when both are filled they cover the same gimbals.
  if (!accel.empty() && !torque.empty()) c.size(torque.size(), accel.size(), "gimbal_torque_cmd_Nm");
  c.finite_all(accel, "gimbal_accel_cmd_rad_s2");
  c.finite_all(torque, "gimbal_torque_cmd_Nm");
  if (!c.ok) return false;
  out.step = m.header().step();
  out.t_s = m.header().sim_time_s();
  out.torque_cmd_B = eig<3>(m.torque_cmd_B_Nm());
  out.attitude_error_B = eig<3>(m.attitude_error_B());
  out.manipulability_R = m.manipulability_R();
  out.manipulability_A = m.manipulability_A();
  out.sigma_min = m.sigma_min();
  out.torque_request_B = eig<3>(m.torque_request_B_Nm());
  out.torque_produced_B = eig<3>(m.torque_produced_B_Nm());
  out.singular_direction_B = eig<3>(m.singular_direction_B());
  out.damping = m.damping();
  out.command_error_Nm = m.command_error_Nm();
  out.has_reference = m.has_reference();
  out.reference_error_Nm = m.reference_error_Nm();
  out.gimbal_accel_cmd = eig(accel);
  out.gimbal_torque_cmd = eig(torque);
  out.gimbal_rate_saturated = m.gimbal_rate_saturated();
  out.stepper_rate_saturated = m.stepper_rate_saturated();
  out.stepper_angle_limited = m.stepper_angle_limited();
  out.damped_inverse = m.damped_inverse();
  out.invalid_state = m.invalid_state();
  return true;
}

AttitudeTarget to_idl(const AttitudeTargetData& t, const std::string& source) {
  AttitudeTarget m;
  m.header(header(0, t.t_from_s, source));
  m.t_from_s(t.t_from_s);
  m.q_des(arr<4>(t.q_des));
  return m;
}

bool from_idl(const AttitudeTarget& m, AttitudeTargetData& out, std::string* why) {
  Check c{why};
  c.finite(m.t_from_s(), "t_from_s");
  c.finite_all(m.q_des(), "q_des");
  if (c.ok) {
    const double qn = eig<4>(m.q_des()).norm();
    if (std::abs(qn - 1.0) > 1e-6) c.fail("q_des is not a unit quaternion (|q| = " + std::to_string(qn) + ")");
  }
  if (!c.ok) return false;
  out.t_from_s = m.t_from_s();
  out.q_des = eig<4>(m.q_des());
  return true;
}

SimClock to_idl(const SimClockData& c, const std::string& source) {
  SimClock m;
  m.header(header(c.step, c.t_s, source));
  m.time_scale(c.time_scale);
  return m;
}

bool from_idl(const SimClock& m, SimClockData& out, std::string* why) {
  Check c{why};
  c.finite(m.header().sim_time_s(), "header.sim_time_s");
  c.finite(m.time_scale(), "time_scale");
  if (c.ok && m.time_scale() < 0) c.fail("time_scale is negative (" + std::to_string(m.time_scale()) + ")");
  if (!c.ok) return false;
  out.step = m.header().step();
  out.t_s = m.header().sim_time_s();
  out.time_scale = m.time_scale();
  return true;
}

}  // namespace hil::convert
