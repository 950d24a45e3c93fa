// The topology of a bench: every topic of the testbed declared once, in one table.
//
// A row says: the IDL type, the topic name, the QoS profile in lockstep and in
// realtime, which roles write the topic and which read it. Everything else follows
// from it: the typed endpoints a process may create (Participant refuses a role that
// is not in the row), the QoS they get, the start handshake (who must be matched with
// whom before step 0), the interface document and, later, the access-control grants.
//
// Roles: a process has a name unique in its run ("plant", "recorder-2") and a role,
// the name up to the first '-'. Passive roles (recorder, monitor) read; the operator
// writes the operator topics.
#pragma once

#include "hil/run/run_config.hpp"

#include "hil.h"
#include "hilPubSubTypes.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hil::dds {

enum class Role : std::uint8_t {
  kPlant,       ///< plant simulator or a real table: the lockstep clock
  kController,  ///< attitude law and steering
  kGateway,     ///< actuator gateway: the only writer of what the drives did
  kOperator,    ///< operator tools: targets and the emergency stop
  kRecorder,    ///< records a run (part of a run's start handshake when admitted)
  kMonitor,     ///< reads anything, writes nothing but its heartbeat (hil echo, status)
};
constexpr int kRoleCount = 6;

const char* role_name(Role r);
/// "plant" -> kPlant; nullopt for a name that is no role.
std::optional<Role> parse_role(const std::string& role);
/// The role of a process name: the name up to its first '-' ("recorder-2" -> recorder).
std::optional<Role> role_of(const std::string& process_name);
/// "plant | controller | gateway | operator | recorder | monitor"
std::string role_names();

/// A set of roles.
class Roles {
 public:
  constexpr Roles() = default;
  constexpr Roles(Role r) : bits_(1u << static_cast<unsigned>(r)) {}  // NOLINT: a role is a set of one
  constexpr Roles operator|(Roles o) const { return Roles(bits_ | o.bits_); }
  constexpr bool has(Role r) const { return (bits_ >> static_cast<unsigned>(r)) & 1u; }
  constexpr bool operator==(Roles o) const { return bits_ == o.bits_; }
  static constexpr Roles all() { return Roles((1u << kRoleCount) - 1u); }
  /// "controller, recorder"; "every role" for all().
  std::string str() const;

 private:
  constexpr explicit Roles(unsigned bits) : bits_(bits) {}
  unsigned bits_ = 0;
};
constexpr Roles operator|(Role a, Role b) { return Roles(a) | Roles(b); }

/// QoS profiles of endpoints (applied in participant.cpp). Data sharing is off on every
/// endpoint (docs/fastdds.md#data-sharing-off).
enum class Qos {
  /// Lockstep streams: reliable, keep-all, volatile, fast heartbeat. Nothing lost.
  kStream,
  /// Realtime streams: reliable, volatile; writer keep-last 32 (never blocks on a slow
  /// reader), reader keep-all up to 4096 (a flood from one writer cannot displace
  /// another's sample). A reader takes every sample and acts on the newest.
  kLatest,
  /// Operator commands (targets, e-stop): reliable, transient-local keep-last 1, so a
  /// process that starts late still gets the last one.
  kCommand,
  /// Heartbeats: reliable, keep-last 32 (unkeyed: every sender shares the history).
  kHeartbeat,
  /// A monitor's reader of a stream (hil echo, hil hz; TopicInfo::monitor): best effort,
  /// keep-last 256. It never slows or blocks a writer and never asks for a repair, so a
  /// monitor coming and going cannot disturb a run (docs/fastdds.md#monitor-deadlock).
  /// Readers only.
  kMonitor,
};
const char* qos_name(Qos q);
/// "reliable, keep-all, volatile": what a profile sets, for docs and tools.
const char* qos_description(Qos q);

/// What DDS-Security guards on a topic (docs/security.md). Every topic has read and
/// write access control: only the roles of its row may read or write it.
enum class Guard {
  kState,    ///< access control; payloads in the clear (state, diagnostics, heartbeats)
  kCommand,  ///< access control and payloads signed or encrypted (what moves hardware)
};
/// "access control" | "access control, payload signed or encrypted"
const char* guard_description(Guard g);

/// One row of the table.
struct TopicInfo {
  const char* type;     ///< IDL type, e.g. "hil::PlantState"
  const char* name;     ///< topic name, e.g. "hil/plant_state"
  Qos lockstep;         ///< profile in lockstep
  Qos realtime;         ///< profile in realtime
  Roles writers;        ///< roles that write it
  Roles readers;        ///< roles that read it
  /// Part of the start handshake: before step 0 a process's endpoint on this topic must
  /// be matched with every peer of the run whose role is on the other side.
  bool handshake;
  Guard guard;          ///< what DDS-Security guards (the lab governance follows it)
  const char* meaning;  ///< one line for docs and `hil topics`

  Qos qos(ClockMode m) const { return m == ClockMode::kLockstep ? lockstep : realtime; }
  /// The profile a monitor (hil echo, hil hz) reads it with: best effort for the streams
  /// and the clock (docs/fastdds.md#monitor-deadlock); operator commands and heartbeats
  /// keep theirs, so a late monitor still gets the latched e-stop.
  Qos monitor() const { return realtime == Qos::kLatest ? Qos::kMonitor : realtime; }
};

// The table. Columns: IDL type, topic name, QoS lockstep, QoS realtime, writer roles,
// reader roles, start handshake, DDS-Security guard, meaning.
#define HIL_TOPICS(X)                                                                                       \
  X(PlantState, "hil/plant_state", kStream, kLatest, kPlant,                                                \
    kController | kRecorder | kMonitor, true, kState, "state of step k: truth and sensor readings")          \
  X(ActuatorCommand, "hil/actuator_command", kStream, kLatest, kController,                                 \
    kGateway | kPlant | kRecorder | kMonitor, true, kCommandGuard,                                          \
    "controller's answer to step k: gimbal, stepper, wheel")                                                \
  X(ActuatorState, "hil/actuator_state", kStream, kLatest, kGateway, kPlant | kRecorder | kMonitor, true,     \
    kState, "what the drives achieved over step k, faults, rejects, SAFE")                                  \
  X(ControllerStatus, "hil/controller_status", kStream, kLatest, kController, kRecorder | kMonitor, true,     \
    kState, "steering diagnostics of step k")                                                              \
  X(SimClock, "hil/clock", kLatest, kLatest, kPlant, kController | kGateway | kRecorder | kMonitor, false,     \
    kState, "realtime: the plant's sim time and time scale; followed when run.time_scale is not 1")           \
  X(AttitudeTarget, "hil/attitude_target", kCommand, kCommand, kOperator,                                   \
    kController | kRecorder | kMonitor, false, kCommandGuard, "desired attitude from a sim time on")         \
  X(EmergencyStop, "hil/emergency_stop", kCommand, kCommand, kOperator, kGateway | kRecorder | kMonitor,      \
    false, kCommandGuard, "engage or release the emergency stop")                                          \
  X(Heartbeat, "hil/heartbeat", kHeartbeat, kHeartbeat, Roles::all(), Roles::all(), false, kState,           \
    "liveliness, state and health of every process, 2 Hz")

/// Every topic, in table order.
const std::vector<TopicInfo>& topics();
/// The row of a topic name; nullptr when no topic has that name.
const TopicInfo* find_topic(const std::string& name);
/// The table as markdown (README "Topics", docs/interface.md): one row per topic.
std::string topology_markdown();

/// The IDL type behind each row, for typed endpoints.
template <class T>
struct Topic;

namespace detail {
// The row of a type by its index in the table (declaration order).
enum TopicIndex : int {
#define HIL_TOPIC_INDEX(Type, ...) k##Type,
  HIL_TOPICS(HIL_TOPIC_INDEX)
#undef HIL_TOPIC_INDEX
};
}  // namespace detail

#define HIL_TOPIC_TRAITS(Type, ...)                                                  \
  template <>                                                                        \
  struct Topic<hil::Type> {                                                          \
    using PubSub = hil::Type##PubSubType;                                            \
    static const TopicInfo& info() { return topics()[detail::k##Type]; }             \
  };
HIL_TOPICS(HIL_TOPIC_TRAITS)
#undef HIL_TOPIC_TRAITS

}  // namespace hil::dds
