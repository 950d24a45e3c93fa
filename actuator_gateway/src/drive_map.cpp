#include "hil/gateway/drive_map.hpp"

#include <cmath>

namespace hil::gateway {

namespace {
constexpr double kTwoPi = 2.0 * detail::kPi;
// Register values beyond this are certainly garbage (int64 headroom for rounding).
constexpr double kRegisterMax = 9.0e18;

std::optional<std::int64_t> to_register(double v) {
  if (!std::isfinite(v) || std::abs(v) > kRegisterMax) return std::nullopt;
  return static_cast<std::int64_t>(std::llround(v));
}
}  // namespace

double rad_s_per_unit(VelocityUnit u, std::int64_t counts_per_rev) {
  switch (u) {
    case VelocityUnit::kRadS: return 1.0;
    case VelocityUnit::kDegS: return detail::kDeg;
    case VelocityUnit::kRpm: return kTwoPi / 60.0;
    case VelocityUnit::kCountsS:
      return counts_per_rev > 0 ? kTwoPi / static_cast<double>(counts_per_rev) : 0.0;
  }
  return 0.0;
}

const char* to_string(VelocityUnit u) {
  switch (u) {
    case VelocityUnit::kRadS: return "rad_s";
    case VelocityUnit::kDegS: return "deg_s";
    case VelocityUnit::kRpm: return "rpm";
    case VelocityUnit::kCountsS: return "counts_s";
  }
  return "?";
}

DriveMap::DriveMap(const DriveMapParams& p) : p_(p) {
  const double cpr = static_cast<double>(p.encoder_counts_per_rev);
  // One LSB of motor velocity, seen at the CMG: divide by the gear, apply the sign.
  const double to_cmg = static_cast<double>(p.sign) / p.gear_ratio;
  cmd_scale_ = p.command_lsb * rad_s_per_unit(p.command_unit, p.encoder_counts_per_rev) * to_cmg;
  fb_scale_ = p.feedback_lsb * rad_s_per_unit(p.feedback_unit, p.encoder_counts_per_rev) * to_cmg;
  quantum_ = p.encoder_counts_per_rev > 0 ? kTwoPi / (cpr * p.gear_ratio) : 0.0;
  // One per mille of the motor's rated torque, seen at the CMG: times the gear, the sign.
  torque_scale_ = p.rated_torque > 0.0 ? p.rated_torque * 1e-3 * p.gear_ratio * static_cast<double>(p.sign) : 0.0;
}

std::optional<std::int64_t> DriveMap::torque_to_register(double cmg_torque) const {
  if (torque_scale_ == 0.0) return std::nullopt;
  return to_register(cmg_torque / torque_scale_);
}

double DriveMap::register_to_torque(std::int64_t reg) const { return static_cast<double>(reg) * torque_scale_; }

std::optional<std::int64_t> DriveMap::velocity_to_register(double cmg_rate) const {
  if (cmd_scale_ == 0.0) return std::nullopt;
  return to_register(cmg_rate / cmd_scale_);
}

double DriveMap::command_register_to_velocity(std::int64_t reg) const {
  return static_cast<double>(reg) * cmd_scale_;
}

double DriveMap::feedback_register_to_velocity(std::int64_t reg) const {
  return static_cast<double>(reg) * fb_scale_;
}

std::optional<std::int64_t> DriveMap::velocity_to_feedback_register(double cmg_rate) const {
  if (fb_scale_ == 0.0) return std::nullopt;
  return to_register(cmg_rate / fb_scale_);
}

double DriveMap::quantise_command(double cmg_rate) const {
  const auto r = velocity_to_register(cmg_rate);
  return r ? command_register_to_velocity(*r) : cmg_rate;
}

std::int64_t DriveMap::angle_to_counts(double cmg_angle) const {
  if (quantum_ <= 0.0) return 0;
  const auto r = to_register(static_cast<double>(p_.sign) * (cmg_angle - p_.zero_offset) / quantum_);
  return r ? *r : 0;
}

double DriveMap::counts_to_angle(std::int64_t counts) const {
  return static_cast<double>(p_.sign) * static_cast<double>(counts) * quantum_ + p_.zero_offset;
}

double DriveMap::measure(double cmg_angle) const {
  if (quantum_ <= 0.0) return cmg_angle;
  return counts_to_angle(angle_to_counts(cmg_angle));
}

StepperMap::StepperMap(const StepperParams& p) : p_(p), microstep_(p.microstep_angle()) {}

double StepperMap::angle(std::int64_t ms) const {
  return static_cast<double>(ms) * microstep_ + p_.home_offset;
}

std::int64_t StepperMap::microsteps(double a) const {
  return static_cast<std::int64_t>(std::llround((a - p_.home_offset) / microstep_));
}

std::optional<std::int64_t> StepperMap::pulse_rate_to_register(double pulses_per_s) const {
  if (p_.command_lsb <= 0.0) return std::nullopt;
  return to_register(static_cast<double>(p_.sign) * pulses_per_s / p_.command_lsb);
}

double StepperMap::register_to_pulse_rate(std::int64_t reg) const {
  return static_cast<double>(p_.sign) * static_cast<double>(reg) * p_.command_lsb;
}

}  // namespace hil::gateway
