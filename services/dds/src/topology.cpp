#include "hil/dds/topology.hpp"

namespace hil::dds {

namespace {

constexpr const char* kRoleNames[kRoleCount] = {"plant", "controller", "gateway", "operator", "recorder", "monitor"};

// The table's short names for its cells.
constexpr Role kPlant = Role::kPlant;
constexpr Role kController = Role::kController;
constexpr Role kGateway = Role::kGateway;
constexpr Role kOperator = Role::kOperator;
constexpr Role kRecorder = Role::kRecorder;
constexpr Role kMonitor = Role::kMonitor;
constexpr Qos kStream = Qos::kStream;
constexpr Qos kLatest = Qos::kLatest;
constexpr Qos kCommand = Qos::kCommand;
constexpr Qos kHeartbeat = Qos::kHeartbeat;
constexpr Guard kState = Guard::kState;
constexpr Guard kCommandGuard = Guard::kCommand;

}  // namespace

const char* role_name(Role r) { return kRoleNames[static_cast<int>(r)]; }

std::optional<Role> parse_role(const std::string& role) {
  for (int i = 0; i < kRoleCount; ++i)
    if (role == kRoleNames[i]) return static_cast<Role>(i);
  return std::nullopt;
}

std::optional<Role> role_of(const std::string& process_name) {
  return parse_role(process_name.substr(0, process_name.find('-')));
}

std::string role_names() {
  std::string s;
  for (int i = 0; i < kRoleCount; ++i) s += (i ? " | " : "") + std::string(kRoleNames[i]);
  return s;
}

std::string Roles::str() const {
  if (*this == all()) return "every role";
  std::string s;
  for (int i = 0; i < kRoleCount; ++i)
    if (has(static_cast<Role>(i))) s += (s.empty() ? "" : ", ") + std::string(kRoleNames[i]);
  return s;
}

const char* qos_name(Qos q) {
  switch (q) {
    case Qos::kStream: return "stream";
    case Qos::kLatest: return "latest";
    case Qos::kCommand: return "command";
    case Qos::kHeartbeat: return "heartbeat";
    case Qos::kMonitor: return "monitor";
  }
  return "?";
}

const char* qos_description(Qos q) {
  switch (q) {
    case Qos::kStream: return "reliable, keep-all, volatile";
    case Qos::kLatest: return "reliable, volatile, writer keep-last 32, reader keep-all";
    case Qos::kCommand: return "reliable, keep-last 1, transient-local";
    case Qos::kHeartbeat: return "reliable, keep-last 32, volatile";
    case Qos::kMonitor: return "best-effort, keep-last 256, volatile; readers only";
  }
  return "?";
}

const char* guard_description(Guard g) {
  switch (g) {
    case Guard::kState: return "access control";
    case Guard::kCommand: return "access control, payload signed or encrypted";
  }
  return "?";
}

std::string topology_markdown() {
  std::string s =
      "| topic | type | writers | readers | QoS lockstep | QoS realtime | start handshake | DDS-Security | meaning |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  auto qos = [](Qos q) { return std::string(qos_name(q)) + " (" + qos_description(q) + ")"; };
  for (const auto& t : topics())
    s += std::string("| `") + t.name + "` | `" + t.type + "` | " + t.writers.str() +
         " | " + t.readers.str() + " | " +
         qos(t.lockstep) + " | " + qos(t.realtime) + " | " + (t.handshake ? "yes" : "no") + " | " +
         guard_description(t.guard) + " | " + t.meaning + " |\n";
  return s;
}

const std::vector<TopicInfo>& topics() {
#define HIL_TOPIC_ROW(Type, name, lockstep, realtime, writers, readers, handshake, guard, meaning) \
  TopicInfo{"hil::" #Type, name, lockstep, realtime, Roles(writers), Roles(readers), handshake, guard, meaning},
  static const std::vector<TopicInfo> table = {HIL_TOPICS(HIL_TOPIC_ROW)};
#undef HIL_TOPIC_ROW
  return table;
}

const TopicInfo* find_topic(const std::string& name) {
  for (const auto& t : topics())
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace hil::dds
