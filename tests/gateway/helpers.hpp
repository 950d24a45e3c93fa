// Shared builders for the gateway tests.
#pragma once

#include "hil/gateway/backends.hpp"
#include "hil/gateway/gateway.hpp"
#include "hil/gateway/sim_backend.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace gwtest {

constexpr double kDeg = hil::gateway::detail::kDeg;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
inline int idx(hil::RejectReason r) { return static_cast<int>(r); }

inline hil::gateway::GatewayParams params() {
  hil::gateway::GatewayParams p;  // defaults: N = 4, 60 deg/s drives, 1.8 deg / 256, +-180 deg
  p.gimbal_angle_init = Eigen::VectorXd::Zero(4);
  return p;
}

inline hil::ActuatorCommandData cmd(std::uint64_t step, const Eigen::VectorXd& gimbal, double stepper = 0.0,
                                    double dt = 0.01) {
  hil::ActuatorCommandData c;
  c.step = step;
  c.t_s = static_cast<double>(step) * dt;
  c.gimbal_rate_cmd = gimbal;
  c.stepper_rate_cmd = stepper;
  return c;
}

inline hil::ActuatorCommandData cmd(std::uint64_t step, double gimbal_all, double stepper = 0.0,
                                    double dt = 0.01) {
  return cmd(step, Eigen::VectorXd::Constant(4, gimbal_all), stepper, dt);
}

/// Torque-mode command: gimbal torques (N m) and the rates expected of them (monitoring).
inline hil::ActuatorCommandData torque_cmd(std::uint64_t step, const Eigen::VectorXd& torque, double rate_all = 0.0,
                                           double stepper = 0.0, double dt = 0.01) {
  hil::ActuatorCommandData c = cmd(step, rate_all, stepper, dt);
  c.gimbal_torque_cmd = torque;
  return c;
}

/// Defaults in torque mode (torque_max 1 N m).
inline hil::gateway::GatewayParams torque_params() {
  hil::gateway::GatewayParams p = params();
  p.gimbal_mode = hil::gateway::GimbalMode::kTorque;
  return p;
}

/// Sim drives that remember every setpoint the gateway wrote.
class SpyBackend final : public hil::gateway::DriveBackend {
 public:
  struct Write {
    Eigen::VectorXd gimbal;
    double stepper;
    Eigen::VectorXd torque;  ///< gimbal torques (torque mode; empty in rate mode)
  };
  explicit SpyBackend(const hil::gateway::GatewayParams& p, std::vector<Write>* log) : sim_(p), log_(log) {}
  void write(const hil::gateway::DriveSetpoints& s) override {
    log_->push_back({s.gimbal_rate, s.stepper_rate, s.gimbal_torque});
    sim_.write(s);
  }
  void cycle(double dt) override { sim_.cycle(dt); }
  const hil::gateway::DriveReadout& read() const override { return sim_.read(); }

 private:
  hil::gateway::SimDriveBackend sim_;
  std::vector<Write>* log_;
};

}  // namespace gwtest
