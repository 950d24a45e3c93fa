// hil-drive-sim's bench: the register banks of a bench's CiA 402 drives (the layout,
// unit ids and scaling of the gateway's YAML) and their dynamics, the same models as
// the gateway's sim backend (RateServo, StepperModel, DriveMap). No I/O: the server
// (main.cpp) hands it Modbus requests as (unit, address, words) and sends its answers.
//
// Lockstep: the dynamics advance only when the cycle registers of the sync unit are
// written ([dt_us hi, lo, cycle hi, lo]); so the gateway's requests, not a clock,
// decide what the drives do, and a lockstep run is reproducible. Realtime: the
// server calls step(dt) on its own period.
#pragma once

#include "hil/gateway/drive_map.hpp"
#include "hil/gateway/drive_models.hpp"
#include "hil/gateway/params.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hil::drive_sim {

/// Modbus exception codes the bench answers with.
enum class Answer { kOk, kIllegalAddress = 2, kIllegalValue = 3, kSilent };

/// One write that reached a drive, decoded (for the log that proves what arrived).
struct WriteRecord {
  std::uint32_t cycle;   ///< cycles stepped so far
  int unit;
  std::string object;    ///< "target_velocity", "controlword", "cycle", ...
  std::int64_t value;    ///< decoded register value
  bool accepted;         ///< false: refused with an exception, the drive did not take it
};

class Bench {
 public:
  /// Builds one drive per gimbal (units from the mapping), the stepper and, when
  /// commanded, the wheels, at the YAML's initial positions. Expects checked params.
  explicit Bench(const gateway::GatewayParams& p);

  /// A write of `words` at `address` of `unit` (FC6/FC16). Writes must cover whole
  /// objects of the layout; read-only objects and unknown addresses are illegal
  /// addresses; a target velocity beyond the drive's rate limit is an illegal value.
  Answer write(int unit, int address, const std::vector<std::uint16_t>& words);
  /// A read of `count` registers (FC3) into `out`.
  Answer read(int unit, int address, int count, std::vector<std::uint16_t>& out);
  /// Advance every enabled drive by dt (lockstep: from a cycle write; realtime: the clock).
  void step(double dt);

  /// Writes since the last call, oldest first.
  std::vector<WriteRecord> take_log();
  std::uint32_t cycles() const { return cycle_; }
  double time_s() const { return t_; }

 private:
  enum class Kind { kGimbal, kStepper, kWheel };
  struct Drive {
    Kind kind;
    int index;
    std::map<int, std::uint16_t> regs;  // the layout's registers only
    std::uint16_t controlword = 0;
    std::uint16_t state = 0x0040;        // statusword: switch on disabled
    std::uint16_t error = 0;
    std::int64_t target = 0;             // target velocity register
    double angle = 0.0;                  // gimbal: true CMG angle, rad
    bool frozen = false;
    std::int64_t frozen_counts = 0;
  };

  bool enabled(const Drive& d) const;
  void control(Drive& d, std::uint16_t cw);
  void put(Drive& d, const gateway::RegisterObject& o, std::int64_t value);
  void refresh(Drive& d, double mean_rate);
  Drive* drive(int unit);
  bool limit_hit_ = false;
  bool error_done_ = false;

  gateway::GatewayParams p_;
  std::vector<gateway::GimbalDriveParams> gimbals_;
  std::vector<gateway::DriveMap> maps_;
  std::vector<gateway::RateServo> servos_;
  std::vector<gateway::RateServo> wheels_;
  gateway::DriveMap wheel_map_;
  gateway::StepperModel stepper_;
  gateway::StepperMap stepper_map_;
  std::map<int, Drive> drives_;  // by unit id
  std::uint32_t cycle_ = 0;
  double t_ = 0.0;
  std::vector<WriteRecord> log_;
};

}  // namespace hil::drive_sim
