// The CiA 402 drive layer over a fake in-memory object dictionary (no bus): the enable
// sequence, fault and fault reset, quick stop, "not operation enabled", the watchdog and
// limit objects written at enable, unit scaling, unwrapping across the INT32 wrap, and
// refusal of values that do not fit.
#include "hil/cia402/device.hpp"
#include "hil/cia402/drive.hpp"
#include "hil/cia402/objects.hpp"
#include "hil/cia402/transport.hpp"
#include "hil/gateway/drive_map.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

using namespace hil::cia402;
namespace gw = hil::gateway;

namespace {

// One node's object dictionary: the device-control state machine answers the
// controlword, everything else is memory. `busy_reads` statusword reads show "not ready
// to switch on" after each controlword (a drive that takes time).
struct FakeNode {
  DeviceControl control;
  std::map<std::uint32_t, std::int64_t> values;  // by index << 8 | sub
  int busy_reads = 0;
  int busy_left = 0;
};

struct Written {
  int node;
  std::string object;
  std::int64_t value;
};

class FakeBus final : public Transport {
 public:
  static std::uint32_t key(const Object& o) { return (std::uint32_t{o.index} << 8) | o.sub; }

  bool has(const Object& o) const override { return !absent.count(o.name); }
  Result write(int node, const Object& o, std::int64_t v) override {
    if (down) return Result::bus(std::string("writing ") + o.name + ": Connection timed out");
    if (o == obj::kTargetVelocity && narrow && (v < -32768 || v > 32767))
      return Result::refused("value " + std::to_string(v) + " does not fit INT16 [-32768, 32767]");
    log.push_back({node, o.name, v});
    FakeNode& n = nodes[node];
    if (o == obj::kControlword) {
      n.control.command(static_cast<std::uint16_t>(v));
      n.busy_left = n.busy_reads;
    }
    n.values[key(o)] = v;
    return Result::ok();
  }
  Result read(int node, const std::vector<Object>& objs, std::vector<std::int64_t>& v) override {
    if (down) return Result::bus("reading: Connection timed out");
    FakeNode& n = nodes[node];
    v.clear();
    for (const auto& o : objs) {
      if (o == obj::kStatusword) {
        v.push_back(n.busy_left > 0 ? 0x0000 : n.control.statusword());
        if (n.busy_left > 0) --n.busy_left;
      } else if (o == obj::kErrorCode) {
        v.push_back(n.control.error_code());
      } else {
        v.push_back(n.values[key(o)]);
      }
    }
    return Result::ok();
  }
  Result exchange(int node, const Object& out, std::int64_t value, const std::vector<Object>& in,
                  std::vector<std::int64_t>& values) override {
    ++exchanges;
    return Transport::exchange(node, out, value, in, values);
  }
  std::vector<std::int64_t> controlwords(int node) const {
    std::vector<std::int64_t> out;
    for (const auto& w : log)
      if (w.node == node && w.object == "controlword") out.push_back(w.value);
    return out;
  }
  std::int64_t last(int node, const std::string& object) const {
    for (auto it = log.rbegin(); it != log.rend(); ++it)
      if (it->node == node && it->object == object) return it->value;
    ADD_FAILURE() << "nothing written to " << object << " of node " << node;
    return 0;
  }

  std::map<int, FakeNode> nodes;
  std::vector<Written> log;
  std::set<std::string> absent;
  bool down = false;
  bool narrow = false;  // target velocity in a 16-bit register
  int exchanges = 0;
};

gw::DriveMapParams map_params() {
  gw::DriveMapParams m;
  m.encoder_counts_per_rev = 4096;
  m.command_unit = m.feedback_unit = gw::VelocityUnit::kDegS;
  m.command_lsb = m.feedback_lsb = 0.1;
  return m;
}

Drive gimbal(int node = 3) {
  DriveConfig c;
  c.name = "gimbal drive 1 (unit " + std::to_string(node) + ")";
  c.node = node;
  return Drive(c, gw::DriveMap(map_params()));
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

TEST(cia402Device, OnlyTheStandardTransitionsAreTaken) {
  DeviceControl d;
  EXPECT_EQ(d.state(), State::kSwitchOnDisabled);
  d.command(cw::kSwitchOn);  // not from switch on disabled
  EXPECT_EQ(d.state(), State::kSwitchOnDisabled);
  d.command(cw::kEnableOperation);
  EXPECT_EQ(d.state(), State::kSwitchOnDisabled);
  d.command(cw::kShutdown);
  EXPECT_EQ(d.state(), State::kReadyToSwitchOn);
  EXPECT_EQ(d.statusword() & 0x6F, 0x21);
  d.command(cw::kSwitchOn);
  EXPECT_EQ(d.state(), State::kSwitchedOn);
  d.command(cw::kEnableOperation);
  EXPECT_TRUE(d.operation_enabled());
  EXPECT_TRUE(operation_enabled(d.statusword()));
  EXPECT_EQ(state_of(d.statusword()), State::kOperationEnabled);
  d.command(cw::kQuickStop);
  EXPECT_EQ(d.state(), State::kQuickStopActive);
  EXPECT_FALSE(d.statusword() & sw::kQuickStop);  // bit 5 clear: quick stop active
  d.command(cw::kDisableVoltage);
  EXPECT_EQ(d.state(), State::kSwitchOnDisabled);
  // A fault is left only on a rising edge of bit 7.
  d.fault(kErrorCommunication);
  EXPECT_TRUE(fault(d.statusword()));
  EXPECT_EQ(d.error_code(), kErrorCommunication);
  d.command(cw::kShutdown);
  EXPECT_EQ(d.state(), State::kFault);
  d.command(cw::kFaultReset);
  EXPECT_EQ(d.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(d.error_code(), 0);
  d.fault(kErrorCommunication);
  d.command(cw::kFaultReset);  // bit 7 still high: no edge
  EXPECT_EQ(d.state(), State::kFault);
  for (State s : {State::kNotReadyToSwitchOn, State::kSwitchOnDisabled, State::kReadyToSwitchOn, State::kSwitchedOn,
                  State::kOperationEnabled, State::kQuickStopActive, State::kFaultReactionActive, State::kFault})
    EXPECT_EQ(state_of(static_cast<std::uint16_t>(state_bits(s) | sw::kVoltageEnabled | 0x0200)), s) << to_string(s);
}

TEST(cia402Drive, EnableSequenceIsShutdownSwitchOnEnableOperationStandingStill) {
  FakeBus bus;
  Drive d = gimbal();
  const Status s = d.enable(bus, false);
  ASSERT_TRUE(s) << s.what;
  EXPECT_TRUE(d.enabled());
  EXPECT_EQ(bus.controlwords(3), (std::vector<std::int64_t>{cw::kShutdown, cw::kSwitchOn, cw::kEnableOperation}));
  // Standing still and in profile velocity before the power stage is on.
  ASSERT_GE(bus.log.size(), 2u);
  EXPECT_EQ(bus.log[0].object, "target_velocity");
  EXPECT_EQ(bus.log[0].value, 0);
  EXPECT_EQ(bus.log[1].object, "mode");
  EXPECT_EQ(bus.log[1].value, 3);
  EXPECT_TRUE(bus.nodes[3].control.operation_enabled());
  // Enabled drives answer updates cleanly; an enabled drive again needs no command.
  EXPECT_TRUE(d.update(bus));
  bus.log.clear();
  EXPECT_TRUE(d.enable(bus, false));
  EXPECT_TRUE(bus.controlwords(3).empty());
}

TEST(cia402Drive, ADriveInTransitionIsPolledThenReported) {
  FakeBus bus;
  bus.nodes[3].busy_reads = 2;  // "not ready" for two reads after each controlword
  Drive d = gimbal();
  ASSERT_TRUE(d.enable(bus, false));
  EXPECT_EQ(bus.controlwords(3), (std::vector<std::int64_t>{cw::kShutdown, cw::kSwitchOn, cw::kEnableOperation}));
  FakeBus slow;
  slow.nodes[3].busy_reads = 100;
  Drive e = gimbal();
  const Status s = e.enable(slow, false);
  EXPECT_EQ(s.kind, Status::Kind::kDrive);
  EXPECT_NE(s.what.find("gimbal drive 1 (unit 3): enable: still not ready to switch on after 16 statusword reads"),
            std::string::npos)
      << s.what;
  EXPECT_FALSE(e.enabled());
}

TEST(cia402Drive, AFaultIsReportedAndResetOnlyWhenAsked) {
  FakeBus bus;
  bus.nodes[3].control.fault(0x7500);
  Drive d = gimbal();
  const Status s = d.enable(bus, false);
  EXPECT_EQ(s.kind, Status::Kind::kDrive);
  EXPECT_EQ(s.what, "gimbal drive 1 (unit 3): drive fault, error code 0x7500, statusword 0x0018");
  EXPECT_TRUE(bus.log.empty()) << "a faulted drive gets nothing without a reset";
  ASSERT_TRUE(d.enable(bus, true));
  // Rising edge of bit 7, then the sequence.
  EXPECT_EQ(bus.controlwords(3), (std::vector<std::int64_t>{cw::kDisableVoltage, cw::kFaultReset, cw::kShutdown,
                                                            cw::kSwitchOn, cw::kEnableOperation}));
  EXPECT_EQ(bus.nodes[3].control.error_code(), 0);
  EXPECT_TRUE(d.update(bus));
  // A fault while running: reported by update, the drive counts as not enabled.
  bus.nodes[3].control.fault(kErrorHeartbeat);
  const Status u = d.update(bus);
  EXPECT_EQ(u.kind, Status::Kind::kDrive);
  EXPECT_NE(u.what.find("drive fault, error code 0x8130"), std::string::npos) << u.what;
  EXPECT_FALSE(d.enabled());
}

TEST(cia402Drive, LeavingOperationEnabledIsAFaultAndQuickStopRecovers) {
  FakeBus bus;
  Drive d = gimbal();
  ASSERT_TRUE(d.enable(bus, false));
  bus.nodes[3].control.disable_voltage();  // e.g. an external enable input dropped
  const Status u = d.update(bus);
  EXPECT_EQ(u.kind, Status::Kind::kDrive);
  EXPECT_EQ(u.what, "gimbal drive 1 (unit 3): not operation enabled, statusword 0x0040");
  EXPECT_FALSE(d.enabled());
  ASSERT_TRUE(d.enable(bus, false));
  ASSERT_TRUE(d.quick_stop(bus));
  EXPECT_EQ(bus.nodes[3].control.state(), State::kQuickStopActive);
  EXPECT_FALSE(d.enabled());
  EXPECT_TRUE(d.update(bus)) << "a quick stop the master asked for is not a fault";
  bus.log.clear();
  ASSERT_TRUE(d.enable(bus, false));
  EXPECT_EQ(bus.controlwords(3), (std::vector<std::int64_t>{cw::kDisableVoltage, cw::kShutdown, cw::kSwitchOn,
                                                            cw::kEnableOperation}));
}

TEST(cia402Drive, WatchdogAndLimitsAreWrittenAtEnable) {
  FakeBus bus;
  DriveConfig c;
  c.name = "stepper (unit 5)";
  c.node = 5;
  c.read_demand = true;
  c.position_limits = std::make_pair(std::int64_t{-25600}, std::int64_t{25600});
  c.comm_timeout_ms = 100;
  c.abort_connection = AbortConnection::kQuickStop;
  gw::StepperParams sp;
  sp.command_lsb = 0.001;
  sp.sign = -1;
  Drive d(c, gw::StepperMap(sp));
  ASSERT_TRUE(d.enable(bus, false));
  EXPECT_EQ(bus.last(5, "limit_min"), -25600);
  EXPECT_EQ(bus.last(5, "limit_max"), 25600);
  EXPECT_EQ(bus.last(5, "comm_timeout"), 100);
  EXPECT_EQ(bus.last(5, "abort_connection"), 3);
  // Without the object on this bus the watchdog cannot be set: refused, not skipped.
  FakeBus none;
  none.absent = {"comm_timeout"};
  Drive e(c, gw::StepperMap(sp));
  EXPECT_EQ(e.enable(none, false).kind, Status::Kind::kRefused);
  // Scaling: 1000 pulses/s at the cluster is -1e6 mHz in drive direction; positions back.
  ASSERT_TRUE(d.set_velocity(bus, 1000.0 * sp.microstep_angle()));
  EXPECT_EQ(bus.last(5, "target_velocity"), -1000000);
  bus.nodes[5].values[FakeBus::key(obj::kPositionActual)] = -300;
  bus.nodes[5].values[FakeBus::key(obj::kPositionDemand)] = -302;
  ASSERT_TRUE(d.update(bus));
  EXPECT_EQ(d.microsteps(), 300);
  EXPECT_EQ(d.demand_microsteps(), 302);
}

TEST(cia402Drive, ScalingThroughTheDriveMap) {
  FakeBus bus;
  Drive d = gimbal();
  ASSERT_TRUE(d.enable(bus, false));
  ASSERT_TRUE(d.set_velocity(bus, 12.34 * kDeg));
  EXPECT_EQ(bus.last(3, "target_velocity"), 123);  // 0.1 deg/s per LSB
  bus.nodes[3].values[FakeBus::key(obj::kPositionActual)] = 1024;  // a quarter turn of 4096 counts
  bus.nodes[3].values[FakeBus::key(obj::kVelocityActual)] = -50;
  ASSERT_TRUE(d.update(bus));
  EXPECT_NEAR(d.angle(), 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(d.velocity(), -5.0 * kDeg, 1e-12);
}

TEST(cia402Drive, PositionsKeepCountingAcrossTheInt32Wrap) {
  PositionUnwrap u;
  EXPECT_EQ(u(2147483600), 2147483600);
  EXPECT_EQ(u(-2147483600), 2147483600LL + 96);          // passed INT32_MAX forwards
  EXPECT_EQ(u(-2147483590), 2147483600LL + 106);
  EXPECT_EQ(u(2147483640), 2147483640LL);  // and back over it
  // Through the drive: an encoder counting up over the wrap.
  FakeBus bus;
  Drive d = gimbal();
  ASSERT_TRUE(d.enable(bus, false));
  std::int64_t raw = 2147483647LL - 1000;
  for (int i = 0; i < 5; ++i) {
    bus.nodes[3].values[FakeBus::key(obj::kPositionActual)] = raw > 2147483647LL ? raw - 4294967296LL : raw;
    ASSERT_TRUE(d.update(bus));
    EXPECT_EQ(d.position_register(), raw);
    raw += 700;
  }
}

TEST(cia402Drive, ValuesThatDoNotFitAreRefusedAndNeverWritten) {
  FakeBus bus;
  Drive d = gimbal();
  ASSERT_TRUE(d.enable(bus, false));
  bus.log.clear();
  Status s = d.set_velocity_register(bus, 2147483648LL);
  EXPECT_EQ(s.kind, Status::Kind::kRefused);
  EXPECT_EQ(s.what, "gimbal drive 1 (unit 3): target_velocity value 2147483648 does not fit INT32 "
                    "[-2147483648, 2147483647]; not written");
  // 1e9 deg/s in 0.1 deg/s LSBs does not fit either.
  EXPECT_EQ(d.set_velocity(bus, 1e9 * kDeg).kind, Status::Kind::kRefused);
  // A bus that holds the object in 16 bits refuses what only 32 bits hold.
  bus.narrow = true;
  s = d.set_velocity_register(bus, 40000);
  EXPECT_EQ(s.kind, Status::Kind::kRefused);
  EXPECT_NE(s.what.find("target_velocity value 40000 does not fit INT16 [-32768, 32767]; not written"), std::string::npos)
      << s.what;
  EXPECT_TRUE(bus.log.empty());
  EXPECT_TRUE(d.set_velocity_register(bus, 30000));
  // A bus failure names the drive.
  bus.down = true;
  s = d.update(bus);
  EXPECT_EQ(s.kind, Status::Kind::kBus);
  EXPECT_EQ(s.what, "gimbal drive 1 (unit 3): reading: Connection timed out");
}

// Cyclic synchronous torque (a torque-driven gimbal): enabled applying nothing, in mode
// 10, torques in per mille of the rated torque at the motor, the actual torque read back,
// and a drive whose rated torque is not the configured one never enabled.
namespace {
Drive torque_gimbal(double rated_Nm, int node = 3) {
  DriveConfig c;
  c.name = "gimbal drive 1 (unit " + std::to_string(node) + ")";
  c.node = node;
  c.mode = Mode::kCyclicSyncTorque;
  gw::DriveMapParams m = map_params();
  m.gear_ratio = 50.0;
  m.sign = -1;
  m.rated_torque = rated_Nm;
  return Drive(c, gw::DriveMap(m));
}
}  // namespace

TEST(cia402Drive, TorqueModeEnablesAtZeroTorqueAndScalesByTheRatedTorque) {
  FakeBus bus;
  bus.nodes[3].values[FakeBus::key(obj::kMotorRatedTorque)] = 320;  // mN m
  Drive d = torque_gimbal(0.32);
  const Status s = d.enable(bus, false);
  ASSERT_TRUE(s) << s.what;
  ASSERT_GE(bus.log.size(), 2u);
  EXPECT_EQ(bus.log[0].object, "target_torque");
  EXPECT_EQ(bus.log[0].value, 0);
  EXPECT_EQ(bus.log[1].object, "mode");
  EXPECT_EQ(bus.log[1].value, 10);
  for (const auto& w : bus.log) EXPECT_NE(w.object, "target_velocity") << "a torque drive gets no velocity";
  EXPECT_EQ(bus.controlwords(3), (std::vector<std::int64_t>{cw::kShutdown, cw::kSwitchOn, cw::kEnableOperation}));
  // 1.6 N m at the gimbal = 0.032 N m at the motor (gear 50), sign -1: -100 per mille of 0.32 N m.
  ASSERT_TRUE(d.set_torque(bus, 1.6));
  EXPECT_EQ(bus.last(3, "target_torque"), -100);
  // Nearest LSB: one LSB is 0.32 mN m * 50 = 16 mN m at the gimbal.
  ASSERT_TRUE(d.set_torque(bus, 0.0241));
  EXPECT_EQ(bus.last(3, "target_torque"), -2);
  bus.nodes[3].values[FakeBus::key(obj::kTorqueActual)] = 250;
  ASSERT_TRUE(d.update(bus));
  EXPECT_NEAR(d.torque(), -4.0, 1e-12);
  // Beyond INT16: refused and not written.
  bus.log.clear();
  EXPECT_EQ(d.set_torque(bus, 600.0).kind, Status::Kind::kRefused);
  EXPECT_TRUE(bus.log.empty());
  // Leaving: zero torque, then shutdown.
  d.stop(bus);
  ASSERT_EQ(bus.log.size(), 2u);
  EXPECT_EQ(bus.log[0].object, "target_torque");
  EXPECT_EQ(bus.log[0].value, 0);
}

TEST(cia402Drive, ADriveWithAnotherRatedTorqueIsNeverEnabled) {
  FakeBus bus;
  bus.nodes[3].values[FakeBus::key(obj::kMotorRatedTorque)] = 300;
  Drive d = torque_gimbal(0.32);
  const Status s = d.enable(bus, false);
  EXPECT_EQ(s.kind, Status::Kind::kDrive);
  EXPECT_EQ(s.what, "gimbal drive 1 (unit 3): rated torque (0x6076) 300 mN m, configured 320 mN m; not enabled");
  EXPECT_FALSE(d.enabled());
  EXPECT_TRUE(bus.log.empty()) << "nothing written to a drive that scales torques otherwise";
  // A bus without the object: nothing to compare, the drive is enabled.
  bus.absent.insert("rated_torque");
  EXPECT_TRUE(d.enable(bus, false));
  EXPECT_TRUE(d.update(bus));
  // Without the actual torque the applied torque is unknown: refused, never read as zero.
  bus.absent.insert("actual_torque");
  const Status u = d.update(bus);
  EXPECT_EQ(u.kind, Status::Kind::kRefused);
  EXPECT_EQ(u.what, "gimbal drive 1 (unit 3): no actual_torque object (0x6077) on this bus: the applied torque cannot be read");
}

// One cycle of an enabled drive: the setpoint and the feedback in one exchange (one
// request on a bus that combines them); a setpoint that does not fit is not written, and
// the feedback is read all the same.
TEST(cia402Drive, ACycleWritesTheSetpointAndReadsTheFeedbackInOneExchange) {
  FakeBus bus;
  Drive d = gimbal();
  ASSERT_TRUE(d.enable(bus, false));
  bus.log.clear();
  bus.nodes[3].values[FakeBus::key(obj::kPositionActual)] = 1024;  // a quarter turn of 4096 counts
  bus.nodes[3].values[FakeBus::key(obj::kVelocityActual)] = -50;
  CycleStatus c = d.cycle(bus, 12.34 * kDeg);
  EXPECT_TRUE(c.command) << c.command.what;
  EXPECT_TRUE(c.feedback) << c.feedback.what;
  EXPECT_EQ(bus.exchanges, 1);
  ASSERT_EQ(bus.log.size(), 1u);
  EXPECT_EQ(bus.log[0].object, "target_velocity");
  EXPECT_EQ(bus.log[0].value, 123);  // 0.1 deg/s per LSB
  EXPECT_NEAR(d.angle(), 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(d.velocity(), -5.0 * kDeg, 1e-12);

  // Beyond INT32 in 0.1 deg/s: refused, not written, not exchanged; the feedback is read.
  bus.log.clear();
  bus.nodes[3].values[FakeBus::key(obj::kPositionActual)] = 2048;
  c = d.cycle(bus, 1e9 * kDeg);
  EXPECT_EQ(c.command.kind, Status::Kind::kRefused);
  EXPECT_NE(c.command.what.find("gimbal drive 1 (unit 3): target_velocity value"), std::string::npos) << c.command.what;
  EXPECT_TRUE(c.feedback) << c.feedback.what;
  EXPECT_NEAR(d.angle(), 180.0 * kDeg, 1e-12);
  EXPECT_EQ(bus.exchanges, 1);
  // A register the bus holds in 16 bits: refused by the transport, nothing sent, feedback read.
  bus.narrow = true;
  c = d.cycle(bus, 4000.0 * kDeg);
  EXPECT_EQ(c.command.kind, Status::Kind::kRefused);
  EXPECT_NE(c.command.what.find("target_velocity value 40000 does not fit INT16 [-32768, 32767]; not written"),
            std::string::npos)
      << c.command.what;
  EXPECT_TRUE(c.feedback) << c.feedback.what;
  EXPECT_TRUE(bus.log.empty());
  // A drive that left operation enabled is the feedback's fault.
  bus.narrow = false;
  bus.nodes[3].control.command(cw::kShutdown);
  c = d.cycle(bus, 1.0 * kDeg);
  EXPECT_TRUE(c.command);
  EXPECT_EQ(c.feedback.kind, Status::Kind::kDrive);
  EXPECT_FALSE(d.enabled());
  // A bus failure: nothing read, the request named.
  ASSERT_TRUE(d.enable(bus, false));
  bus.down = true;
  c = d.cycle(bus, 1.0 * kDeg);
  EXPECT_EQ(c.feedback.kind, Status::Kind::kBus);
  EXPECT_EQ(c.feedback.what, "gimbal drive 1 (unit 3): writing target_velocity: Connection timed out");
}

TEST(cia402Drive, ATorqueCycleWithoutTheActualTorqueWritesButRefusesTheFeedback) {
  FakeBus bus;
  bus.nodes[3].values[FakeBus::key(obj::kMotorRatedTorque)] = 320;  // mN m
  Drive d = torque_gimbal(0.32);
  ASSERT_TRUE(d.enable(bus, false));
  bus.nodes[3].values[FakeBus::key(obj::kTorqueActual)] = 250;
  CycleStatus c = d.cycle(bus, 1.6);
  ASSERT_TRUE(c.command) << c.command.what;
  ASSERT_TRUE(c.feedback) << c.feedback.what;
  EXPECT_EQ(bus.last(3, "target_torque"), -100);  // as set_torque: gear 50, sign -1
  EXPECT_NEAR(d.torque(), -4.0, 1e-12);
  bus.absent.insert("actual_torque");
  c = d.cycle(bus, 0.0);
  EXPECT_TRUE(c.command);
  EXPECT_EQ(bus.last(3, "target_torque"), 0);
  EXPECT_EQ(c.feedback.kind, Status::Kind::kRefused);
  EXPECT_NE(c.feedback.what.find("no actual_torque object (0x6077)"), std::string::npos) << c.feedback.what;
}
