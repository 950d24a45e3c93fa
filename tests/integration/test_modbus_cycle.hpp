// The modbus backend cycling in the test's own process against running drives
// (hil-drive-sim on its own clock): shared by the TCP and RTU cycle tests.
#pragma once

#include "test_gateway_helpers.hpp"

#include "hil/gateway/modbus/modbus_backend.hpp"

namespace hil::test {

/// Setpoints of 0.2 rad/s for every gimbal and the stepper (torque gimbals: 1.23e-3 N m).
inline gateway::DriveSetpoints test_setpoints(const gateway::GatewayParams& p) {
  gateway::DriveSetpoints sp;
  if (p.gimbal_mode == gateway::GimbalMode::kTorque) sp.gimbal_torque = Eigen::VectorXd::Constant(p.count, 1.23e-3);
  else sp.gimbal_rate = Eigen::VectorXd::Constant(p.count, 0.2);
  sp.stepper_rate = 0.2;
  return sp;
}

/// The backend of `p`: setpoints of 0.2 rad/s (torque gimbals: 1.23e-3 N m, 12 LSB of 0.1
/// mN m), every drive enabled in the first cycle, then 20 cycles counted; then on until
/// the stepper (and velocity gimbals) moved 0.01 rad, within 10 s. Any fault fails the
/// test. Returns the requests per counted cycle.
inline double cycle_and_check_feedback(const gateway::GatewayParams& p) {
  const bool torque = p.gimbal_mode == gateway::GimbalMode::kTorque;
  gateway::modbus::ModbusDriveBackend b(p);
  b.write(test_setpoints(p));
  b.cycle(p.period_s);  // enables every drive
  EXPECT_EQ(b.read().fault, "");
  const Eigen::VectorXd angle0 = b.read().gimbal_angle;
  const double stepper0 = b.read().stepper_angle;
  const std::uint64_t before = b.requests();
  constexpr int kCycles = 20;
  for (int i = 0; i < kCycles; ++i) {
    b.cycle(p.period_s);
    EXPECT_EQ(b.read().fault, "") << "cycle " << i;
  }
  const double per_cycle = static_cast<double>(b.requests() - before) / kCycles;
  // What is read is what the drives do on their own clock: the stepper (and velocity
  // gimbals) move as commanded; torque gimbals report the torque they apply.
  // Every drive is waited for: each was enabled (and so started) at its own moment.
  const auto moved = [&] {
    if (b.read().stepper_angle - stepper0 <= 0.01) return false;
    return torque || ((b.read().gimbal_angle - angle0).array() > 0.01).all();
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline && !moved()) b.cycle(p.period_s);
  EXPECT_GT(b.read().stepper_angle - stepper0, 0.01);
  for (int i = 0; i < p.count; ++i) {
    EXPECT_TRUE(b.read().gimbal_measured[static_cast<std::size_t>(i)]);
    if (torque) EXPECT_NEAR(b.read().gimbal_torque(i), 1.2e-3, 1e-9) << "gimbal " << i + 1;
    else EXPECT_GT(b.read().gimbal_angle(i) - angle0(i), 0.01) << "gimbal " << i + 1;
  }
  return per_cycle;
}

/// Every write in the emulator's log taken; returns the setpoints among them.
inline std::size_t accepted_setpoints(const std::string& log) {
  std::size_t n = 0;
  for (const auto& w : drive_log(log)) {
    EXPECT_TRUE(w.accepted) << w.object << " " << w.value << " at unit " << w.unit;
    if (w.object == "target_velocity" || w.object == "target_torque") ++n;
  }
  return n;
}

}  // namespace hil::test
