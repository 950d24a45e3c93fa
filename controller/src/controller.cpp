#include "hil/controller/controller.hpp"

#include "hil/controller/gcmg_controller.hpp"
#include "hil/controller/vscmg_controller.hpp"
#include "hil/core/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace hil::controller {

std::unique_ptr<Controller> make_controller(const ControllerParams& p) {
  if (p.steering == Steering::kVscmgWeighted) return std::make_unique<VscmgController>(p);
  return std::make_unique<GcmgController>(p);
}

bool attitude_input(const PlantStateData& s, AttitudeSource src, Eigen::Vector4d* q, Eigen::Vector3d* w) {
  const bool sensors = src == AttitudeSource::kSensors;
  if (sensors && !s.measured) return false;
  *q = sensors ? s.q_BN_meas : s.q_BN;
  *w = sensors ? s.omega_B_meas : s.omega_B;
  return q->allFinite() && q->norm() > 1e-9 && w->allFinite();
}

bool TargetSchedule::usable(const AttitudeTargetData& t) {
  return std::isfinite(t.t_from_s) && t.q_des.allFinite() && t.q_des.norm() > 1e-9;
}

void TargetSchedule::set(const AttitudeTargetData& t) {
  if (!usable(t)) return;
  AttitudeTargetData a = t;
  a.q_des = att::normalized(t.q_des);
  auto it = std::find_if(targets_.begin(), targets_.end(),
                         [&](const AttitudeTargetData& x) { return x.t_from_s == a.t_from_s; });
  if (it != targets_.end()) {
    *it = a;
    return;
  }
  targets_.insert(std::upper_bound(targets_.begin(), targets_.end(), a,
                                   [](const AttitudeTargetData& x, const AttitudeTargetData& y) {
                                     return x.t_from_s < y.t_from_s;
                                   }),
                  a);
}

const AttitudeTargetData* TargetSchedule::active(double t_s) const {
  // t_s = k dt is computed, so a target at 2.0 s is hit by k = 200 within rounding.
  const double eps = 1e-9 * std::max(1.0, std::abs(t_s));
  const AttitudeTargetData* a = nullptr;
  for (const auto& t : targets_)
    if (t.t_from_s <= t_s + eps) a = &t;
  return a;
}

}  // namespace hil::controller
