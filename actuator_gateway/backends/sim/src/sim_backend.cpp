#include "hil/gateway/sim_backend.hpp"

#include "hil/config/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace hil::gateway {

namespace {

std::vector<GimbalDriveParams> all_drives(const GatewayParams& p) {
  std::vector<GimbalDriveParams> d;
  for (int i = 0; i < p.count; ++i) d.push_back(p.drive(i));
  return d;
}

// Started means: at or after a fault time that is set (>= 0).
bool active(double from_s, double t) { return from_s >= 0.0 && t >= from_s; }

}  // namespace

SimDriveBackend::SimDriveBackend(const GatewayParams& p)
    : p_(p),
      drives_(all_drives(p)),
      stepper_(p.stepper, p.stepper_angle_init),
      stepper_map_(p.stepper),
      torque_(p.gimbal_mode == GimbalMode::kTorque) {
  const Eigen::Index n = p.count;
  for (const auto& d : drives_) {
    maps_.emplace_back(d.map);
    servos_.emplace_back(d.accel_max, d.bandwidth_hz);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    wheels_.emplace_back(p.wheels.accel_max, 0.0);
    wheels_.back().set_rate(p.wheel_speed_nominal);
  }
  rate_cmd_ = p.gimbal_rate_init.size() == n ? p.gimbal_rate_init : Eigen::VectorXd::Zero(n);
  for (std::size_t i = 0; i < drives_.size(); ++i) servos_[i].set_rate(rate_cmd_(drives_[i].map.cmg));
  wheel_cmd_ = Eigen::VectorXd::Constant(n, p.wheel_speed_nominal);
  angle_ = p.gimbal_angle_init.size() == n ? p.gimbal_angle_init : Eigen::VectorXd::Zero(n);

  torque_cmd_ = Eigen::VectorXd::Zero(torque_ ? n : 0);
  if (torque_) {
    // No gimbal physics here in torque mode: nothing to measure (see the header).
    out_.gimbal_torque = torque_cmd_;
  } else {
    out_.gimbal_angle = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      const int c = drives_[i].map.cmg;
      out_.gimbal_angle(c) = maps_[i].measure(angle_(c));
    }
    out_.gimbal_rate = rate_cmd_;
  }
  out_.stepper_microsteps = stepper_.position();
  out_.stepper_pulses = stepper_.pulses();
  out_.stepper_angle = stepper_map_.angle(stepper_.position());
  out_.wheel_speed = Eigen::VectorXd::Constant(n, p.wheel_speed_nominal);
  out_.gimbal_measured.assign(static_cast<std::size_t>(n), true);
}

void SimDriveBackend::write(const DriveSetpoints& s) {
  // Anything malformed stops the drive it is meant for (the gateway never sends it).
  for (Eigen::Index c = 0; c < rate_cmd_.size(); ++c) {
    const double r = c < s.gimbal_rate.size() ? s.gimbal_rate(c) : 0.0;
    rate_cmd_(c) = std::isfinite(r) ? r : 0.0;
  }
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    const int c = drives_[i].map.cmg;
    rate_cmd_(c) = std::clamp(rate_cmd_(c), -drives_[i].rate_max, drives_[i].rate_max);
  }
  for (Eigen::Index c = 0; c < torque_cmd_.size(); ++c) {
    const double t = c < s.gimbal_torque.size() ? s.gimbal_torque(c) : 0.0;
    torque_cmd_(c) = std::isfinite(t) ? t : 0.0;
  }
  for (std::size_t i = 0; torque_ && i < drives_.size(); ++i) {
    const int c = drives_[i].map.cmg;
    torque_cmd_(c) = std::clamp(torque_cmd_(c), -drives_[i].torque_max, drives_[i].torque_max);
  }
  stepper_cmd_ = std::isfinite(s.stepper_rate) ? std::clamp(s.stepper_rate, -p_.stepper.rate_max, p_.stepper.rate_max)
                                               : 0.0;
  if (s.wheel_speed.size() == wheel_cmd_.size() && s.wheel_speed.allFinite())
    wheel_cmd_ = s.wheel_speed.cwiseMax(-p_.wheels.speed_max).cwiseMin(p_.wheels.speed_max);
}

void SimDriveBackend::cycle(double dt) {
  out_.stepper_limited = false;
  out_.error = false;
  out_.fault_bits = 0;
  out_.fault.clear();
  if (!std::isfinite(dt) || dt <= 0.0) {
    out_.gimbal_rate.setZero();
    out_.gimbal_torque.setZero();  // nothing applied over no time
    out_.stepper_rate = 0.0;
    return;
  }
  const SimFaults& f = sim_params(p_).faults;
  if (active(f.slip_from_s, t_)) stepper_.lose_steps(f.slip_every);
  if (active(f.error_from_s, t_) && !error_done_) {
    error_done_ = true;
    error_latched_ = f.error_code;
  }

  for (std::size_t i = 0; i < drives_.size(); ++i) {
    const int c = drives_[i].map.cmg;
    const double mean = torque_ ? 0.0 : servos_[i].step(rate_cmd_(c), dt);
    if (!torque_) angle_(c) += mean * dt;
    const bool silent = active(f.silent_from_s, t_) && static_cast<int>(i) == f.silent_drive;
    const bool frozen = active(f.freeze_from_s, t_) && static_cast<int>(i) == f.frozen_drive;
    out_.gimbal_measured[static_cast<std::size_t>(c)] = !silent;
    if (silent) {
      // It still moves on its last setpoint, but nothing comes back: the readout keeps
      // its last values and says so.
      out_.error = true;
      out_.fault_bits |= kFaultBackend;
      if (out_.fault.empty()) out_.fault = "gimbal drive " + std::to_string(i + 1) + " not answering";
      continue;
    }
    // Ideal amplifier: the setpoint is the torque over the whole cycle. No encoder is
    // read in torque mode, so a frozen one cannot show.
    if (torque_) {
      out_.gimbal_torque(c) = torque_cmd_(c);
      continue;
    }
    // A frozen encoder also freezes the velocity measured from it.
    if (frozen) {
      out_.gimbal_rate(c) = 0.0;
      continue;
    }
    out_.gimbal_rate(c) = mean;
    out_.gimbal_angle(c) = maps_[i].measure(angle_(c));
  }
  if (error_latched_) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(error_latched_));
    out_.fault_bits |= kFaultDriveError;
    if (out_.fault.empty()) out_.fault = "gimbal drive " + std::to_string(f.error_drive + 1) + ": drive fault, error code " + code;
  }
  for (Eigen::Index c = 0; c < wheel_cmd_.size(); ++c) {
    wheels_[static_cast<std::size_t>(c)].step(wheel_cmd_(c), dt);
    out_.wheel_speed(c) = wheels_[static_cast<std::size_t>(c)].rate();
  }

  out_.stepper_limited = stepper_.step(stepper_cmd_, dt);
  const double angle_start = out_.stepper_angle;
  out_.stepper_microsteps = stepper_.position();
  out_.stepper_pulses = stepper_.pulses();
  out_.stepper_angle = stepper_map_.angle(stepper_.position());
  // Exactly what the plant sees: the rate that carries the reported angle from start to end.
  out_.stepper_rate = (out_.stepper_angle - angle_start) / dt;
  t_ += dt;
}

namespace sim {

namespace {

using config::Visitor;

// A gimbal drive, 1-based in the file and 0-based inside.
void drive_key(Visitor& v, const char* key, int& drive, const char* meaning) {
  int one_based = drive + 1;
  v.integer(key, one_based, {1, static_cast<double>(kMaxCmgs)}, meaning);
  drive = one_based - 1;
}

void visit(Visitor& v, GatewayParams& p) {
  SimFaults& f = sim_params(p).faults;
  v.optional_section("faults", "injected drive faults at simulated time t_s (also in hil-drive-sim's drives)", [&] {
    v.number("silent_from_s", f.silent_from_s, {-1.0, 1e9}, "s", "from then on gimbal drive silent_drive does not answer; -1 = never");
    drive_key(v, "silent_drive", f.silent_drive, "the gimbal drive that falls silent");
    v.number("slip_from_s", f.slip_from_s, {-1.0, 1e9}, "s", "from then on the stepper loses one microstep in every slip_every; -1 = never");
    v.integer("slip_every", f.slip_every, {1, 1e6}, "one microstep lost in this many");
    v.number("freeze_from_s", f.freeze_from_s, {-1.0, 1e9}, "s", "from then on the encoder of frozen_drive holds its value; -1 = never");
    drive_key(v, "frozen_drive", f.frozen_drive, "the gimbal drive whose encoder freezes");
    v.number("error_from_s", f.error_from_s, {-1.0, 1e9}, "s", "then gimbal drive error_drive latches error_code until a fault reset; -1 = never");
    drive_key(v, "error_drive", f.error_drive, "the gimbal drive that faults");
    v.integer("error_code", f.error_code, {1, 65535}, "the CiA 402 error code it latches (0x7500: communication error)",
              config::Opt::hex_or_decimal());
  });
}

void check(const GatewayParams& p, std::vector<config::Issue>& out) {
  // A fault on a drive that does not exist would never happen: a test that cannot fail.
  const SimFaults& f = sim_params(p).faults;
  const std::pair<const char*, int> drives[] = {
      {"silent_drive", f.silent_drive}, {"frozen_drive", f.frozen_drive}, {"error_drive", f.error_drive}};
  for (const auto& [key, d] : drives)
    if (d < 0 || d >= p.count)
      out.push_back({"", std::string("gateway.sim.faults.") + key,
                     "a gimbal drive in [1, " + std::to_string(p.count) + "] (cluster.count)", std::to_string(d + 1)});
}

}  // namespace

BackendInfo backend() {
  return {kName, "the drives as software models, with injected faults for tests", visit, check,
          [](const GatewayParams& p) { return std::make_unique<SimDriveBackend>(p); }};
}

}  // namespace sim

}  // namespace hil::gateway
