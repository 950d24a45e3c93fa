#include "hil/gateway/gateway.hpp"

#include "hil/gateway/drive_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace hil::gateway {

namespace {

GatewayParams checked(const GatewayParams& p) {
  config::refuse("hil::gateway::Gateway", checkGatewayParams(p));
  return p;
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(4);
  o << v;
  return o.str();
}

// Faults of the drives that must bring the gateway to SAFE.
constexpr std::uint32_t kBackendCauses =
    kFaultBackend | kFaultDriveError | kFaultStepperLimit | kFaultStepperSlip | kFaultEncoderFrozen;

}  // namespace

Gateway::Gateway(const GatewayParams& p, std::unique_ptr<DriveBackend> backend)
    : p_(checked(p)), backend_(std::move(backend)) {
  if (!backend_) throw std::invalid_argument("hil::gateway::Gateway: no drive backend");
  if (p_.gimbal_angle_init.size() == 0) p_.gimbal_angle_init = Eigen::VectorXd::Zero(p_.count);
  for (int i = 0; i < p_.count; ++i) drives_.push_back(p_.drive(i));
  active_.gimbal_rate_cmd = Eigen::VectorXd::Zero(p_.count);
  if (torque_mode()) active_.gimbal_torque_cmd = Eigen::VectorXd::Zero(p_.count);
  setpoint_ = Eigen::VectorXd::Zero(p_.count);
  unseen_ = Eigen::VectorXd::Zero(p_.count);
  const DriveReadout& r = backend_->read();
  last_.gimbal_angle = r.gimbal_angle;
  last_.gimbal_rate = r.gimbal_rate;
  last_.stepper_angle = r.stepper_angle;
  last_.stepper_rate = r.stepper_rate;
  last_.stepper_microsteps = r.stepper_microsteps;
  last_.wheel_speed = r.wheel_speed;
  if (torque_mode()) last_.gimbal_torque = r.gimbal_torque;
  last_angle_ = r.gimbal_angle;
  seen_.resize(drives_.size() + 1);
  for (const auto& d : drives_) quantum_.push_back(DriveMap(d.map).angle_quantum());
  quantum_.push_back(StepperMap(p_.stepper).microstep_angle());
  check_jumps(r, 0.0, std::numeric_limits<double>::quiet_NaN());  // what the drives report at start
  // A bus that failed while opening reports it in its first readout.
  if (r.error || (r.fault_bits & kBackendCauses)) {
    enter_safe(r.fault_bits ? r.fault_bits & kBackendCauses : kFaultBackend, r.fault);
    backend_clean_ = false;
  }
}

void Gateway::arm(double now_s) {
  // The watchdog starts counting at the first contact, not at construction: the
  // caller's clock is only known from then on.
  if (!armed_ && std::isfinite(now_s)) {
    armed_ = true;
    last_accept_s_ = now_s;
    clean_since_s_ = now_s;
    released_s_ = now_s;
    last_reset_s_ = -std::numeric_limits<double>::infinity();
  }
}

void Gateway::enter_safe(std::uint32_t cause, const std::string& reason) {
  if (!safe_) safe_reason_ = reason;  // the first cause is the one named
  safe_ = true;
  causes_ |= cause;
  rearm_ = false;
}

void Gateway::emergency_stop(bool engaged, const std::string& reason, double now_s) {
  arm(now_s);
  if (engaged) {
    estop_ = true;
    enter_safe(kFaultEstop, "emergency stop" + (reason.empty() ? std::string() : ": " + reason));
  } else {
    // The hold-off counts from the release, as from any other cause's end.
    if (estop_ && std::isfinite(now_s)) released_s_ = now_s;
    estop_ = false;
    rearm_ = true;
  }
}

void Gateway::refuse(RejectReason r) {
  ++rejected_[static_cast<int>(r)];
  rejected_since_advance_ = true;
}

bool Gateway::submit(const ActuatorCommandData& c, double now_s, RejectReason* why) {
  arm(now_s);
  auto reject = [&](RejectReason r) {
    ++rejected_[static_cast<int>(r)];
    rejected_since_advance_ = true;
    if (why) *why = r;
    return false;
  };

  if (!p_.allowed_sources.empty() &&
      std::find(p_.allowed_sources.begin(), p_.allowed_sources.end(), c.source) == p_.allowed_sources.end())
    return reject(RejectReason::kUnexpectedSource);

  // A non-finite clock would disable the watchdog, so it is refused like a bad field.
  if (!std::isfinite(c.t_s) || !std::isfinite(c.stepper_rate_cmd) || !c.gimbal_rate_cmd.allFinite() ||
      !c.gimbal_torque_cmd.allFinite() || !c.wheel_speed_cmd.allFinite() || !std::isfinite(now_s))
    return reject(RejectReason::kNotFinite);

  // A command is checked as a whole: in torque mode its rates only monitor, yet they must
  // fit the cluster; in rate mode its torques are not executed, yet they must be 0 or N.
  const Eigen::Index n = p_.count;
  const bool torque = torque_mode();
  const Eigen::Index n_tau = c.gimbal_torque_cmd.size();
  if (c.gimbal_rate_cmd.size() != n || (c.wheel_speed_cmd.size() != 0 && c.wheel_speed_cmd.size() != n) ||
      (torque ? n_tau != n : n_tau != 0 && n_tau != n))
    return reject(RejectReason::kWrongSize);

  // Only what a drive executes has a limit: torques in torque mode, rates otherwise.
  bool gimbal_over = false;
  for (const auto& d : drives_)
    gimbal_over |= torque ? std::abs(c.gimbal_torque_cmd(d.map.cmg)) > d.torque_max
                          : std::abs(c.gimbal_rate_cmd(d.map.cmg)) > d.rate_max;
  const double s_max = p_.stepper.rate_max;
  const bool stepper_over = std::abs(c.stepper_rate_cmd) > s_max;
  const double w_max = p_.wheels.speed_max;
  const bool wheel_over = p_.wheels.commanded && c.wheel_speed_cmd.size() == n && n > 0 &&
                          c.wheel_speed_cmd.cwiseAbs().maxCoeff() > w_max;
  const bool over = gimbal_over || stepper_over || wheel_over;
  if (over && p_.over_limit == OverLimitPolicy::kReject) return reject(RejectReason::kOverLimit);

  if (has_command_ && c.step <= active_.step) return reject(RejectReason::kStale);

  active_ = c;
  if (over) {
    // Each drive saturates on its own, as the hardware would; the controller does
    // the direction-preserving common scaling (P1 eq. 87) before this point.
    for (const auto& d : drives_) {
      if (torque) {
        double& t = active_.gimbal_torque_cmd(d.map.cmg);
        t = std::clamp(t, -d.torque_max, d.torque_max);
      } else {
        double& r = active_.gimbal_rate_cmd(d.map.cmg);
        r = std::clamp(r, -d.rate_max, d.rate_max);
      }
    }
    active_.stepper_rate_cmd = std::clamp(c.stepper_rate_cmd, -s_max, s_max);
    if (wheel_over) active_.wheel_speed_cmd = c.wheel_speed_cmd.cwiseMax(-w_max).cwiseMin(w_max);
    ++clamped_;
    if (gimbal_over) clamped_since_advance_ = true;
  }
  has_command_ = true;
  ++accepted_;
  if (in_gap_) heard_since_s_ = now_s;
  in_gap_ = false;
  last_accept_s_ = now_s;
  return true;
}

ActuatorStateData Gateway::advance(double dt, double now_s) {
  arm(now_s);
  // Before the first accepted command the gateway is arming (the controller may still be
  // starting), bounded by the arming time; after it, the watchdog period applies.
  // Also trips on a non-finite clock: without time there is no proof of liveness.
  const double limit_s = has_command_ ? p_.watchdog_s : p_.arming_timeout_s;
  const bool gap = !std::isfinite(now_s) || now_s - last_accept_s_ > limit_s;
  if (gap) {
    in_gap_ = true;
    if (!safe_ || !(causes_ & kFaultWatchdog)) {
      const std::string since = has_command_ ? "no valid command for " : "no valid command since arming, ";
      enter_safe(kFaultWatchdog, "watchdog: " + since +
                                     (std::isfinite(now_s) ? num(now_s - last_accept_s_) + " s" : "clock not finite") +
                                     " (limit " + num(limit_s) + " s)");
    }
  }

  // Leave SAFE once every cause is gone and the resume rule is met.
  bool awaiting = false;
  if (safe_ && !gap && !estop_ && !backend_clean_ && has_command_) {
    // A drive fault latches in the drive: once the resume rule would let the gateway
    // go, ask for a fault reset (CiA 402), at most once per hold-off; resuming still
    // waits for clean readouts and then the rule again.
    const double since = std::max({heard_since_s_, released_s_, last_reset_s_});
    const bool go = p_.resume == ResumePolicy::kRearm ? rearm_ : now_s - since >= p_.resume_holdoff_s - 1e-12;
    if (go && now_s > last_reset_s_) {
      backend_->clear_faults();
      last_reset_s_ = now_s;
    }
    awaiting = true;
  }
  if (safe_ && !gap && !estop_ && backend_clean_ && has_command_) {
    const double since = std::max({heard_since_s_, clean_since_s_, released_s_});
    const bool rule = p_.resume == ResumePolicy::kRearm ? rearm_ : now_s - since >= p_.resume_holdoff_s - 1e-12;
    // A position jump needs the operator on top of the rule.
    const bool go = rule && (!jump_latched_ || rearm_);
    if (go) {
      backend_->clear_faults();
      safe_ = false;
      causes_ = 0;
      safe_reason_.clear();
      rearm_ = false;
      jump_latched_ = false;
    } else {
      awaiting = true;
    }
  }

  const Eigen::Index n = p_.count;
  const bool torque = torque_mode();
  DriveSetpoints sp;
  // Torque mode writes no rate setpoints (a command's rates only monitor) and, in SAFE,
  // zero torque at once: the gimbals coast, as the gateway cannot brake them.
  sp.gimbal_rate = Eigen::VectorXd::Zero(torque ? 0 : n);
  if (torque) sp.gimbal_torque = Eigen::VectorXd::Zero(n);
  if (!safe_) {
    if (torque)
      sp.gimbal_torque = active_.gimbal_torque_cmd;
    else
      sp.gimbal_rate = active_.gimbal_rate_cmd;
    sp.stepper_rate = active_.stepper_rate_cmd;
    if (p_.wheels.commanded && active_.wheel_speed_cmd.size() == n) sp.wheel_speed = active_.wheel_speed_cmd;
  } else if (!torque && std::isfinite(dt) && dt > 0.0) {  // torque mode: the zero torque set above
    // Ramp, not step: real drives may decelerate faster than the limit on a zero.
    for (const auto& d : drives_) {
      const int c = d.map.cmg;
      const double step = d.accel_max * dt;
      // The slack ends the ramp on exactly zero despite rounding in the sums.
      sp.gimbal_rate(c) = std::abs(setpoint_(c)) <= step * (1.0 + 1e-9) ? 0.0 : setpoint_(c) - std::copysign(step, setpoint_(c));
    }
  } else {
    sp.gimbal_rate = setpoint_;
  }
  backend_->write(sp);
  backend_->cycle(dt);
  if (!torque) setpoint_ = sp.gimbal_rate;
  const DriveReadout& r = backend_->read();
  check_readout(r, sp.gimbal_rate, dt, now_s);

  std::uint32_t faults = causes_;
  if (!has_command_ && !safe_) faults |= kFaultArming;
  if (awaiting) faults |= kFaultAwaitRearm;
  if (rejected_since_advance_) faults |= kFaultCommandRejected;
  if (r.stepper_limited) faults |= kFaultStepperLimit;
  faults |= r.fault_bits;
  // Relative slack so a command exactly at the limit counts as at the limit.
  bool at_limit = false;
  for (const auto& d : drives_)
    at_limit |= torque ? std::abs(sp.gimbal_torque(d.map.cmg)) >= d.torque_max * (1.0 - 1e-12)
                       : std::abs(sp.gimbal_rate(d.map.cmg)) >= d.rate_max * (1.0 - 1e-12);
  if (clamped_since_advance_ || at_limit) faults |= torque ? kFaultGimbalTorqueLimit : kFaultGimbalRateLimit;

  // Torque mode: N applied torques, and N measured angles and rates or none (the sim
  // measures no gimbal motion; the plant integrates it).
  const Eigen::Index n_angle = r.gimbal_angle.size();
  const bool sizes_ok = r.wheel_speed.size() == n && r.gimbal_rate.size() == n_angle &&
                        (torque ? (n_angle == 0 || n_angle == n) && r.gimbal_torque.size() == n : n_angle == n);
  if (r.error || !sizes_ok) faults |= kFaultBackend;
  // A malformed readout keeps the last good values rather than reporting garbage.
  if (sizes_ok) {
    last_.gimbal_angle = r.gimbal_angle;
    last_.gimbal_rate = r.gimbal_rate;
    last_.stepper_angle = r.stepper_angle;
    last_.stepper_rate = r.stepper_rate;
    last_.stepper_microsteps = r.stepper_microsteps;
    last_.wheel_speed = r.wheel_speed;
    if (torque) last_.gimbal_torque = r.gimbal_torque;
  }
  last_.step = 0;
  last_.t_s = 0.0;
  last_.fault_bits = faults;
  last_.safe = safe_;
  last_.safe_reason = safe_reason_;
  last_.commands_accepted = accepted_;
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) last_.rejected[i] = rejected_[i];

  rejected_since_advance_ = false;
  clamped_since_advance_ = false;
  return last_;
}

void Gateway::check_readout(const DriveReadout& r, const Eigen::VectorXd& gimbal_sp, double dt, double now_s) {
  const Eigen::Index n = p_.count;
  std::uint32_t bits = r.fault_bits & kBackendCauses;
  std::string why = r.fault;
  if (r.error && !bits) bits = kFaultBackend;
  if (r.error && why.empty()) why = "drive backend error";
  if (r.stepper_limited) {
    bits |= kFaultStepperLimit;
    if (why.empty()) why = "stepper soft limit reached at " + num(r.stepper_angle / detail::kDeg) + " deg";
  }
  const std::int64_t slip = r.stepper_pulses - r.stepper_microsteps;
  if (p_.stepper.slip_limit > 0 && std::llabs(slip) > p_.stepper.slip_limit) {
    bits |= kFaultStepperSlip;
    if (why.empty())
      why = "stepper lost " + std::to_string(slip) + " microsteps (pulses " + std::to_string(r.stepper_pulses) +
            ", position " + std::to_string(r.stepper_microsteps) + ", limit " +
            std::to_string(p_.stepper.slip_limit) + ")";
  }
  // Frozen encoder: commanded motion the encoder never shows. Torque mode has no rate
  // setpoints to integrate, so nothing to compare the encoder with.
  if (!torque_mode() && !r.error && r.gimbal_angle.size() == n && last_angle_.size() == n && std::isfinite(dt) && dt > 0.0) {
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      const int c = drives_[i].map.cmg;
      if (r.gimbal_angle(c) != last_angle_(c)) {
        unseen_(c) = 0.0;
      } else {
        unseen_(c) += std::abs(gimbal_sp(c)) * dt;
        const double lim = drives_[i].freeze_check;
        if (lim > 0.0 && unseen_(c) > lim) {
          bits |= kFaultEncoderFrozen;
          if (why.empty())
            why = "gimbal drive " + std::to_string(i + 1) + ": encoder frozen at " +
                  num(r.gimbal_angle(c) / detail::kDeg) + " deg while commanded " +
                  num(unseen_(c) / detail::kDeg) + " deg";
        }
      }
    }
    last_angle_ = r.gimbal_angle;
  }
  const std::string jump = check_jumps(r, dt, now_s);
  if (!jump.empty()) {
    // The jump is what holds the gateway now, whatever put it in SAFE before: named first.
    enter_safe(kFaultPositionJump, jump);
    safe_reason_ = jump;
    jump_latched_ = true;
  }
  if (bits) {
    enter_safe(bits, why);
    backend_clean_ = false;
  } else {
    // The hold-off counts from the first clean readout.
    if (!backend_clean_) clean_since_s_ = std::isfinite(now_s) ? now_s : clean_since_s_;
    backend_clean_ = true;
  }
}

std::string Gateway::check_jumps(const DriveReadout& r, double dt, double now_s) {
  const double step = std::isfinite(dt) && dt > 0.0 ? dt : 0.0;
  std::string why;
  auto look = [&](std::size_t k, bool measured, double v, double rate_max, const std::string& name) {
    Seen& s = seen_[k];
    if (!measured || !std::isfinite(v)) {
      s.last_fresh = false;
      return;
    }
    if (s.known) {
      // Unseen in between: only this cycle's motion is expected, the drive should have
      // stood still (its own watchdog stops it when the bus is gone).
      const double elapsed = s.last_fresh && std::isfinite(now_s) && std::isfinite(s.t) ? std::max(step, now_s - s.t) : step;
      const double allowed = p_.position_jump + rate_max * elapsed + quantum_[k];
      const double d = v - s.value;
      if (std::abs(d) > allowed && why.empty())
        // Short enough for ActuatorState.safe_reason (96 characters on the wire).
        why = "position jump: " + name + " moved " + num(d / detail::kDeg) + " deg, tolerance " +
              num(p_.position_jump / detail::kDeg) + " deg + " + num(rate_max * elapsed / detail::kDeg) +
              " deg motion; needs re-arm";
    }
    s = {true, true, v, now_s};
  };
  const Eigen::Index n = p_.count;
  if (r.gimbal_angle.size() == n)
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      const int c = drives_[i].map.cmg;
      const bool measured = r.gimbal_measured.empty() ||
                            (static_cast<std::size_t>(c) < r.gimbal_measured.size() && r.gimbal_measured[static_cast<std::size_t>(c)]);
      look(i, measured, r.gimbal_angle(c), drives_[i].rate_max, "gimbal drive " + std::to_string(i + 1));
    }
  look(drives_.size(), r.stepper_measured, r.stepper_angle, p_.stepper.rate_max, "stepper");
  return why;
}

}  // namespace hil::gateway
