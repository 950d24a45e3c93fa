#include "hil/gateway/params.hpp"

#include "hil/config/config.hpp"
#include "hil/core/types.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace hil::gateway {

namespace {

using detail::kDeg;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Positions far beyond this would not fit an int64 microstep counter with margin.
constexpr double kMaxMicrosteps = 1e15;
// Rounding slack when a limit sits on a microstep (180 deg / (1.8/256 deg) = 25600).
constexpr double kOnMicrostep = 1e-9;

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// "1.0472 rad/s (60 deg/s)": SI inside, degrees as the user wrote them.
std::string rad(double v, const std::string& unit) {
  return num(v) + " rad" + unit + " (" + num(v / kDeg) + " deg" + unit + ")";
}

bool valid_stepper_scale(const StepperParams& s) {
  return s.microsteps >= 1 && std::isfinite(s.step_angle) && s.step_angle > 0.0;
}

}  // namespace

std::string ParamProblem::str() const {
  return "expected " + expected + ", got " + found + " (" + key + ")";
}

std::int64_t StepperParams::microsteps_min() const {
  if (!valid_stepper_scale(*this)) return 0;
  const double m = (angle_min - home_offset) / microstep_angle();
  if (!std::isfinite(m) || std::abs(m) > kMaxMicrosteps) return 0;
  return static_cast<std::int64_t>(std::ceil(m - kOnMicrostep));
}

std::int64_t StepperParams::microsteps_max() const {
  if (!valid_stepper_scale(*this)) return 0;
  const double m = (angle_max - home_offset) / microstep_angle();
  if (!std::isfinite(m) || std::abs(m) > kMaxMicrosteps) return 0;
  return static_cast<std::int64_t>(std::floor(m + kOnMicrostep));
}

std::vector<ParamProblem> checkGatewayParams(const GatewayParams& p) {
  std::vector<ParamProblem> out;
  auto bad = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back({key, expected, found});
  };

  if (p.count < 1 || p.count > kMaxCmgs)
    bad("cluster.count", "count in [1, " + std::to_string(kMaxCmgs) + "]", std::to_string(p.count));
  if (p.gimbal_angle_init.size() != 0 && p.gimbal_angle_init.size() != p.count)
    bad("initial.gimbal_deg", std::to_string(p.count) + " gimbal angles (cluster.count)",
        std::to_string(p.gimbal_angle_init.size()));
  else if (!p.gimbal_angle_init.allFinite())
    bad("initial.gimbal_deg", "finite gimbal angles", "a non-finite value");
  if (!std::isfinite(p.wheel_speed_nominal) || p.wheel_speed_nominal < 0.0)
    bad("cluster.wheel_speed_rad_s", "wheel speed >= 0 rad/s", num(p.wheel_speed_nominal) + " rad/s");

  const GimbalDriveParams& g = p.gimbal;
  if (!std::isfinite(g.rate_max) || g.rate_max <= 0.0)
    bad("gateway.gimbal.rate_max_deg_s", "gimbal rate_max > 0", rad(g.rate_max, "/s"));
  if (std::isnan(g.accel_max) || g.accel_max <= 0.0)
    bad("gateway.gimbal.accel_max_deg_s2", "gimbal accel_max > 0 (inf = ideal)", rad(g.accel_max, "/s^2"));
  if (g.encoder_counts_per_rev < 0)
    bad("gateway.gimbal.encoder_counts_per_rev", "encoder_counts_per_rev >= 0 (0 = ideal)",
        std::to_string(g.encoder_counts_per_rev));

  const StepperParams& s = p.stepper;
  if (!std::isfinite(s.step_angle) || s.step_angle <= 0.0)
    bad("gateway.stepper.step_angle_deg", "step_angle > 0", rad(s.step_angle, ""));
  if (s.microsteps < 1)
    bad("gateway.stepper.microsteps", "microsteps >= 1", std::to_string(s.microsteps));
  if (!std::isfinite(s.rate_max) || s.rate_max <= 0.0)
    bad("gateway.stepper.rate_max_deg_s", "stepper rate_max > 0", rad(s.rate_max, "/s"));
  if (!std::isfinite(s.home_offset))
    bad("gateway.stepper.home_offset_deg", "a finite home offset", rad(s.home_offset, ""));
  const bool limits_finite = std::isfinite(s.angle_min) && std::isfinite(s.angle_max);
  if (!limits_finite || s.angle_min >= s.angle_max) {
    bad("gateway.stepper.angle_limits_deg", "finite angle_min < angle_max",
        "[" + rad(s.angle_min, "") + ", " + rad(s.angle_max, "") + "]");
  } else if (valid_stepper_scale(s) && std::isfinite(s.home_offset)) {
    const double span = std::max(std::abs(s.angle_min - s.home_offset), std::abs(s.angle_max - s.home_offset));
    if (span / s.microstep_angle() > kMaxMicrosteps)
      bad("gateway.stepper.angle_limits_deg", "limits within 1e15 microsteps of home",
          num(span / s.microstep_angle()) + " microsteps");
    else if (s.microsteps_min() > s.microsteps_max())
      bad("gateway.stepper.angle_limits_deg", "at least one whole microstep between the limits",
          "none in [" + rad(s.angle_min, "") + ", " + rad(s.angle_max, "") + "]");
    else if (!std::isfinite(p.stepper_angle_init) || p.stepper_angle_init < s.angle_min ||
             p.stepper_angle_init > s.angle_max)
      bad("initial.stepper_deg",
          "a stepper angle within [" + num(s.angle_min / kDeg) + ", " + num(s.angle_max / kDeg) +
              "] deg (gateway.stepper.angle_limits_deg)",
          rad(p.stepper_angle_init, ""));
  }

  if (!std::isfinite(p.watchdog_s) || p.watchdog_s <= 0.0)
    bad("gateway.watchdog_s", "watchdog_s > 0 s", num(p.watchdog_s) + " s");
  if (p.backend != "sim")
    bad("gateway.backend", "backend 'sim' (the only one built; 'modbus' is planned)", "'" + p.backend + "'");
  return out;
}

GatewayParams loadGatewayParams(const hil::config::Node& root) {
  using hil::config::Range;
  GatewayParams p;

  const auto cluster = root.child("cluster");
  p.count = static_cast<int>(cluster.integer("count", Range{1, static_cast<double>(kMaxCmgs)}));
  p.wheel_speed_nominal = cluster.number("wheel_speed_rad_s", Range{0.0, kInf}, "rad/s");

  const auto initial = root.optional_child("initial");
  const std::size_t n = p.count >= 1 ? static_cast<std::size_t>(p.count) : 0;
  const std::vector<double> g0 = initial.numbers("gimbal_deg", std::vector<double>(n, 0.0), n, n,
                                                 Range{-kInf, kInf}, "deg");
  p.gimbal_angle_init = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < g0.size() && i < n; ++i)
    p.gimbal_angle_init(static_cast<Eigen::Index>(i)) = g0[i] * kDeg;
  p.stepper_angle_init = initial.number("stepper_deg", 0.0, Range{-kInf, kInf}, "deg") * kDeg;

  const auto gw = root.child("gateway");
  p.backend = gw.text("backend", "sim");
  if (p.backend != "sim")
    gw.fail("backend", "sim (the only backend built; modbus is planned)", "'" + p.backend + "'");
  p.watchdog_s = gw.number("watchdog_s", 0.1, Range{1e-6, 3600.0}, "s");
  const std::string policy = gw.choice("over_limit", "reject", {"reject", "clamp"});
  p.over_limit = policy == "clamp" ? OverLimitPolicy::kClamp : OverLimitPolicy::kReject;

  const GimbalDriveParams gd;
  const auto g = gw.optional_child("gimbal");
  p.gimbal.rate_max = g.number("rate_max_deg_s", gd.rate_max / kDeg, Range{1e-9, 1e6}, "deg/s") * kDeg;
  p.gimbal.accel_max =
      g.number("accel_max_deg_s2", gd.accel_max / kDeg, Range{1e-9, kInf}, "deg/s^2") * kDeg;
  p.gimbal.encoder_counts_per_rev =
      g.integer("encoder_counts_per_rev", gd.encoder_counts_per_rev, Range{0, 1e12});

  const StepperParams sd;
  const auto s = gw.optional_child("stepper");
  p.stepper.step_angle = s.number("step_angle_deg", sd.step_angle / kDeg, Range{1e-9, 360.0}, "deg") * kDeg;
  p.stepper.microsteps = s.integer("microsteps", sd.microsteps, Range{1, 1e6});
  p.stepper.rate_max = s.number("rate_max_deg_s", sd.rate_max / kDeg, Range{1e-9, 1e6}, "deg/s") * kDeg;
  const std::vector<double> lim = s.numbers("angle_limits_deg", {sd.angle_min / kDeg, sd.angle_max / kDeg},
                                            2, 2, Range{-1e9, 1e9}, "deg");
  if (lim.size() == 2) {
    p.stepper.angle_min = lim[0] * kDeg;
    p.stepper.angle_max = lim[1] * kDeg;
  }
  p.stepper.home_offset = s.number("home_offset_deg", sd.home_offset / kDeg, Range{-1e9, 1e9}, "deg") * kDeg;

  // Cross-field checks the reader cannot do key by key, reported in the user's degrees.
  if (lim.size() == 2 && !(lim[0] < lim[1]))
    s.fail("angle_limits_deg", "[min, max] with min < max", "[" + num(lim[0]) + ", " + num(lim[1]) + "]");
  else if (p.stepper_angle_init < p.stepper.angle_min || p.stepper_angle_init > p.stepper.angle_max)
    initial.fail("stepper_deg",
                 "an angle within gateway.stepper.angle_limits_deg [" + num(p.stepper.angle_min / kDeg) +
                     ", " + num(p.stepper.angle_max / kDeg) + "] deg",
                 num(p.stepper_angle_init / kDeg));
  return p;
}

}  // namespace hil::gateway
