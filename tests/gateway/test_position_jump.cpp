// The position-jump check: a drive that restarted (positions reset) or moved while the
// bus was lost holds the gateway SAFE until an EmergencyStop release, with the drive,
// the jump and the tolerance named; continuous motion, gaps within the tolerance and
// drives never measured yet do not trip it.
#include "helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using hil::gateway::DriveReadout;
using hil::gateway::DriveSetpoints;
using hil::gateway::Gateway;
using hil::gateway::GatewayParams;
using hil::gateway::ResumePolicy;
using hil::gateway::SimDriveBackend;
using namespace gwtest;

namespace {

constexpr double kDt = 0.01;

// Sim drives behind a bus the test can cut: while cut, the readout is an error with the
// last values, measured by nobody; on return the test may move the drives (a restart).
class CutBackend final : public hil::gateway::DriveBackend {
 public:
  explicit CutBackend(const GatewayParams& p) : sim_(p) { out_ = sim_.read(); }
  void write(const DriveSetpoints& s) override { sim_.write(s); }
  void cycle(double dt) override {
    if (cut) {
      out_.error = true;
      out_.fault_bits = hil::kFaultBackend;
      out_.fault = "modbus tcp 127.0.0.1:1502: cannot connect: Connection refused";
      out_.gimbal_measured.assign(4, false);
      out_.stepper_measured = false;
      return;
    }
    sim_.cycle(dt);
    out_ = sim_.read();
    out_.gimbal_angle += offset;  // where the drives say they are after a restart
    out_.stepper_angle += stepper_offset;
  }
  const DriveReadout& read() const override { return out_; }

  bool cut = false;
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(4);
  double stepper_offset = 0.0;

 private:
  SimDriveBackend sim_;
  DriveReadout out_;
};

struct Rig {
  explicit Rig(const GatewayParams& p) {
    auto b = std::make_unique<CutBackend>(p);
    bus = b.get();
    gw = std::make_unique<Gateway>(p, std::move(b));
  }
  hil::ActuatorStateData step(double gimbal = 0.2) {
    const auto c = cmd(k, gimbal);
    gw->submit(c, c.t_s);
    return gw->advance(kDt, static_cast<double>(k++) * kDt);
  }
  double now() const { return static_cast<double>(k) * kDt; }
  CutBackend* bus;
  std::unique_ptr<Gateway> gw;
  std::uint64_t k = 0;
};

}  // namespace

TEST(gatewayPositionJump, ARestartedDriveHoldsSafeUntilAnEmergencyStopRelease) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.05;
  Rig r(p);
  for (int i = 0; i < 40; ++i) ASSERT_FALSE(r.step().safe);  // 0.2 rad/s: 4.6 deg
  r.bus->cut = true;
  for (int i = 0; i < 30; ++i) {
    const auto s = r.step();
    ASSERT_TRUE(s.safe);
    EXPECT_TRUE(s.fault_bits & hil::kFaultBackend);
  }
  // Back, with gimbal 2's position reset to its start: 4.6 deg behind.
  r.bus->cut = false;
  r.bus->offset(1) = -r.gw->last().gimbal_angle(1);
  auto s = r.step();
  ASSERT_TRUE(s.safe);
  EXPECT_TRUE(s.fault_bits & hil::kFaultPositionJump);
  EXPECT_NE(s.safe_reason.find("position jump: gimbal drive 2 moved -4.5"), std::string::npos) << s.safe_reason;
  EXPECT_NE(s.safe_reason.find("tolerance 2 deg + 0.6 deg motion; needs re-arm"), std::string::npos) << s.safe_reason;
  EXPECT_LE(s.safe_reason.size(), 96u) << "ActuatorState.safe_reason is string<96>";
  // The hold-off passes, the bus is clean, commands flow: still SAFE, awaiting the operator.
  for (int i = 0; i < 50; ++i) {
    s = r.step();
    ASSERT_TRUE(s.safe) << i;
    EXPECT_TRUE(s.fault_bits & hil::kFaultAwaitRearm);
    EXPECT_TRUE(s.fault_bits & hil::kFaultPositionJump) << "named until SAFE is left";
    EXPECT_NE(s.safe_reason.find("position jump"), std::string::npos);
    EXPECT_EQ(s.gimbal_rate.cwiseAbs().maxCoeff(), 0.0) << "nothing moves";
  }
  r.gw->emergency_stop(false, "operator checked the bench", r.now());
  s = r.step();
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_FALSE(s.fault_bits & hil::kFaultPositionJump);
  EXPECT_GT(s.gimbal_rate(0), 0.0);
}

TEST(gatewayPositionJump, AReleaseBeforeTheJumpDoesNotCountAndRearmPolicyNeedsOneAfter) {
  GatewayParams p = params();
  p.resume = ResumePolicy::kRearm;
  Rig r(p);
  for (int i = 0; i < 5; ++i) r.step();
  r.bus->cut = true;
  for (int i = 0; i < 5; ++i) r.step();
  r.gw->emergency_stop(false, "too early", r.now());  // while the bus is still down
  r.bus->cut = false;
  r.bus->stepper_offset = 10.0 * kDeg;  // the stepper came back 10 deg away
  auto s = r.step();
  ASSERT_TRUE(s.safe);
  EXPECT_NE(s.safe_reason.find("position jump: stepper moved 10"), std::string::npos) << s.safe_reason;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(r.step().safe);
  r.gw->emergency_stop(false, "", r.now());
  EXPECT_FALSE(r.step().safe);
}

TEST(gatewayPositionJump, ContinuousMotionAndSmallGapsDoNotTripIt) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.0;
  Rig r(p);
  // At the drive limit (60 deg/s) every step: 0.6 deg per readout, well inside.
  for (int i = 0; i < 100; ++i) ASSERT_FALSE(r.step(p.gimbal.rate_max).safe) << i;
  // A gap in which the drives moved 1.5 deg (within the 2 deg tolerance).
  r.bus->cut = true;
  for (int i = 0; i < 3; ++i) r.step();
  r.bus->cut = false;
  r.bus->offset = Eigen::VectorXd::Constant(4, 1.5 * kDeg);
  auto s = r.step();
  EXPECT_FALSE(s.fault_bits & hil::kFaultPositionJump) << s.safe_reason;
  for (int i = 0; i < 3 && s.safe; ++i) s = r.step();
  EXPECT_FALSE(s.safe) << s.safe_reason;
  // Jumps without a gap count too (a drive restarting faster than a poll).
  r.bus->offset(3) += 45.0 * kDeg;
  s = r.step();
  EXPECT_TRUE(s.safe);
  EXPECT_NE(s.safe_reason.find("gimbal drive 4 moved 45"), std::string::npos) << s.safe_reason;
}

TEST(gatewayPositionJump, ADriveNeverMeasuredIsNotCompared) {
  GatewayParams p = params();
  p.resume_holdoff_s = 0.0;
  // The bus is down from the start: the initial angles are the file's, not a measurement.
  auto b = std::make_unique<CutBackend>(p);
  CutBackend* bus = b.get();
  bus->cut = true;
  bus->cycle(kDt);
  Gateway gw(p, std::move(b));
  std::uint64_t k = 0;
  auto step = [&] {
    const auto c = cmd(k, 0.1);
    gw.submit(c, c.t_s);
    return gw.advance(kDt, static_cast<double>(k++) * kDt);
  };
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(step().safe);
  bus->cut = false;
  bus->offset = Eigen::VectorXd::Constant(4, 30.0 * kDeg);  // the bench's gimbals stand elsewhere
  hil::ActuatorStateData s;
  for (int i = 0; i < 5; ++i) s = step();
  EXPECT_FALSE(s.safe) << s.safe_reason;
  EXPECT_NEAR(s.gimbal_angle(0), 30.0 * kDeg, 1 * kDeg);
}
