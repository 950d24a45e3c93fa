// Actuator gateway parameters, datasheet style: default, unit, meaning.
//
// SI units and radians inside; the YAML keys that carry degrees say so
// (rate_max_deg_s) and loadGatewayParams converts them.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hil::config {
class Node;
}

namespace hil::gateway {

namespace detail {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace detail

/// One SGCMG gimbal drive: a rate servo (yaml: gateway.gimbal).
struct GimbalDriveParams {
  /// 60 deg/s, rad/s. Largest gimbal rate the drive accepts (|cmd| above it is over limit).
  double rate_max = 60.0 * detail::kDeg;
  /// 1e5 deg/s^2, rad/s^2. Largest rate change of the servo. +inf = ideal (rate steps at
  /// once); only from code, the YAML reader takes finite numbers (use a large one).
  double accel_max = 1.0e5 * detail::kDeg;
  /// 0, counts/rev. Encoder resolution of the MEASURED angle; 0 = ideal, no quantisation.
  std::int64_t encoder_counts_per_rev = 0;
};

/// The stepper that rotates the whole cluster about body z (yaml: gateway.stepper).
struct StepperParams {
  /// 1.8 deg, rad. Full-step angle of the motor (after any gearbox).
  double step_angle = 1.8 * detail::kDeg;
  /// 256, 1. Microsteps per full step; the position is counted in whole microsteps.
  std::int64_t microsteps = 256;
  /// 60 deg/s, rad/s. Largest stepper rate (pulse rate * microstep angle) accepted.
  double rate_max = 60.0 * detail::kDeg;
  /// -180 deg, rad. Lower soft limit of the reported angle; the stepper stops exactly there.
  double angle_min = -180.0 * detail::kDeg;
  /// +180 deg, rad. Upper soft limit of the reported angle; the stepper stops exactly there.
  double angle_max = 180.0 * detail::kDeg;
  /// 0 deg, rad. Angle at microstep 0: angle = microsteps * microstep_angle + home_offset.
  double home_offset = 0.0;

  /// step_angle / microsteps, rad.
  double microstep_angle() const { return step_angle / static_cast<double>(microsteps); }
  /// Soft limits as whole microstep positions: the innermost microsteps within
  /// [angle_min, angle_max] (a limit on a microstep, to rounding, is that microstep).
  std::int64_t microsteps_min() const;
  std::int64_t microsteps_max() const;
};

/// What to do with a command whose rate exceeds a drive limit (yaml: gateway.over_limit).
enum class OverLimitPolicy {
  kReject,  ///< "reject" (default): refuse the whole command, count kOverLimit
  kClamp,   ///< "clamp": clamp each rate to its drive's limit, accept, flag it
};

/// Everything the gateway needs.
struct GatewayParams {
  /// 4, 1. Number of SGCMGs N (yaml: cluster.count).
  int count = 4;
  /// empty = all zero, rad (size N). Gimbal angles at start (yaml: initial.gimbal_deg).
  Eigen::VectorXd gimbal_angle_init;
  /// 0, rad. Stepper angle at start, rounded to a whole microstep (yaml: initial.stepper_deg).
  double stepper_angle_init = 0.0;
  /// 1047.2 rad/s. Flywheel speed, constant for the GCMG (yaml: cluster.wheel_speed_rad_s).
  double wheel_speed_nominal = 1047.2;
  GimbalDriveParams gimbal;  ///< the same drive on every gimbal
  StepperParams stepper;
  /// 0.1 s. No accepted command for longer than this -> SAFE (yaml: gateway.watchdog_s).
  double watchdog_s = 0.1;
  /// reject. Over-limit command handling (yaml: gateway.over_limit: reject | clamp).
  OverLimitPolicy over_limit = OverLimitPolicy::kReject;
  /// "sim". Drive backend; only the software drive models exist (yaml: gateway.backend).
  std::string backend = "sim";
};

/// One refused parameter: the YAML key it comes from, what was expected, what was found.
struct ParamProblem {
  std::string key;       ///< e.g. "gateway.stepper.microsteps"
  std::string expected;  ///< e.g. "microsteps >= 1"
  std::string found;     ///< e.g. "0"
  /// "expected EXPECTED, got FOUND (KEY)"
  std::string str() const;
};

/// Every problem of `p` (empty when the gateway can be built from it). Never throws.
std::vector<ParamProblem> checkGatewayParams(const GatewayParams& p);

/// Reads cluster.count, cluster.wheel_speed_rad_s, section `initial` (gimbal_deg,
/// stepper_deg) and section `gateway`:
///   backend: sim                     # only sim is built
///   watchdog_s: 0.1
///   over_limit: reject               # reject | clamp
///   gimbal:  {rate_max_deg_s: 60, accel_max_deg_s2: 1.0e5, encoder_counts_per_rev: 0}
///   stepper: {step_angle_deg: 1.8, microsteps: 256, rate_max_deg_s: 60,
///             angle_limits_deg: [-180, 180], home_offset_deg: 0}
/// Problems are recorded on the document (Node::fail); nothing is thrown. Other keys
/// of `cluster` belong to the plant and are not read here.
GatewayParams loadGatewayParams(const hil::config::Node& root);

}  // namespace hil::gateway
