// DDS deployment settings of one process: domain, partition, network profile, discovery.
#pragma once

#include "hil/config/params.hpp"

#include <string>
#include <vector>

namespace hil::dds {

/// s; the default participant lease (dds.lease_duration_s), also the discovery server's.
constexpr double kDefaultLeaseDurationS = 10.0;
/// s; how often every participant announces itself; a lease holds at least three.
constexpr double kAnnouncementPeriodS = 1.0;
/// s; the default lease of a recorder (dds.recorder_lease_s), announced every quarter of it.
constexpr double kDefaultRecorderLeaseS = 3.0;

/// DDS-Security of one process (docs/security.md): the lab keystore and the identity in
/// it. Absent: no security, refused with transport network unless written out as
/// `dds.security: off`.
struct SecurityConfig {
  bool given = false;    ///< a `dds.security` mapping was given: authentication, access control, crypto on
  bool off = false;      ///< `dds.security: off` written in the file (a warning at every start)
  std::string keystore;  ///< the lab keystore folder (`hil security init`), relative to the YAML file
  std::string identity;  ///< the identity in the keystore; "" = the process name (--name)
};

struct DdsConfig {
  int domain_id = 42;                 ///< DDS domain, 0..232; tests use private ids
  std::string partition = "bench0";   ///< one partition per bench keeps two rigs apart
  /// Network profile:
  ///  loopback      shared memory + UDPv4 on 127.0.0.1 only (default: nothing leaves the host;
  ///                with DDS-Security UDPv4 alone, see uses_shared_memory)
  ///  shm           shared memory only
  ///  udp_loopback  UDPv4 on 127.0.0.1 only (what another vendor on this host can join)
  ///  network       UDPv4 on `interfaces` (a lab deployment opts in explicitly) + SHM (not
  ///                with DDS-Security)
  std::string transport = "loopback";
  std::vector<std::string> interfaces;  ///< network profile: local interface addresses to use
  /// How participants find each other (docs/fastdds.md#discovery-modes):
  ///  unicast    SIMPLE discovery to `peers` only, no multicast (loopback profiles: 127.0.0.1)
  ///  multicast  SIMPLE discovery by multicast on `interfaces` (transport network)
  ///  server     a client of the Fast DDS discovery servers in `discovery_server`
  std::string discovery = "unicast";
  std::vector<std::string> peers;             ///< discovery unicast, transport network: peer addresses
  std::vector<std::string> discovery_server;  ///< discovery server: "ADDRESS[:PORT]", entry i is server id i
  /// s; a participant silent this long is dropped by its peers (the DDS participant lease,
  /// announced by each participant; it announces itself every kAnnouncementPeriodS).
  double lease_duration_s = kDefaultLeaseDurationS;
  /// s; the lease of a recorder participant instead (announced every quarter of it): a
  /// killed recorder holds the lockstep writers until its peers forget it
  /// (docs/fastdds.md#dead-reader).
  double recorder_lease_s = kDefaultRecorderLeaseS;
  /// A Fast DDS XML profiles file whose default profiles are the base of every QoS;
  /// what this section and the topology set wins (docs/fastdds.md#profile-loading).
  /// Relative to the YAML file it is given in; "" = none.
  std::string profiles;
  SecurityConfig security;  ///< DDS-Security (docs/security.md)
};

/// The network profiles dds.transport accepts.
const std::vector<std::string>& transports();
/// The discovery modes dds.discovery accepts.
const std::vector<std::string>& discovery_modes();
/// Whether the participants of `c` carry shared memory beside UDP: `shm` always,
/// `loopback` and `network` only without DDS-Security (with it, shared memory beside UDP
/// stalled handshakes in Fast DDS 2.9.1: docs/fastdds.md#security-handshake-stall),
/// `udp_loopback` never.
bool uses_shared_memory(const DdsConfig& c);

/// Port of a discovery server when an address gives none (Fast DDS's and ROS 2's default).
constexpr int kDiscoveryServerPort = 11811;

/// A discovery server address: "10.0.0.5:11811", "127.0.0.1" (port kDiscoveryServerPort).
struct ServerAddress {
  std::string ip;
  int port = kDiscoveryServerPort;
};
/// Parses "A.B.C.D[:PORT]"; "" on success, else what is wrong ("expected ...").
std::string parse_server_address(const std::string& text, ServerAddress* out);
/// True for a dotted IPv4 address ("10.77.0.1").
bool is_ipv4(const std::string& text);

/// The `dds` keys, declared once.
void visit(config::Visitor& v, DdsConfig& c);
/// Every problem of `c` (declared ranges; transport network needs interfaces; each
/// discovery mode's keys and addresses). The environment is checked apart.
std::vector<config::Issue> check(const DdsConfig& c);
/// Fast DDS environment variables that would change discovery behind the
/// configuration's back: ROS_DISCOVERY_SERVER and FASTDDS_ENVIRONMENT_FILE are refused
/// (docs/fastdds.md#ros-discovery-server). Issues at key dds.discovery.
std::vector<config::Issue> environment_issues();
/// Every problem of identity `identity` in the keystore of `c` (missing, expired,
/// not-yet-valid or tampered files, another CA, a private key readable by others), each
/// at key dds.security naming the file and the reason; none when security is not given.
std::vector<config::Issue> security_issues(const SecurityConfig& c, const std::string& identity);
/// The line every process prints at start with `dds.security: off` (empty otherwise).
std::string security_warning(const DdsConfig& c, const std::string& process);
/// Reads the `dds` section (all keys optional). HIL_DOMAIN_ID in the environment,
/// when set, overrides domain_id (how `hil run` and the tests give a private domain).
DdsConfig loadDdsConfig(const hil::config::Node& root);

}  // namespace hil::dds
