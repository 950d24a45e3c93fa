// The gateway's keys declared once (visit): the Reader, the Checker and the README
// tables follow from these declarations (hil/config/params.hpp). What no single key can
// say (CMGs moved once each, the stepper's limits on whole microsteps, the initial
// stepper angle within them) is a rule across keys in check_rules().
#include "hil/gateway/params.hpp"

#include "hil/config/config.hpp"
#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"
#include "hil/gateway/backend_registry.hpp"
#include "hil/gateway/drive_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

namespace hil::gateway {

namespace {

using detail::kDeg;
using hil::config::Issue;
using hil::config::Node;
using hil::config::Opt;
using hil::config::Range;
using hil::config::Size;
using hil::config::Visitor;
using hil::config::units::deg;
using hil::config::units::deg_s;
using hil::config::units::deg_s2;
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

// Mounting and register scaling: gateway.gimbal, each gateway.gimbal_drives entry (which
// alone says which CMG it moves) and gateway.wheels.
void visit_map(Visitor& v, DriveMapParams& m, bool per_drive) {
  if (per_drive) {
    std::optional<int> cmg;  // 1-based in the file, 0-based inside; none: the drive's own index
    if (m.cmg >= 0) cmg = m.cmg + 1;
    v.integer("cmg", cmg, {1, static_cast<double>(kMaxCmgs)}, "the CMG this drive moves (1-based), each CMG once",
              Opt::shown_as("drive i"));
    m.cmg = cmg ? *cmg - 1 : -1;
  }
  v.integer("sign", m.sign, {-1, 1}, "motor direction relative to the CMG's positive direction, +1 or -1 (P1 eq. 30 signs)");
  v.number("zero_offset_deg", m.zero_offset, {-1e6, 1e6}, deg, "CMG angle when the position register reads 0 counts");
  v.number("gear_ratio", m.gear_ratio, {1e-6, 1e6}, "-", "gearbox: motor revs per gimbal (wheel) rev");
  v.integer("encoder_counts_per_rev", m.encoder_counts_per_rev, {0, 1e12},
            "encoder counts per MOTOR rev; 0 = ideal (sim only, no quantisation)");
  v.choice("command_unit", m.command_unit, kVelocityUnits, "unit of the target-velocity register, motor side");
  v.number("command_lsb", m.command_lsb, {0.0, 1e9}, "",
           "target-velocity resolution, command_unit per LSB; 0 = continuous (sim only)");
  v.choice("feedback_unit", m.feedback_unit, kVelocityUnits, "unit of the actual-velocity register, motor side");
  v.number("feedback_lsb", m.feedback_lsb, {0.0, 1e9}, "",
           "actual-velocity resolution, feedback_unit per LSB; 0 = continuous (sim only)");
  v.integer("unit_id", m.unit_id, {0, 247},
            per_drive ? "this drive's field-bus address (Modbus unit id)"
                      : "field-bus address (Modbus unit id) of drive 1; drive i is at unit_id + i - 1");
}

// One gimbal drive: gateway.gimbal and each gateway.gimbal_drives entry.
void visit_gimbal(Visitor& v, GimbalDriveParams& g, bool per_drive) {
  v.number("rate_max_deg_s", g.rate_max, {1e-9, 1e6}, deg_s,
           "largest gimbal rate accepted (|cmd| above it is over limit); rate mode");
  v.number("accel_max_deg_s2", g.accel_max, {1e-9, kInf}, deg_s2,
           "largest rate change of the servo, also the ramp to zero in SAFE (+inf, ideal, from code only)",
           Opt::infinite_is_ideal());
  v.number("bandwidth_hz", g.bandwidth_hz, {0.0, 1e6}, "Hz",
           "velocity-loop bandwidth (first-order lag after the accel limit); 0 = ideal");
  v.number("freeze_check_deg", g.freeze_check, {0.0, 1e6}, deg,
           "SAFE when a moving drive's encoder shows no change although its setpoints integrate to more than this "
           "(frozen encoder; rate mode); 0 = off");
  v.number("torque_max_Nm", g.torque_max, {1e-9, 1e6}, "N m",
           "torque mode: largest gimbal torque accepted; the amplifier never applies more");
  v.number("rated_torque_Nm", g.map.rated_torque, {0.0, 1e6}, "N m",
           "torque mode on a field bus: the motor's rated torque (CiA 402 0x6076, checked at enable), the unit "
           "of the torque registers (per mille); 0 = unknown (sim only)");
  visit_map(v, g.map, per_drive);
}

// The issues of `more` at keys `out` has none at yet, appended to `out` (a rule across
// keys, or a backend's, says nothing new about a value its declaration refused).
void merge(std::vector<Issue>& out, const std::vector<Issue>& more) {
  std::set<std::string> seen;
  for (const auto& i : out) seen.insert(i.key);
  for (const auto& i : more)
    if (!seen.count(i.key)) out.push_back(i);
}

// The rules across keys of the shared parameters (cross-field; the ranges are the
// declarations').
std::vector<Issue> check_rules(const GatewayParams& p) {
  std::vector<Issue> out;
  auto bad = [&](const std::string& key, const std::string& expected, const std::string& found) {
    out.push_back({"", key, expected, found});
  };
  // cluster and initial (both read through the core's declarations): the gateway holds
  // copies, checked again here for a GatewayParams built in code.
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

  const bool per_drive = !p.gimbal_drives.empty();
  std::set<int> cmgs;
  // Without a per-drive list every drive is `gimbal`: check it once.
  const int checked_drives = per_drive ? p.count : 1;
  const bool drives_ok = p.count >= kMinCmgs && p.count <= kMaxCmgs &&
                         (!per_drive || static_cast<int>(p.gimbal_drives.size()) == p.count);
  for (int i = 0; drives_ok && i < checked_drives; ++i) {
    const GimbalDriveParams g = p.drive(i);
    const std::string key = per_drive ? "gateway.gimbal_drives[" + std::to_string(i) + "]" : "gateway.gimbal";
    if (g.encoder_counts_per_rev < 0)  // the legacy field, set in code only
      bad("gateway.gimbal.encoder_counts_per_rev", "encoder_counts_per_rev >= 0 (0 = ideal)",
          std::to_string(g.encoder_counts_per_rev));
    if (g.map.cmg < 0 || g.map.cmg >= p.count)
      bad(key + ".cmg", "a CMG in [1, " + std::to_string(p.count) + "]", std::to_string(g.map.cmg + 1));
    else if (!cmgs.insert(g.map.cmg).second)
      bad(key + ".cmg", "each CMG moved by exactly one drive", "CMG " + std::to_string(g.map.cmg + 1) + " twice");
    if (g.map.sign == 0) bad(key + ".sign", "sign +1 or -1", "0");
    if ((g.map.command_unit == VelocityUnit::kCountsS || g.map.feedback_unit == VelocityUnit::kCountsS) &&
        g.map.encoder_counts_per_rev <= 0)
      bad(key + ".encoder_counts_per_rev", "encoder_counts_per_rev > 0 for counts_s units",
          std::to_string(g.map.encoder_counts_per_rev));
  }

  const StepperParams& s = p.stepper;
  if (s.pulse_rate_max > 0.0 && valid_stepper_scale(s) && s.rate_max / s.microstep_angle() > s.pulse_rate_max * (1 + 1e-12))
    bad("gateway.stepper.rate_max_deg_s",
        "rate_max within max_pulse_rate_hz (" + num(s.pulse_rate_max * s.microstep_angle() / kDeg) + " deg/s)",
        num(s.rate_max / kDeg) + " deg/s = " + num(s.rate_max / s.microstep_angle()) + " pulses/s");
  if (s.sign == 0) bad("gateway.stepper.sign", "sign +1 or -1", "0");
  const bool limits_ok = std::isfinite(s.angle_min) && std::isfinite(s.angle_max) && s.angle_min < s.angle_max;
  if (limits_ok && valid_stepper_scale(s) && std::isfinite(s.home_offset)) {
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

  if (p.wheels.commanded && p.wheels.map.sign == 0) bad("gateway.wheels.sign", "sign +1 or -1", "0");
  if (!std::isfinite(p.period_s) || p.period_s <= 0.0)
    bad("run.gateway_period_s", "a gateway period > 0 s", num(p.period_s) + " s");
  return out;
}

// The declarations' issues, then the rules' at keys the declarations left alone.
std::vector<Issue> check_shared(const GatewayParams& p, const BackendRegistry* backends) {
  GatewayParams copy = p;  // visit takes the struct by reference; a check never changes it
  std::vector<Issue> out = config::check([&](Visitor& v) { visit(v, copy, backends); });
  merge(out, check_rules(p));
  return out;
}

}  // namespace

void visit(Visitor& v, GatewayParams& p, const BackendRegistry* backends) {
  const auto n = static_cast<std::size_t>(std::max(p.count, 0));
  v.section("gateway", "command checks, SAFE, the drives' limits, mounting and scaling, read by the gateway", [&] {
    if (backends)
      v.choice("backend", p.backend, backends->names(),
               "the drives: sim, software models; modbus, CiA 402 drives over Modbus TCP or RTU (each its own "
               "section below)");
    v.number("watchdog_s", p.watchdog_s, {1e-6, 3600.0}, "s", "no accepted command for longer than this: SAFE");
    v.choice("resume", p.resume, kResumePolicies,
             "how SAFE is left once its cause is gone: holdoff, after resume_holdoff_s of valid commands; rearm, "
             "only on an EmergencyStop release");
    v.number("resume_holdoff_s", p.resume_holdoff_s, {0.0, 3600.0}, "s",
             "resume holdoff: how long valid commands must have been accepted");
    v.choice("over_limit", p.over_limit, kOverLimitPolicies,
             "a command above a drive limit: reject, refuse it (counted over_limit); clamp, clamp each value to its "
             "drive's limit, accept and flag it");
    v.texts("allowed_sources", p.allowed_sources,
            "process names (participant identities) whose commands are accepted; [] = the run's controllers");
    v.number("position_jump_deg", p.position_jump, {1e-6, 360.0}, deg,
             "a measured position that moved by more than this plus rate_max times the time between two readouts "
             "is SAFE until an EmergencyStop release");
    v.optional_section("gimbal", "every gimbal drive, unless gimbal_drives says otherwise", [&] {
      // One mode for the whole cluster, so not a per-drive key.
      v.choice("mode", p.gimbal_mode, kGimbalModes,
               "rate: the drives execute gimbal_rate_cmd; torque: gimbal_torque_cmd (modbus: CiA 402 cyclic "
               "synchronous torque); one mode for the cluster");
      visit_gimbal(v, p.gimbal, false);
    });
    std::size_t count = p.gimbal_drives.size();
    v.list(
        "gimbal_drives", "one entry per gimbal drive: any of the gimbal keys (defaults from gimbal) and cmg",
        Size::named(n, "N").or_empty(), count, [&](std::size_t k) { p.gimbal_drives.assign(k, p.gimbal); },
        [&](std::size_t i) {
          GimbalDriveParams prototype = p.gimbal;
          visit_gimbal(v, i < p.gimbal_drives.size() ? p.gimbal_drives[i] : prototype, true);
        });
    v.optional_section("stepper", "the stepper that turns the cluster about body z", [&] {
      StepperParams& s = p.stepper;
      v.number("step_angle_deg", s.step_angle, {1e-9, 360.0}, deg, "full-step angle of the motor");
      v.integer("microsteps", s.microsteps, {1, 1e6}, "microsteps per full step; the position counts whole microsteps");
      v.number("gear_ratio", s.gear_ratio, {1e-6, 1e6}, "-", "gearbox: motor revs per cluster rev");
      v.number("rate_max_deg_s", s.rate_max, {1e-9, 1e6}, deg_s,
               "largest stepper rate accepted (pulse rate times microstep angle)");
      v.number("max_pulse_rate_hz", s.pulse_rate_max, {0.0, 1e9}, "Hz",
               "pulse generator limit, microsteps/s (rate_max must not ask for more); 0 = none");
      v.number("pulse_ramp_hz_s", s.pulse_ramp, {0.0, 1e12}, "Hz/s",
               "ramp of the pulse rate, so the motor does not stall; 0 = none (P1's impulsive stepper)");
      v.interval("angle_limits_deg", s.angle_min, s.angle_max, {-1e9, 1e9}, deg,
                 "soft limits of the reported angle; the stepper stops exactly on the limit microstep");
      v.number("home_offset_deg", s.home_offset, {-1e9, 1e9}, deg, "angle at microstep 0");
      v.integer("slip_limit_microsteps", s.slip_limit, {0, 1e12},
                "SAFE when the position feedback and the pulses sent differ by more (lost steps); 0 = off");
      v.integer("sign", s.sign, {-1, 1}, "direction of the position register relative to the cluster angle, +1 or -1");
      v.number("command_lsb", s.command_lsb, {0.0, 1e9}, "",
               "pulse-rate register resolution, pulses/s per LSB; 0 = continuous (sim only)");
      v.integer("unit_id", s.unit_id, {0, 247}, "field-bus address of the stepper drive (Modbus unit id)");
    });
    v.optional_section("wheels", "the flywheel drives", [&] {
      WheelParams& w = p.wheels;
      v.boolean("commanded", w.commanded,
                "true: wheel_speed_cmd drives the wheels (VSCMG); false: commands are checked, the wheels hold "
                "cluster.wheel_speed_rad_s (GCMG)");
      v.number("speed_max_rad_s", w.speed_max, {1e-9, 1e6}, "rad/s", "largest wheel speed accepted");
      v.number("accel_max_rad_s2", w.accel_max, {1e-9, 1e9}, "rad/s^2", "largest wheel speed change");
      visit_map(v, w.map, false);
    });
    if (!backends) return;
    for (const auto& b : backends->all()) {
      const std::string meaning = b.meaning + " (applies with `backend: " + b.name + "`)";
      bool present = false;  // a row of its own in the tables
      v.optional_section(b.name.c_str(), meaning.c_str(), [&] { b.visit(v, p); }, &present);
    }
  });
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

std::vector<Issue> checkGatewayParams(const GatewayParams& p) { return check_shared(p, nullptr); }

std::vector<Issue> checkGatewayParams(const GatewayParams& p, const BackendRegistry& backends) {
  std::vector<Issue> out;
  const BackendInfo* b = backends.find(p.backend);
  if (!b) {
    std::string names;
    for (const auto& n : backends.names()) names += (names.empty() ? "" : " | ") + n;
    out.push_back({"", "gateway.backend", "one of " + names, "'" + p.backend + "'"});
  }
  merge(out, check_shared(p, &backends));
  if (b) {
    std::vector<Issue> mine;
    b->check(p, mine);
    merge(out, mine);
  }
  return out;
}

GatewayParams loadGatewayParams(const Node& root, const RunConfig& run, const BackendRegistry& backends) {
  GatewayParams p;

  // The cluster as the core declares it (key, range, unit): the gateway refuses what the
  // plant and the controller refuse, with the same words.
  const core::ClusterParams cluster = core::loadClusterParams(root);
  p.count = cluster.count;
  p.wheel_speed_nominal = cluster.wheel_speed;

  // The actuators at t = 0 as the core declares them, the plant's own declaration.
  const std::size_t n = p.count >= 1 ? static_cast<std::size_t>(p.count) : 0;
  const core::InitialActuators initial = core::loadInitialActuators(root, n);
  p.gimbal_angle_init = initial.gimbal_angle.size() == static_cast<Eigen::Index>(n)
                            ? initial.gimbal_angle
                            : Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (initial.gimbal_rate.size() == static_cast<Eigen::Index>(n) && n > 0) p.gimbal_rate_init = initial.gimbal_rate;
  p.stepper_angle_init = initial.stepper_angle;

  // Lockstep: the drives move with the gateway's cycles (e.g. the emulator's cycle registers).
  p.lockstep = run.clock == ClockMode::kLockstep;
  p.period_s = run.gateway_period_s;
  p.arming_timeout_s = run.start_timeout_s;

  config::read(root, [&](Visitor& v) { visit(v, p, &backends); });

  // The initial stepper angle within the limits, reported in the user's degrees.
  const StepperParams& s = p.stepper;
  if (s.angle_min < s.angle_max && (p.stepper_angle_init < s.angle_min || p.stepper_angle_init > s.angle_max))
    root.optional_child("initial").fail("stepper_deg",
                 "an angle within gateway.stepper.angle_limits_deg [" + num(s.angle_min / kDeg) + ", " +
                     num(s.angle_max / kDeg) + "] deg",
                 num(p.stepper_angle_init / kDeg));
  // Drives on a bus (and their emulators) move in wall time: a scaled run cannot drive them.
  if (run.follows_clock() && p.backend != "sim")
    root.child("run").fail("time_scale",
                           "1 with gateway.backend " + p.backend +
                               " (drives on a bus move in wall time; other scales need gateway.backend sim)",
                           num(run.time_scale));
  // The rules across keys and the backend's needs, with the same keys, so a file is
  // refused before anything starts; an issue at a key already refused is left out.
  if (p.count >= kMinCmgs && p.count <= kMaxCmgs && (p.gimbal_drives.empty() || p.gimbal_drives.size() == n))
    config::record(root, checkGatewayParams(p, backends));
  return p;
}

}  // namespace hil::gateway
