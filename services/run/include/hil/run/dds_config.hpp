// DDS deployment settings of one process: domain, partition, network profile.
#pragma once

#include "hil/config/params.hpp"

#include <string>
#include <vector>

namespace hil::dds {

struct DdsConfig {
  int domain_id = 42;                 ///< DDS domain, 0..232; tests use private ids
  std::string partition = "bench0";   ///< one partition per bench keeps two rigs apart
  /// Network profile:
  ///  loopback      shared memory + UDPv4 on 127.0.0.1 only (default: nothing leaves the host)
  ///  shm           shared memory only
  ///  udp_loopback  UDPv4 on 127.0.0.1 only (what another vendor on this host can join)
  ///  network       UDPv4 on `interfaces` (a lab deployment opts in explicitly) + SHM
  std::string transport = "loopback";
  std::vector<std::string> interfaces;  ///< network profile: local interface addresses to use
  std::vector<std::string> peers;       ///< network profile: unicast discovery peers (addresses)
};

/// The network profiles dds.transport accepts.
const std::vector<std::string>& transports();

/// The `dds` keys, declared once.
void visit(config::Visitor& v, DdsConfig& c);
/// Every problem of `c` (declared ranges; transport network needs interfaces).
std::vector<config::Issue> check(const DdsConfig& c);
/// Reads the `dds` section (all keys optional). HIL_DOMAIN_ID in the environment,
/// when set, overrides domain_id (how `hil run` and the tests give a private domain).
DdsConfig loadDdsConfig(const hil::config::Node& root);

}  // namespace hil::dds
