#include "hil/gateway/gateway.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hil::gateway {

namespace {

GatewayParams checked(const GatewayParams& p) {
  const auto problems = checkGatewayParams(p);
  if (!problems.empty()) {
    std::string msg = "hil::gateway::Gateway: ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i].str();
    throw std::invalid_argument(msg);
  }
  return p;
}

std::unique_ptr<DriveBackend> make_backend(const GatewayParams& p) {
  // checkGatewayParams already refused every other name.
  return std::make_unique<SimDriveBackend>(p);
}

}  // namespace

Gateway::Gateway(const GatewayParams& p) : Gateway(p, nullptr) {}

Gateway::Gateway(const GatewayParams& p, std::unique_ptr<DriveBackend> backend)
    : p_(checked(p)), backend_(backend ? std::move(backend) : make_backend(p_)) {
  if (p_.gimbal_angle_init.size() == 0) p_.gimbal_angle_init = Eigen::VectorXd::Zero(p_.count);
  active_.gimbal_rate_cmd = Eigen::VectorXd::Zero(p_.count);
  const DriveReadout& r = backend_->read();
  last_.gimbal_angle = r.gimbal_angle;
  last_.gimbal_rate = r.gimbal_rate;
  last_.stepper_angle = r.stepper_angle;
  last_.stepper_rate = r.stepper_rate;
  last_.stepper_microsteps = r.stepper_microsteps;
  last_.wheel_speed = r.wheel_speed;
}

void Gateway::arm(double now_s) {
  // The watchdog starts counting at the first contact, not at construction: the
  // caller's clock is only known from then on.
  if (!armed_ && std::isfinite(now_s)) {
    armed_ = true;
    last_accept_s_ = now_s;
  }
}

bool Gateway::submit(const ActuatorCommandData& c, double now_s, RejectReason* why) {
  arm(now_s);
  auto reject = [&](RejectReason r) {
    ++rejected_[static_cast<int>(r)];
    rejected_since_advance_ = true;
    if (why) *why = r;
    return false;
  };

  // A non-finite clock would disable the watchdog, so it is refused like a bad field.
  if (!std::isfinite(c.t_s) || !std::isfinite(c.stepper_rate_cmd) || !c.gimbal_rate_cmd.allFinite() ||
      !c.wheel_speed_cmd.allFinite() || !std::isfinite(now_s))
    return reject(RejectReason::kNotFinite);

  const Eigen::Index n = p_.count;
  if (c.gimbal_rate_cmd.size() != n || (c.wheel_speed_cmd.size() != 0 && c.wheel_speed_cmd.size() != n))
    return reject(RejectReason::kWrongSize);

  const double g_max = p_.gimbal.rate_max;
  const double s_max = p_.stepper.rate_max;
  const bool gimbal_over = n > 0 && c.gimbal_rate_cmd.cwiseAbs().maxCoeff() > g_max;
  const bool stepper_over = std::abs(c.stepper_rate_cmd) > s_max;
  if ((gimbal_over || stepper_over) && p_.over_limit == OverLimitPolicy::kReject)
    return reject(RejectReason::kOverLimit);

  if (has_command_ && c.step <= active_.step) return reject(RejectReason::kStale);

  active_ = c;
  if (gimbal_over || stepper_over) {
    // Each drive saturates on its own, as the hardware would; the controller does
    // the direction-preserving common scaling (P1 eq. 87) before this point.
    active_.gimbal_rate_cmd = c.gimbal_rate_cmd.cwiseMax(-g_max).cwiseMin(g_max);
    active_.stepper_rate_cmd = std::clamp(c.stepper_rate_cmd, -s_max, s_max);
    ++clamped_;
    if (gimbal_over) clamped_since_advance_ = true;
  }
  has_command_ = true;
  ++accepted_;
  last_accept_s_ = now_s;
  safe_ = false;
  return true;
}

ActuatorStateData Gateway::advance(double dt, double now_s) {
  arm(now_s);
  // Also trips on a non-finite clock: without time there is no proof of liveness.
  if (!std::isfinite(now_s) || now_s - last_accept_s_ > p_.watchdog_s) safe_ = true;

  const Eigen::Index n = p_.count;
  Eigen::VectorXd gimbal_sp = Eigen::VectorXd::Zero(n);
  double stepper_sp = 0.0;  // SAFE: the stepper holds its microstep
  if (!safe_) {
    gimbal_sp = active_.gimbal_rate_cmd;
    stepper_sp = active_.stepper_rate_cmd;
  }
  backend_->write_rates(gimbal_sp, stepper_sp);
  backend_->cycle(dt);
  const DriveReadout& r = backend_->read();

  std::uint32_t faults = kFaultNone;
  if (safe_) faults |= kFaultWatchdog;
  if (rejected_since_advance_) faults |= kFaultCommandRejected;
  if (r.stepper_limited) faults |= kFaultStepperLimit;
  // Relative slack so a command exactly at the limit counts as at the limit.
  const double at_limit = p_.gimbal.rate_max * (1.0 - 1e-12);
  if (clamped_since_advance_ || (n > 0 && gimbal_sp.cwiseAbs().maxCoeff() >= at_limit))
    faults |= kFaultGimbalRateLimit;

  const bool sizes_ok = r.gimbal_angle.size() == n && r.gimbal_rate.size() == n && r.wheel_speed.size() == n;
  if (r.error || !sizes_ok) faults |= kFaultBackend;
  // A malformed readout keeps the last good values rather than reporting garbage.
  if (sizes_ok) {
    last_.gimbal_angle = r.gimbal_angle;
    last_.gimbal_rate = r.gimbal_rate;
    last_.stepper_angle = r.stepper_angle;
    last_.stepper_rate = r.stepper_rate;
    last_.stepper_microsteps = r.stepper_microsteps;
    last_.wheel_speed = r.wheel_speed;
  }
  last_.step = 0;
  last_.t_s = 0.0;
  last_.fault_bits = faults;
  last_.safe = safe_;
  last_.commands_accepted = accepted_;
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) last_.rejected[i] = rejected_[i];

  rejected_since_advance_ = false;
  clamped_since_advance_ = false;
  return last_;
}

}  // namespace hil::gateway
