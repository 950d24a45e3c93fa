// Actuator gateway parameters, datasheet style: default, unit, meaning. Each key is
// declared once, in visit() (src/params.cpp): its YAML key, range, unit and meaning, from
// which the loader, checkGatewayParams and the README's gateway tables follow.
//
// SI units and radians inside; the YAML keys that carry degrees say so
// (rate_max_deg_s) and loadGatewayParams converts them. "Drive units" are what a
// drive's registers hold (rpm, counts/s, 0.1 deg/s, ...) on the MOTOR side of its
// gearbox; the mapping (drive_map.hpp) converts them to the CMG's SI values.
#pragma once

#include <Eigen/Core>

#include <any>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hil/config/params.hpp"
#include "hil/run/run_config.hpp"

namespace hil::gateway {

namespace detail {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace detail

/// Unit of a drive's velocity registers (motor side).
enum class VelocityUnit {
  kRadS,     ///< "rad_s"
  kDegS,     ///< "deg_s"
  kRpm,      ///< "rpm"
  kCountsS,  ///< "counts_s": encoder counts per second (needs encoder_counts_per_rev > 0)
};

inline constexpr config::Named<VelocityUnit> kVelocityUnitTable[] = {{VelocityUnit::kRadS, "rad_s"},
                                                                      {VelocityUnit::kDegS, "deg_s"},
                                                                      {VelocityUnit::kRpm, "rpm"},
                                                                      {VelocityUnit::kCountsS, "counts_s"}};
/// YAML names of command_unit and feedback_unit.
inline constexpr config::Names<VelocityUnit> kVelocityUnits{kVelocityUnitTable};

/// How one drive is mounted and what its registers mean (gimbal or wheel drive).
struct DriveMapParams {
  /// -1 = the drive's own index, 1. Which CMG (0-based) this drive moves (yaml: cmg, 1-based).
  int cmg = -1;
  /// +1, 1. Motor direction relative to the CMG's positive direction (P1 eq. 30 signs).
  int sign = 1;
  /// 0 deg, rad. CMG angle when the drive's position register reads 0 counts.
  double zero_offset = 0.0;
  /// 1, motor revs per CMG rev. Gearbox between motor (drive units) and gimbal/wheel.
  double gear_ratio = 1.0;
  /// 0, counts per MOTOR rev. Encoder resolution; 0 = ideal (sim only, no quantisation).
  std::int64_t encoder_counts_per_rev = 0;
  /// rad_s. Unit of the target-velocity register.
  VelocityUnit command_unit = VelocityUnit::kRadS;
  /// 0, command_unit per LSB. Register resolution; 0 = continuous (sim only).
  double command_lsb = 0.0;
  /// rad_s. Unit of the actual-velocity register.
  VelocityUnit feedback_unit = VelocityUnit::kRadS;
  /// 0, feedback_unit per LSB; 0 = continuous (sim only).
  double feedback_lsb = 0.0;
  /// 1, 1. Address of this drive on its field bus (Modbus unit id; field-bus backends only).
  int unit_id = 1;
  /// 0 N m at the MOTOR; 0 = unknown. Motor rated torque (CiA 402 0x6076): the target and
  /// actual torque registers hold per mille of it. Torque mode on a field bus needs it
  /// (yaml: gateway.gimbal.rated_torque_Nm; gimbal drives only).
  double rated_torque = 0.0;
};

/// How the gimbal drives are commanded (yaml: gateway.gimbal.mode).
enum class GimbalMode {
  kRate,    ///< "rate" (default): rate servos execute gimbal_rate_cmd
  kTorque,  ///< "torque": torque amplifiers execute gimbal_torque_cmd; the plant holds the gimbal dynamics
};

inline constexpr config::Named<GimbalMode> kGimbalModeTable[] = {{GimbalMode::kRate, "rate"},
                                                                  {GimbalMode::kTorque, "torque"}};
/// YAML names of gateway.gimbal.mode.
inline constexpr config::Names<GimbalMode> kGimbalModes{kGimbalModeTable};

/// One SGCMG gimbal drive: a rate servo, or a torque amplifier in torque mode
/// (yaml: gateway.gimbal, per drive gateway.gimbal_drives[i]).
struct GimbalDriveParams {
  /// 60 deg/s, rad/s. Largest gimbal rate the drive accepts (|cmd| above it is over limit).
  /// Rate mode only: in torque mode the rates of a command are for monitoring.
  double rate_max = 60.0 * detail::kDeg;
  /// 1 N m. Torque mode: largest gimbal-axis torque the drive accepts (|cmd| above it is
  /// over limit); its amplifier never applies more.
  double torque_max = 1.0;
  /// 1e5 deg/s^2, rad/s^2. Largest rate change of the servo. +inf = ideal (rate steps at
  /// once); only from code, the YAML reader takes finite numbers (use a large one).
  double accel_max = 1.0e5 * detail::kDeg;
  /// 0 Hz. Velocity-loop bandwidth of the servo (first-order lag after the accel limit);
  /// 0 = infinite (the rate follows the accel-limited ramp exactly).
  double bandwidth_hz = 0.0;
  /// 1 deg. SAFE when a moving drive's encoder shows no change although the setpoints
  /// integrate to more than this since its last change (frozen encoder); 0 = off.
  /// Rate mode only (torque mode has no rate setpoints to integrate).
  double freeze_check = 1.0 * detail::kDeg;
  DriveMapParams map;  ///< mounting and register scaling
  /// 0, counts/rev of the CMG. Legacy alias of map.encoder_counts_per_rev with gear 1
  /// (yaml: gateway.gimbal.encoder_counts_per_rev); the loader stores it in map.
  std::int64_t encoder_counts_per_rev = 0;
};

/// The stepper that rotates the whole cluster about body z (yaml: gateway.stepper).
struct StepperParams {
  /// 1.8 deg, rad. Full-step angle of the motor.
  double step_angle = 1.8 * detail::kDeg;
  /// 256, 1. Microsteps per full step; the position is counted in whole microsteps.
  std::int64_t microsteps = 256;
  /// 1, motor revs per cluster rev. Gearbox between stepper motor and cluster.
  double gear_ratio = 1.0;
  /// 60 deg/s, rad/s. Largest stepper rate (pulse rate * microstep angle) accepted.
  double rate_max = 60.0 * detail::kDeg;
  /// 0 Hz (microsteps/s); 0 = no limit beyond rate_max. Pulse generator limit; rate_max
  /// must not ask for more.
  double pulse_rate_max = 0.0;
  /// 0 Hz/s (microsteps/s^2); 0 = none (the pulse rate steps, P1's impulsive stepper).
  /// Ramp of the pulse rate, so the motor does not stall when the rate changes.
  double pulse_ramp = 0.0;
  /// -180 deg, rad. Lower soft limit of the reported angle; the stepper stops exactly there.
  double angle_min = -180.0 * detail::kDeg;
  /// +180 deg, rad. Upper soft limit of the reported angle; the stepper stops exactly there.
  double angle_max = 180.0 * detail::kDeg;
  /// 0 deg, rad. Angle at microstep 0: angle = microsteps * microstep_angle + home_offset.
  double home_offset = 0.0;
  /// 16 microsteps; 0 = off. SAFE when the position feedback and the pulses sent differ
  /// by more than this (lost steps).
  std::int64_t slip_limit = 16;
  /// +1. Direction of the position register relative to the cluster angle (field-bus backends).
  int sign = 1;
  /// 0 pulses/s per LSB; 0 = continuous. Resolution of the pulse-rate register (field-bus backends).
  double command_lsb = 0.0;
  /// 5, 1. Address of the stepper drive on its field bus (Modbus unit id; field-bus backends only).
  int unit_id = 5;

  /// step_angle / (microsteps * gear_ratio), rad at the cluster.
  double microstep_angle() const {
    return step_angle / (static_cast<double>(microsteps) * gear_ratio);
  }
  /// Soft limits as whole microstep positions: the innermost microsteps within
  /// [angle_min, angle_max] (a limit on a microstep, to rounding, is that microstep).
  std::int64_t microsteps_min() const;
  std::int64_t microsteps_max() const;
};

/// Flywheel drives (yaml: gateway.wheels). GCMG: fixed at the nominal speed; VSCMG:
/// the command's wheel_speed_cmd is executed.
struct WheelParams {
  /// false. true: wheel_speed_cmd (size N) drives the wheels (VSCMG); false: commands are
  /// checked but the wheels hold cluster.wheel_speed_rad_s (GCMG).
  bool commanded = false;
  /// 1200 rad/s. Largest wheel speed accepted (|cmd| above it is over limit).
  double speed_max = 1200.0;
  /// 100 rad/s^2. Largest wheel speed change.
  double accel_max = 100.0;
  /// Mounting and scaling of every wheel drive (unit id of wheel i = map.unit_id + i).
  DriveMapParams map{-1, 1, 0.0, 1.0, 0, VelocityUnit::kRpm, 0.0, VelocityUnit::kRpm, 0.0, 11};
};

/// What to do with a command whose rate exceeds a drive limit (yaml: gateway.over_limit).
enum class OverLimitPolicy {
  kReject,  ///< "reject" (default): refuse the whole command, count kOverLimit
  kClamp,   ///< "clamp": clamp each rate to its drive's limit, accept, flag it
};

/// How the gateway leaves SAFE once its cause is gone (yaml: gateway.resume).
enum class ResumePolicy {
  kHoldoff,  ///< "holdoff" (default): after valid commands for resume_holdoff_s
  kRearm,    ///< "rearm": only on an EmergencyStop release (engaged = false)
};

inline constexpr config::Named<OverLimitPolicy> kOverLimitTable[] = {{OverLimitPolicy::kReject, "reject"},
                                                                     {OverLimitPolicy::kClamp, "clamp"}};
/// YAML names of gateway.over_limit.
inline constexpr config::Names<OverLimitPolicy> kOverLimitPolicies{kOverLimitTable};
inline constexpr config::Named<ResumePolicy> kResumeTable[] = {{ResumePolicy::kHoldoff, "holdoff"},
                                                               {ResumePolicy::kRearm, "rearm"}};
/// YAML names of gateway.resume.
inline constexpr config::Names<ResumePolicy> kResumePolicies{kResumeTable};

/// Each drive backend's own parameters (its section of `gateway`, e.g. gateway.modbus),
/// by backend name: a backend's declarations fill its struct here and its check and
/// factory read it back (backend_registry.hpp), so the shared parameters know no backend.
/// Copyable like the rest of GatewayParams.
class BackendParams {
 public:
  /// The struct of `backend`; a default T when its loader has not run (params built in code).
  template <class T>
  const T& get(const std::string& backend) const {
    const auto it = m_.find(backend);
    if (it != m_.end())
      if (const T* v = std::any_cast<T>(&it->second)) return *v;
    static const T defaults{};
    return defaults;
  }
  /// The struct of `backend` to fill in (default-constructed on first use).
  template <class T>
  T& edit(const std::string& backend) {
    std::any& a = m_[backend];
    if (!std::any_cast<T>(&a)) a = T{};
    return *std::any_cast<T>(&a);
  }

 private:
  std::map<std::string, std::any> m_;
};

/// Everything the gateway needs.
struct GatewayParams {
  /// 4, 1. Number of SGCMGs N (yaml: cluster.count, kMinCmgs..kMaxCmgs as for the core).
  int count = 4;
  /// empty = all zero, rad (size N). Gimbal angles at start (yaml: initial.gimbal_deg).
  Eigen::VectorXd gimbal_angle_init;
  /// empty = at rest, rad/s (size N). Gimbal rates at start; the sim drives start
  /// moving at them (yaml: initial.gimbal_rate_deg_s, P2 Table 2).
  Eigen::VectorXd gimbal_rate_init;
  /// 0, rad. Stepper angle at start, rounded to a whole microstep (yaml: initial.stepper_deg).
  double stepper_angle_init = 0.0;
  /// 1047.2 rad/s. Flywheel speed at start, constant for the GCMG (yaml: cluster.wheel_speed_rad_s).
  double wheel_speed_nominal = 1047.2;
  /// rate. How every gimbal drive is commanded (yaml: gateway.gimbal.mode: rate | torque).
  /// torque: the drives apply gimbal torques (sim: an ideal amplifier measuring no gimbal
  /// motion; modbus: CiA 402 cyclic synchronous torque, the drives' measured torques,
  /// angles and rates reported); the plant integrates the gimbal dynamics from the torques.
  GimbalMode gimbal_mode = GimbalMode::kRate;
  GimbalDriveParams gimbal;  ///< every gimbal drive, unless gimbal_drives says otherwise
  /// empty = N copies of `gimbal` (drive i moves CMG i). Else exactly N drives.
  std::vector<GimbalDriveParams> gimbal_drives;
  StepperParams stepper;
  WheelParams wheels;
  /// 0.1 s. No accepted command for longer than this -> SAFE (yaml: gateway.watchdog_s).
  double watchdog_s = 0.1;
  /// 30 s. Arming: from the first contact until the first accepted command the gateway
  /// is arming, not SAFE (the controller may still be starting); no command within this
  /// time is a watchdog SAFE (run.start_timeout_s, the peers' start allowance).
  double arming_timeout_s = 30.0;
  /// holdoff. How SAFE is left once its cause is gone (yaml: gateway.resume).
  ResumePolicy resume = ResumePolicy::kHoldoff;
  /// 0.2 s. holdoff: valid commands must have been accepted this long (yaml: gateway.resume_holdoff_s).
  double resume_holdoff_s = 0.2;
  /// reject. Over-limit command handling (yaml: gateway.over_limit: reject | clamp).
  OverLimitPolicy over_limit = OverLimitPolicy::kReject;
  /// empty = any. Header.source values accepted (yaml: gateway.allowed_sources).
  std::vector<std::string> allowed_sources;
  /// 2 deg, rad. Position-jump check: a gimbal or stepper position that moved between two
  /// readouts by more than this plus its rate_max times the time between them (a drive
  /// restarted or was moved while unseen) is SAFE until an EmergencyStop release
  /// (yaml: gateway.position_jump_deg).
  double position_jump = 2.0 * detail::kDeg;
  /// "sim". Drive backend, a name of the backend registry (yaml: gateway.backend).
  std::string backend = "sim";
  /// Every backend's own section (gateway.sim, gateway.modbus, ...).
  BackendParams backend_params;
  /// true. Lockstep: the drives move only with the gateway's cycles (field buses: through
  /// the emulator's cycle registers); false: they run on their own clock (yaml: run.clock;
  /// hil-gateway sets it from --clock).
  bool lockstep = true;
  /// 0.01 s. The gateway's cycle in realtime (run.gateway_period_s, default run.dt_s; set
  /// by hil-gateway); backends derive timing defaults from it.
  double period_s = 0.01;

  /// Gimbal drive i (0 <= i < count): gimbal_drives[i], or `gimbal` moving CMG i.
  GimbalDriveParams drive(int i) const;
};

class BackendRegistry;

/// Declares every key the gateway reads of section `gateway` (key, default, range, unit,
/// meaning; params.hpp of hil::config): the shared keys, then, with a registry, the
/// backend's name among its names and every backend's own section (gateway.NAME, declared
/// by the backend). Without one (the Gateway core, which knows no backend) the backend
/// keys are left out. hil::gateway::visit(v, p) (backends.hpp) declares with every
/// backend of the build: the README's gateway tables come from it.
void visit(config::Visitor& v, GatewayParams& p, const BackendRegistry* backends);

/// Every problem of the parameters all backends share: the declarations and the rules
/// across keys (file empty, the YAML key, expected, found; empty when a Gateway can be
/// built from them with a backend of its caller's). Never throws.
std::vector<config::Issue> checkGatewayParams(const GatewayParams& p);
/// The same, plus gateway.backend against the registry, every backend's section and the
/// selected backend's own rules (empty when the gateway and its backend can be built).
/// Never throws.
std::vector<config::Issue> checkGatewayParams(const GatewayParams& p, const BackendRegistry& backends);

/// Reads cluster.count, cluster.wheel_speed_rad_s, section `initial` (gimbal_deg,
/// stepper_deg), run.clock (lockstep) and section `gateway` by its declarations (every
/// registered backend's section too, so one file may carry them all and switch with
/// gateway.backend alone). The README's gateway tables list every key. Problems,
/// checkGatewayParams(p, backends)' included, are recorded on the document (file, key,
/// expected, found); nothing is thrown. Other keys of `cluster` and `run` belong to
/// other components and are not read here. hil::gateway::loadGatewayParams(root, run)
/// (backends.hpp) calls this with every backend of the build.
GatewayParams loadGatewayParams(const hil::config::Node& root, const RunConfig& run,
                                const BackendRegistry& backends);

}  // namespace hil::gateway
