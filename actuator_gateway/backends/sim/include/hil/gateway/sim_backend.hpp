// The `sim` drive backend: the drives as software models (drive_models.hpp), with
// injected faults from its section gateway.sim. No I/O. Registered by name in
// actuator_gateway/backends/CMakeLists.txt.
#pragma once

#include "hil/gateway/backend_registry.hpp"
#include "hil/gateway/drive_backend.hpp"
#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/drive_models.hpp"
#include "hil/gateway/params.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hil::gateway {

/// Software drive faults for tests (yaml: gateway.sim.faults), at simulated time t_s.
/// hil-drive-sim injects the same faults into its emulated drives.
struct SimFaults {
  /// -1 = never. From this time on, gimbal drive `silent_drive` does not answer.
  double silent_from_s = -1.0;
  int silent_drive = 0;
  /// -1 = never. From this time on, the stepper loses one microstep in every `slip_every`.
  double slip_from_s = -1.0;
  int slip_every = 4;
  /// -1 = never. From this time on, the encoder of gimbal drive `frozen_drive` holds its value.
  double freeze_from_s = -1.0;
  int frozen_drive = 0;
  /// -1 = never. At this time gimbal drive `error_drive` latches error code `error_code`
  /// (statusword fault) until a fault reset.
  double error_from_s = -1.0;
  int error_drive = 0;
  int error_code = 0x7500;  ///< CiA 402 0x7500: communication error
};

/// The section gateway.sim.
struct SimParams {
  SimFaults faults;
};

namespace sim {
/// "sim": the name in gateway.backend.
inline constexpr const char* kName = "sim";
/// Its entry of the backend registry.
BackendInfo backend();
}  // namespace sim

/// The sim section of `p` (defaults when never loaded).
inline const SimParams& sim_params(const GatewayParams& p) { return p.backend_params.get<SimParams>(sim::kName); }
inline SimParams& sim_params(GatewayParams& p) { return p.backend_params.edit<SimParams>(sim::kName); }

/// Software drive models: rate servos (RateServo) on the gimbals and wheels, the
/// stepper's pulse accounting (StepperModel), encoders through DriveMap::measure.
/// Faults from gateway.sim.faults (sim_params(p).faults) are injected at their simulated time.
/// Torque mode: each gimbal drive is an ideal torque amplifier (the setpoint, within
/// torque_max, is applied over the whole cycle, no lag, no ripple). The gimbal motion
/// it causes depends on the gimbal inertia and the body rates, which only the plant
/// knows, so the readout has no gimbal angles or rates, and the frozen-encoder fault
/// does not apply; a silent drive and a drive error code do.
class SimDriveBackend final : public DriveBackend {
 public:
  /// Expects params that passed checkGatewayParams (Gateway guarantees it).
  explicit SimDriveBackend(const GatewayParams& p);

  void write(const DriveSetpoints& s) override;
  void cycle(double dt) override;
  const DriveReadout& read() const override { return out_; }
  void clear_faults() override { error_latched_ = 0; }

  /// True gimbal angles per CMG (not quantised), rad. For tests and diagnostics.
  /// Torque mode: the initial angles, never integrated (see above).
  const Eigen::VectorXd& gimbal_angle_true() const { return angle_; }
  /// Fractional microsteps commanded but not yet emitted, in [-0.5, 0.5].
  double stepper_carry() const { return stepper_.carry(); }
  /// Soft limits as microstep positions.
  std::int64_t stepper_min_microsteps() const { return stepper_.min(); }
  std::int64_t stepper_max_microsteps() const { return stepper_.max(); }
  /// Simulated time: the sum of the cycles' dt.
  double time_s() const { return t_; }

 private:
  GatewayParams p_;
  std::vector<GimbalDriveParams> drives_;
  std::vector<DriveMap> maps_;
  std::vector<RateServo> servos_;  // per drive
  std::vector<RateServo> wheels_;  // per CMG
  StepperModel stepper_;
  StepperMap stepper_map_;

  bool torque_ = false;        // gimbal_mode torque
  Eigen::VectorXd rate_cmd_;   // per CMG, rad/s
  Eigen::VectorXd torque_cmd_; // per CMG, N m (torque mode)
  Eigen::VectorXd wheel_cmd_;  // per CMG, rad/s
  double stepper_cmd_ = 0.0;   // rad/s
  Eigen::VectorXd angle_;      // true gimbal angles per CMG, rad
  double t_ = 0.0;
  bool error_done_ = false;  // the injected error happened (once)
  int error_latched_ = 0;    // its code until clear_faults()
  DriveReadout out_;
};

}  // namespace hil::gateway
