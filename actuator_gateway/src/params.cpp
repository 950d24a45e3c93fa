#include "hil/gateway/params.hpp"

#include "hil/config/config.hpp"
#include "hil/core/types.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/backend_registry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace hil::gateway {

namespace {

using detail::kDeg;
using hil::config::Node;
using hil::config::Range;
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
  return s.microsteps >= 1 && std::isfinite(s.step_angle) && s.step_angle > 0.0 && std::isfinite(s.gear_ratio) &&
         s.gear_ratio > 0.0;
}

const std::vector<std::string> kUnits = {"rad_s", "deg_s", "rpm", "counts_s"};

VelocityUnit unit_of(const std::string& s) {
  if (s == "deg_s") return VelocityUnit::kDegS;
  if (s == "rpm") return VelocityUnit::kRpm;
  if (s == "counts_s") return VelocityUnit::kCountsS;
  return VelocityUnit::kRadS;
}

// Mounting and scaling keys, shared by gateway.gimbal, gateway.gimbal_drives[i] and gateway.wheels.
DriveMapParams read_map(const Node& n, const DriveMapParams& d) {
  DriveMapParams m = d;
  if (n.has("cmg")) m.cmg = static_cast<int>(n.integer("cmg", Range{1, static_cast<double>(kMaxCmgs)})) - 1;
  m.sign = static_cast<int>(n.integer("sign", d.sign, Range{-1, 1}));
  if (m.sign == 0) n.fail("sign", "+1 or -1", "0");
  m.zero_offset = n.number("zero_offset_deg", d.zero_offset / kDeg, Range{-1e6, 1e6}, "deg") * kDeg;
  m.gear_ratio = n.number("gear_ratio", d.gear_ratio, Range{1e-6, 1e6});
  m.encoder_counts_per_rev = n.integer("encoder_counts_per_rev", d.encoder_counts_per_rev, Range{0, 1e12});
  m.command_unit = unit_of(n.choice("command_unit", to_string(d.command_unit), kUnits));
  m.command_lsb = n.number("command_lsb", d.command_lsb, Range{0.0, 1e9});
  m.feedback_unit = unit_of(n.choice("feedback_unit", to_string(d.feedback_unit), kUnits));
  m.feedback_lsb = n.number("feedback_lsb", d.feedback_lsb, Range{0.0, 1e9});
  m.unit_id = static_cast<int>(n.integer("unit_id", d.unit_id, Range{0, 247}));
  return m;
}

GimbalDriveParams read_gimbal(const Node& n, const GimbalDriveParams& d) {
  GimbalDriveParams g = d;
  g.rate_max = n.number("rate_max_deg_s", d.rate_max / kDeg, Range{1e-9, 1e6}, "deg/s") * kDeg;
  g.accel_max = n.number("accel_max_deg_s2", d.accel_max / kDeg, Range{1e-9, kInf}, "deg/s^2") * kDeg;
  g.bandwidth_hz = n.number("bandwidth_hz", d.bandwidth_hz, Range{0.0, 1e6}, "Hz");
  g.freeze_check = n.number("freeze_check_deg", d.freeze_check / kDeg, Range{0.0, 1e6}, "deg") * kDeg;
  g.torque_max = n.number("torque_max_Nm", d.torque_max, Range{1e-9, 1e6}, "N m");
  g.map = read_map(n, d.map);
  return g;
}

void check_map(const DriveMapParams& m, const std::string& key, std::vector<ParamProblem>& out) {
  auto bad = [&](const std::string& k, const std::string& e, const std::string& f) { out.push_back({key + "." + k, e, f}); };
  if (m.sign != 1 && m.sign != -1) bad("sign", "sign +1 or -1", std::to_string(m.sign));
  if (!std::isfinite(m.gear_ratio) || m.gear_ratio <= 0.0) bad("gear_ratio", "gear_ratio > 0", num(m.gear_ratio));
  if (!std::isfinite(m.zero_offset)) bad("zero_offset_deg", "a finite zero offset", num(m.zero_offset));
  if (m.encoder_counts_per_rev < 0)
    bad("encoder_counts_per_rev", "encoder_counts_per_rev >= 0 (0 = ideal)", std::to_string(m.encoder_counts_per_rev));
  if ((m.command_unit == VelocityUnit::kCountsS || m.feedback_unit == VelocityUnit::kCountsS) &&
      m.encoder_counts_per_rev <= 0)
    bad("encoder_counts_per_rev", "encoder_counts_per_rev > 0 for counts_s units", std::to_string(m.encoder_counts_per_rev));
  if (!(m.command_lsb >= 0.0) || !std::isfinite(m.command_lsb)) bad("command_lsb", "command_lsb >= 0", num(m.command_lsb));
  if (!(m.feedback_lsb >= 0.0) || !std::isfinite(m.feedback_lsb)) bad("feedback_lsb", "feedback_lsb >= 0", num(m.feedback_lsb));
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

GimbalDriveParams GatewayParams::drive(int i) const {
  GimbalDriveParams d = gimbal_drives.empty() ? gimbal : gimbal_drives[static_cast<std::size_t>(i)];
  if (d.map.cmg < 0) d.map.cmg = i;
  if (d.map.encoder_counts_per_rev == 0 && d.encoder_counts_per_rev > 0)
    d.map.encoder_counts_per_rev = d.encoder_counts_per_rev;
  if (gimbal_drives.empty()) d.map.unit_id = gimbal.map.unit_id + i;
  return d;
}

std::vector<ParamProblem> checkGatewayParams(const GatewayParams& p) {
  std::vector<ParamProblem> out;
  auto bad = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back({key, expected, found});
  };
  if (p.count < kMinCmgs || p.count > kMaxCmgs)
    bad("cluster.count", "count in [" + std::to_string(kMinCmgs) + ", " + std::to_string(kMaxCmgs) + "]",
        std::to_string(p.count));
  if (p.gimbal_angle_init.size() != 0 && p.gimbal_angle_init.size() != p.count)
    bad("initial.gimbal_deg", std::to_string(p.count) + " gimbal angles (cluster.count)",
        std::to_string(p.gimbal_angle_init.size()));
  else if (!p.gimbal_angle_init.allFinite())
    bad("initial.gimbal_deg", "finite gimbal angles", "a non-finite value");
  if (p.gimbal_rate_init.size() != 0 && p.gimbal_rate_init.size() != p.count)
    bad("initial.gimbal_rate_deg_s", std::to_string(p.count) + " gimbal rates (cluster.count)",
        std::to_string(p.gimbal_rate_init.size()));
  else if (!p.gimbal_rate_init.allFinite())
    bad("initial.gimbal_rate_deg_s", "finite gimbal rates", "a non-finite value");
  if (!std::isfinite(p.wheel_speed_nominal) || p.wheel_speed_nominal < 0.0)
    bad("cluster.wheel_speed_rad_s", "wheel speed >= 0 rad/s", num(p.wheel_speed_nominal) + " rad/s");

  if (!p.gimbal_drives.empty() && static_cast<int>(p.gimbal_drives.size()) != p.count)
    bad("gateway.gimbal_drives", std::to_string(p.count) + " drives (cluster.count)",
        std::to_string(p.gimbal_drives.size()));
  const bool per_drive = !p.gimbal_drives.empty();
  std::set<int> cmgs;
  // Without a per-drive list every drive is `gimbal`: check it once.
  const int checked_drives = per_drive ? p.count : 1;
  for (int i = 0; p.count >= kMinCmgs && p.count <= kMaxCmgs && i < checked_drives; ++i) {
    if (per_drive && static_cast<int>(p.gimbal_drives.size()) != p.count) break;
    const GimbalDriveParams g = p.drive(i);
    const std::string key = per_drive ? "gateway.gimbal_drives[" + std::to_string(i) + "]" : "gateway.gimbal";
    if (!std::isfinite(g.rate_max) || g.rate_max <= 0.0)
      bad(key + ".rate_max_deg_s", "gimbal rate_max > 0", rad(g.rate_max, "/s"));
    if (std::isnan(g.accel_max) || g.accel_max <= 0.0)
      bad(key + ".accel_max_deg_s2", "gimbal accel_max > 0 (inf = ideal)", rad(g.accel_max, "/s^2"));
    if (!std::isfinite(g.bandwidth_hz) || g.bandwidth_hz < 0.0)
      bad(key + ".bandwidth_hz", "bandwidth_hz >= 0 (0 = ideal)", num(g.bandwidth_hz));
    if (!std::isfinite(g.freeze_check) || g.freeze_check < 0.0)
      bad(key + ".freeze_check_deg", "freeze_check >= 0 (0 = off)", rad(g.freeze_check, ""));
    if (!std::isfinite(g.torque_max) || g.torque_max <= 0.0)
      bad(key + ".torque_max_Nm", "gimbal torque_max > 0 N m", num(g.torque_max) + " N m");
    if (g.encoder_counts_per_rev < 0)
      bad("gateway.gimbal.encoder_counts_per_rev", "encoder_counts_per_rev >= 0 (0 = ideal)",
          std::to_string(g.encoder_counts_per_rev));
    if (g.map.cmg < 0 || g.map.cmg >= p.count)
      bad(key + ".cmg", "a CMG in [1, " + std::to_string(p.count) + "]", std::to_string(g.map.cmg + 1));
    else if (!cmgs.insert(g.map.cmg).second)
      bad(key + ".cmg", "each CMG moved by exactly one drive", "CMG " + std::to_string(g.map.cmg + 1) + " twice");
    check_map(g.map, key, out);
  }

  const StepperParams& s = p.stepper;
  if (!std::isfinite(s.step_angle) || s.step_angle <= 0.0)
    bad("gateway.stepper.step_angle_deg", "step_angle > 0", rad(s.step_angle, ""));
  if (s.microsteps < 1)
    bad("gateway.stepper.microsteps", "microsteps >= 1", std::to_string(s.microsteps));
  if (!std::isfinite(s.gear_ratio) || s.gear_ratio <= 0.0)
    bad("gateway.stepper.gear_ratio", "gear_ratio > 0", num(s.gear_ratio));
  if (!std::isfinite(s.rate_max) || s.rate_max <= 0.0)
    bad("gateway.stepper.rate_max_deg_s", "stepper rate_max > 0", rad(s.rate_max, "/s"));
  if (!std::isfinite(s.pulse_rate_max) || s.pulse_rate_max < 0.0)
    bad("gateway.stepper.max_pulse_rate_hz", "max_pulse_rate_hz >= 0 (0 = no limit)", num(s.pulse_rate_max));
  else if (s.pulse_rate_max > 0.0 && valid_stepper_scale(s) && s.rate_max / s.microstep_angle() > s.pulse_rate_max * (1 + 1e-12))
    bad("gateway.stepper.rate_max_deg_s",
        "rate_max within max_pulse_rate_hz (" + num(s.pulse_rate_max * s.microstep_angle() / kDeg) + " deg/s)",
        num(s.rate_max / kDeg) + " deg/s = " + num(s.rate_max / s.microstep_angle()) + " pulses/s");
  if (!std::isfinite(s.pulse_ramp) || s.pulse_ramp < 0.0)
    bad("gateway.stepper.pulse_ramp_hz_s", "pulse_ramp_hz_s >= 0 (0 = none)", num(s.pulse_ramp));
  if (s.slip_limit < 0)
    bad("gateway.stepper.slip_limit_microsteps", "slip_limit_microsteps >= 0 (0 = off)", std::to_string(s.slip_limit));
  if (s.sign != 1 && s.sign != -1) bad("gateway.stepper.sign", "sign +1 or -1", std::to_string(s.sign));
  if (!std::isfinite(s.home_offset))
    bad("gateway.stepper.home_offset_deg", "a finite home offset", rad(s.home_offset, ""));
  if (!std::isfinite(s.command_lsb) || s.command_lsb < 0.0)
    bad("gateway.stepper.command_lsb", "command_lsb >= 0 pulses/s (0 = continuous)", num(s.command_lsb));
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

  const WheelParams& w = p.wheels;
  if (!std::isfinite(w.speed_max) || w.speed_max <= 0.0)
    bad("gateway.wheels.speed_max_rad_s", "speed_max > 0 rad/s", num(w.speed_max));
  if (std::isnan(w.accel_max) || w.accel_max <= 0.0)
    bad("gateway.wheels.accel_max_rad_s2", "wheel accel_max > 0 rad/s^2", num(w.accel_max));
  if (w.commanded) check_map(w.map, "gateway.wheels", out);

  if (!std::isfinite(p.watchdog_s) || p.watchdog_s <= 0.0)
    bad("gateway.watchdog_s", "watchdog_s > 0 s", num(p.watchdog_s) + " s");
  if (!std::isfinite(p.resume_holdoff_s) || p.resume_holdoff_s < 0.0)
    bad("gateway.resume_holdoff_s", "resume_holdoff_s >= 0 s", num(p.resume_holdoff_s) + " s");
  if (!std::isfinite(p.position_jump) || p.position_jump <= 0.0)
    bad("gateway.position_jump_deg", "position_jump_deg > 0", rad(p.position_jump, ""));
  if (!std::isfinite(p.period_s) || p.period_s <= 0.0)
    bad("run.gateway_period_s", "a gateway period > 0 s", num(p.period_s) + " s");
  return out;
}

std::vector<ParamProblem> checkGatewayParams(const GatewayParams& p, const BackendRegistry& backends) {
  std::vector<ParamProblem> out = checkGatewayParams(p);
  const BackendInfo* b = backends.find(p.backend);
  if (!b) {
    std::string names;
    for (const auto& n : backends.names()) names += (names.empty() ? "" : " | ") + n;
    out.push_back({"gateway.backend", "one of " + names, "'" + p.backend + "'"});
  } else {
    b->check(p, out);
  }
  return out;
}

GatewayParams loadGatewayParams(const Node& root, const RunConfig& run, const BackendRegistry& backends) {
  GatewayParams p;

  const auto cluster = root.child("cluster");
  p.count = static_cast<int>(cluster.integer("count", Range{kMinCmgs, static_cast<double>(kMaxCmgs)}));
  p.wheel_speed_nominal = cluster.number("wheel_speed_rad_s", Range{0.0, kInf}, "rad/s");

  const auto initial = root.optional_child("initial");
  const std::size_t n = p.count >= 1 ? static_cast<std::size_t>(p.count) : 0;
  const std::vector<double> g0 = initial.numbers("gimbal_deg", std::vector<double>(n, 0.0), n, n,
                                                 Range{-kInf, kInf}, "deg");
  p.gimbal_angle_init = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < g0.size() && i < n; ++i)
    p.gimbal_angle_init(static_cast<Eigen::Index>(i)) = g0[i] * kDeg;
  if (initial.has("gimbal_rate_deg_s")) {
    const std::vector<double> r0 = initial.numbers("gimbal_rate_deg_s", n, n, Range{-kInf, kInf}, "deg/s");
    if (r0.size() == n) {
      p.gimbal_rate_init = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) p.gimbal_rate_init(static_cast<Eigen::Index>(i)) = r0[i] * kDeg;
    }
  }
  p.stepper_angle_init = initial.number("stepper_deg", 0.0, Range{-kInf, kInf}, "deg") * kDeg;

  // Lockstep: the drives move with the gateway's cycles (e.g. the emulator's cycle registers).
  p.lockstep = run.clock == ClockMode::kLockstep;
  p.period_s = run.gateway_period_s;

  const auto gw = root.child("gateway");
  p.backend = gw.choice("backend", "sim", backends.names());
  p.position_jump = gw.number("position_jump_deg", p.position_jump / kDeg, Range{1e-6, 360.0}, "deg") * kDeg;
  p.watchdog_s = gw.number("watchdog_s", 0.1, Range{1e-6, 3600.0}, "s");
  const std::string policy = gw.choice("over_limit", "reject", {"reject", "clamp"});
  p.over_limit = policy == "clamp" ? OverLimitPolicy::kClamp : OverLimitPolicy::kReject;
  p.resume = gw.choice("resume", "holdoff", {"holdoff", "rearm"}) == "rearm" ? ResumePolicy::kRearm
                                                                           : ResumePolicy::kHoldoff;
  p.resume_holdoff_s = gw.number("resume_holdoff_s", p.resume_holdoff_s, Range{0.0, 3600.0}, "s");
  p.allowed_sources = gw.texts("allowed_sources", {});

  const auto g = gw.optional_child("gimbal");
  // One mode for the whole cluster, so not a per-drive key.
  p.gimbal_mode = g.choice("mode", "rate", {"rate", "torque"}) == "torque" ? GimbalMode::kTorque : GimbalMode::kRate;
  p.gimbal = read_gimbal(g, GimbalDriveParams{});
  if (gw.has("gimbal_drives")) {
    for (const Node& d : gw.list("gimbal_drives", n, n)) p.gimbal_drives.push_back(read_gimbal(d, p.gimbal));
  }

  const StepperParams sd;
  const auto s = gw.optional_child("stepper");
  p.stepper.step_angle = s.number("step_angle_deg", sd.step_angle / kDeg, Range{1e-9, 360.0}, "deg") * kDeg;
  p.stepper.microsteps = s.integer("microsteps", sd.microsteps, Range{1, 1e6});
  p.stepper.gear_ratio = s.number("gear_ratio", sd.gear_ratio, Range{1e-6, 1e6});
  p.stepper.rate_max = s.number("rate_max_deg_s", sd.rate_max / kDeg, Range{1e-9, 1e6}, "deg/s") * kDeg;
  p.stepper.pulse_rate_max = s.number("max_pulse_rate_hz", sd.pulse_rate_max, Range{0.0, 1e9}, "Hz");
  p.stepper.pulse_ramp = s.number("pulse_ramp_hz_s", sd.pulse_ramp, Range{0.0, 1e12}, "Hz/s");
  const std::vector<double> lim = s.numbers("angle_limits_deg", {sd.angle_min / kDeg, sd.angle_max / kDeg},
                                            2, 2, Range{-1e9, 1e9}, "deg");
  if (lim.size() == 2) {
    p.stepper.angle_min = lim[0] * kDeg;
    p.stepper.angle_max = lim[1] * kDeg;
  }
  p.stepper.home_offset = s.number("home_offset_deg", sd.home_offset / kDeg, Range{-1e9, 1e9}, "deg") * kDeg;
  p.stepper.slip_limit = s.integer("slip_limit_microsteps", sd.slip_limit, Range{0, 1e12});
  p.stepper.sign = static_cast<int>(s.integer("sign", sd.sign, Range{-1, 1}));
  if (p.stepper.sign == 0) s.fail("sign", "+1 or -1", "0");
  p.stepper.command_lsb = s.number("command_lsb", sd.command_lsb, Range{0.0, 1e9});
  p.stepper.unit_id = static_cast<int>(s.integer("unit_id", sd.unit_id, Range{0, 247}));

  const WheelParams wd;
  const auto w = gw.optional_child("wheels");
  p.wheels.commanded = w.boolean("commanded", wd.commanded);
  p.wheels.speed_max = w.number("speed_max_rad_s", wd.speed_max, Range{1e-9, 1e6}, "rad/s");
  p.wheels.accel_max = w.number("accel_max_rad_s2", wd.accel_max, Range{1e-9, 1e9}, "rad/s^2");
  p.wheels.map = read_map(w, wd.map);

  // Each backend reads its own section.
  for (const auto& b : backends.all()) b.load(gw, p);

  // Cross-field checks the reader cannot do key by key, reported in the user's degrees.
  if (lim.size() == 2 && !(lim[0] < lim[1]))
    s.fail("angle_limits_deg", "[min, max] with min < max", "[" + num(lim[0]) + ", " + num(lim[1]) + "]");
  else if (p.stepper_angle_init < p.stepper.angle_min || p.stepper_angle_init > p.stepper.angle_max)
    initial.fail("stepper_deg",
                 "an angle within gateway.stepper.angle_limits_deg [" + num(p.stepper.angle_min / kDeg) +
                     ", " + num(p.stepper.angle_max / kDeg) + "] deg",
                 num(p.stepper_angle_init / kDeg));
  // The rest (per-drive mapping, the backend's needs) is checkGatewayParams', reported
  // here with the same keys so a file is refused before anything starts.
  if (p.count >= kMinCmgs && p.count <= kMaxCmgs && (p.gimbal_drives.empty() || p.gimbal_drives.size() == n))
    for (const auto& pr : checkGatewayParams(p, backends)) {
      const bool loader_has_it = pr.key.rfind("initial.", 0) == 0 || pr.key.rfind("cluster.", 0) == 0 ||
                                 pr.key == "gateway.stepper.angle_limits_deg";
      if (!loader_has_it) root.fail(pr.key, pr.expected, pr.found);
    }
  return p;
}

}  // namespace hil::gateway
