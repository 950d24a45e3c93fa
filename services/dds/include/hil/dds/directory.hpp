// Who is on the domain: every participant a process discovered, with the identity it
// announces (process name, role, host, pid, partition, run), and every remote endpoint
// on a testbed topic. Filled by the participant's discovery listener (Fast DDS threads),
// read by the process (thread-safe).
//
// The identity is announced as participant properties (hil.role, hil.host, hil.pid,
// hil.partition, hil.run) beside the participant name, so a peer is recognised by what
// it is, not by how many endpoints happen to match (docs/interface.md#identity).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace hil::dds {

/// The 12-byte GUID prefix of a participant; the first 12 bytes of every endpoint's GUID.
using GuidPrefix = std::array<std::uint8_t, 12>;
/// An endpoint's 16-byte GUID (prefix + entity id), as Fast DDS instance handles carry it.
using Guid = std::array<std::uint8_t, 16>;
inline GuidPrefix prefix_of(const Guid& g) {
  GuidPrefix p{};
  for (int i = 0; i < 12; ++i) p[static_cast<std::size_t>(i)] = g[static_cast<std::size_t>(i)];
  return p;
}
std::string to_string(const GuidPrefix& p);

/// A participant as it announced itself.
struct PeerInfo {
  GuidPrefix prefix{};
  std::string name;       ///< participant name: the process name ("plant", "recorder-2")
  std::string role;       ///< hil.role ("" for a participant that is not a testbed process)
  std::string host;       ///< hil.host: the host name it runs on
  std::uint32_t pid = 0;  ///< hil.pid
  std::string partition;  ///< hil.partition: the partition its endpoints use
  std::string run;        ///< hil.run: the run id it belongs to ("" when started by hand)
  double lease_s = 0;     ///< s; its announced lease (dds.lease_duration_s): how long it stays known once silent
  /// DDS-Security: the CN and OU (role) of the certificate it authenticated with, from
  /// its identity token; "" without security. Fast DDS reports a secured participant only
  /// once authenticated, and access control vouches for what its endpoints may do.
  std::string identity;
  std::string identity_role;
  /// "plant (host lab2, pid 4711)"
  std::string str() const;
};

/// A remote reader or writer on one of the testbed's topics.
struct RemoteEndpoint {
  Guid guid{};
  bool writer = false;
  std::string topic;
  std::string type;
  std::vector<std::string> partitions;
  bool reliable = true;  ///< reliability: RELIABLE (else BEST_EFFORT)
  /// durability: 0 volatile, 1 transient-local, 2 transient, 3 persistent (DDS order)
  int durability = 0;
};

class Directory {
 public:
  /// Discovery events (called by the participant's listener).
  void participant_seen(const PeerInfo& p);
  void participant_gone(const GuidPrefix& prefix);
  void endpoint_seen(const RemoteEndpoint& e);
  void endpoint_gone(const Guid& guid);
  /// DDS-Security: Fast DDS reports a participant when it is discovered, before the
  /// handshake; a secured directory shows only those that authenticated since.
  void set_secured(bool secured);
  void participant_authenticated(const GuidPrefix& prefix, bool ok);

  /// The participant with this prefix, if it was discovered and is still there.
  std::optional<PeerInfo> find(const GuidPrefix& prefix) const;
  /// The process name behind an endpoint GUID ("" when unknown).
  std::string name_of(const Guid& endpoint) const;
  /// The authenticated identity (certificate CN) behind an endpoint GUID ("" when
  /// unknown or without security), and its role (OU) in *role when given.
  std::string identity_of(const Guid& endpoint, std::string* role = nullptr) const;
  /// Every participant present now.
  std::vector<PeerInfo> participants() const;
  /// Secured: the participants discovered that have not authenticated (yet, or ever).
  std::vector<PeerInfo> unauthenticated() const;
  /// Every remote endpoint present now.
  std::vector<RemoteEndpoint> endpoints() const;

 private:
  bool visible(const GuidPrefix& prefix) const;  // under mutex_

  mutable std::mutex mutex_;
  bool secured_ = false;
  std::set<GuidPrefix> authenticated_;
  std::map<GuidPrefix, PeerInfo> peers_;
  std::map<Guid, RemoteEndpoint> endpoints_;
};

}  // namespace hil::dds
