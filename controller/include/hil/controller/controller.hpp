// The controller seen by its service and the runner: targets in, one command per plant step.
#pragma once

#include "hil/controller/params.hpp"
#include "hil/core/types.hpp"

#include <memory>
#include <vector>

namespace hil::controller {

/// Attitude controller + steering. compute() never throws and never returns NaN:
/// singularity, saturation and unusable input go into the status.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Adds an externally commanded target, effective from its t_from_s (a target with the
  /// same t_from_s is replaced). Non-finite or zero quaternions are ignored.
  virtual void set_target(const AttitudeTargetData& t) = 0;
  /// The command for state s (copies s.step, s.t_s).
  virtual ActuatorCommandData compute(const PlantStateData& s, ControllerStatusData* status = nullptr) = 0;
};

/// The attitude and body rate the laws use: the truth, or with AttitudeSource::kSensors the
/// plant's readings (q_BN_meas, omega_B_meas). False when the chosen source is missing
/// (sensors requested, state not measured) or not finite.
bool attitude_input(const PlantStateData& s, AttitudeSource src, Eigen::Vector4d* q, Eigen::Vector3d* w);

/// The controller for p.steering (vscmg_weighted: VscmgController, otherwise GcmgController).
/// Throws std::invalid_argument naming the field and the numbers.
std::unique_ptr<Controller> make_controller(const ControllerParams& p);

/// Targets sorted by time; the active one at t is the last with t_from_s <= t.
class TargetSchedule {
 public:
  /// false (and ignored) for a non-finite time or a zero/non-finite quaternion.
  static bool usable(const AttitudeTargetData& t);
  void set(const AttitudeTargetData& t);
  const AttitudeTargetData* active(double t_s) const;

 private:
  std::vector<AttitudeTargetData> targets_;  // sorted by t_from_s
};

}  // namespace hil::controller
