#include "hil/run/dds_config.hpp"
#include "hil/run/partition.hpp"

#include "hil/config/config.hpp"
#include "hil/security/keystore.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace hil::dds {

const std::vector<std::string>& transports() {
  static const std::vector<std::string> t = {"loopback", "shm", "udp_loopback", "network"};
  return t;
}

const std::vector<std::string>& discovery_modes() {
  static const std::vector<std::string> m = {"unicast", "multicast", "server"};
  return m;
}

bool uses_shared_memory(const DdsConfig& c) {
  if (c.transport == "shm") return true;
  return c.transport != "udp_loopback" && !c.security.given;
}

bool is_ipv4(const std::string& text) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= text.size()) {
    std::size_t j = i;
    long v = 0;
    while (j < text.size() && text[j] >= '0' && text[j] <= '9' && j - i < 3) v = v * 10 + (text[j++] - '0');
    if (j == i || v > 255) return false;
    ++parts;
    if (j == text.size()) break;
    if (text[j] != '.') return false;
    i = j + 1;
  }
  return parts == 4;
}

std::string parse_server_address(const std::string& text, ServerAddress* out) {
  ServerAddress a;
  const auto colon = text.find(':');
  a.ip = text.substr(0, colon);
  if (!is_ipv4(a.ip)) return "an IPv4 address with an optional port (10.0.0.5:11811)";
  if (colon != std::string::npos) {
    const std::string port = text.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || p < 1 || p > 65535) return "a port in 1..65535 after ':'";
    a.port = static_cast<int>(p);
  }
  if (out) *out = a;
  return "";
}

void visit(config::Visitor& v, DdsConfig& c) {
  v.optional_section("dds", "DDS deployment, read by every process", [&] {
    v.integer("domain_id", c.domain_id, {0, 232}, "DDS domain; HIL_DOMAIN_ID in the environment overrides it");
    v.text("partition", c.partition, "one partition per bench keeps two rigs apart");
    v.choice("transport", c.transport, transports(),
             "loopback: shared memory + UDPv4 on 127.0.0.1; shm; udp_loopback; network: UDPv4 on `interfaces` "
             "+ shared memory; with security, loopback and network leave shared memory out");
    v.texts("interfaces", c.interfaces, "transport network: the local interface addresses to use");
    v.choice("discovery", c.discovery, discovery_modes(),
             "unicast: to `peers` only, no multicast (loopback profiles: 127.0.0.1); multicast: on `interfaces` "
             "(transport network); server: a client of `discovery_server`");
    v.texts("peers", c.peers, "discovery unicast, transport network: the other hosts' addresses");
    v.texts("discovery_server", c.discovery_server,
            "discovery server: the servers as ADDRESS[:PORT] (port 11811), entry i is server id i");
    v.number("lease_duration_s", c.lease_duration_s, {3 * kAnnouncementPeriodS, 3600.0}, "s",
             "a peer silent this long is dropped from discovery (participants announce every second); "
             "docs/fastdds.md#lease-check-abort");
    v.number("recorder_lease_s", c.recorder_lease_s, {1.0, 3600.0}, "s",
             "a recorder's lease instead: a killed recorder holds a lockstep run's writers until it is dropped, "
             "and they wait at most 4 s (docs/fastdds.md#dead-reader)");
    v.text("profiles", c.profiles,
           "a Fast DDS XML profiles file (relative to this YAML file): the base of every QoS; these keys win",
           config::Opt::shown_as("none"));
    // `dds.security: off` (a word) is read by loadDdsConfig; the mapping is declared here.
    if (!c.security.off)
      v.optional_section(
          "security", "DDS-Security (docs/security.md); or the word `off`, required with transport network",
          [&] {
            v.text("keystore", c.security.keystore, "the lab keystore folder made by `hil security init` (relative to this YAML file)",
                   config::Opt::req());
            v.text("identity", c.security.identity, "this process's identity in the keystore (`hil security add`)",
                   config::Opt::shown_as("the process name"));
          },
          &c.security.given);
  });
}

std::vector<config::Issue> check(const DdsConfig& c) {
  auto out = config::check(visit, c);
  const bool loopback = c.transport != "network";
  if (c.transport == "network" && c.interfaces.empty())
    out.push_back({"", "dds.interfaces", "the local interface addresses to use with transport 'network'", "none"});
  for (std::size_t i = 0; i < c.interfaces.size(); ++i)
    if (!is_ipv4(c.interfaces[i]))
      out.push_back({"", "dds.interfaces[" + std::to_string(i) + "]", "an IPv4 address of this host", "'" + c.interfaces[i] + "'"});
  if (loopback && !c.interfaces.empty())
    out.push_back({"", "dds.interfaces", "no interfaces with transport '" + c.transport + "' (it uses 127.0.0.1 only)",
                   std::to_string(c.interfaces.size()) + " given"});
  // Each discovery mode has its own keys; a key of another mode is refused, never ignored.
  if (c.discovery == "unicast") {
    if (c.transport == "network" && c.peers.empty())
      out.push_back({"", "dds.peers", "the other hosts' addresses with discovery unicast and transport network", "none"});
    if (loopback && !c.peers.empty())
      out.push_back({"", "dds.peers", "no peers with transport '" + c.transport + "' (it discovers on 127.0.0.1)",
                     std::to_string(c.peers.size()) + " given"});
  } else if (!c.peers.empty()) {
    out.push_back({"", "dds.peers", "no peers with discovery " + c.discovery + " (peers are for discovery unicast)",
                   std::to_string(c.peers.size()) + " given"});
  }
  for (std::size_t i = 0; i < c.peers.size(); ++i)
    if (!is_ipv4(c.peers[i]))
      out.push_back({"", "dds.peers[" + std::to_string(i) + "]", "an IPv4 address", "'" + c.peers[i] + "'"});
  if (c.discovery == "multicast" && c.transport != "network")
    out.push_back({"", "dds.discovery", "multicast with transport network only (the loopback profiles discover by unicast on 127.0.0.1)",
                   "multicast with transport " + c.transport});
  if (c.discovery == "server") {
    if (c.transport == "shm")
      out.push_back({"", "dds.discovery", "server with a UDP transport (loopback, udp_loopback, network)", "server with transport shm"});
    if (c.discovery_server.empty())
      out.push_back({"", "dds.discovery_server", "the discovery servers (ADDRESS[:PORT]) with discovery server", "none"});
    if (c.discovery_server.size() > 256)
      out.push_back({"", "dds.discovery_server", "at most 256 servers (server ids 0..255)", std::to_string(c.discovery_server.size())});
  } else if (!c.discovery_server.empty()) {
    out.push_back({"", "dds.discovery_server", "no servers with discovery " + c.discovery + " (they are for discovery server)",
                   std::to_string(c.discovery_server.size()) + " given"});
  }
  for (std::size_t i = 0; i < c.discovery_server.size(); ++i) {
    ServerAddress a;
    const std::string key = "dds.discovery_server[" + std::to_string(i) + "]";
    if (const std::string why = parse_server_address(c.discovery_server[i], &a); !why.empty())
      out.push_back({"", key, why, "'" + c.discovery_server[i] + "'"});
    else if (loopback && a.ip.rfind("127.", 0) != 0)
      out.push_back({"", key, "a 127.x.x.x address with transport '" + c.transport + "' (use transport network to reach other hosts)",
                     "'" + c.discovery_server[i] + "'"});
  }
  if (c.transport == "network" && !c.security.given && !c.security.off)
    out.push_back({"", "dds.security",
                   "a keystore with transport network (dds.security: {keystore: DIR}), or 'dds.security: off' "
                   "written out (any host on the network could then command the drives)",
                   "none"});
  if (const std::string why = partition_problem(c.partition); !why.empty())
    out.push_back({"", "dds.partition", why.substr(0, why.find(", found")), "'" + c.partition + "'"});
  return out;
}

std::vector<config::Issue> environment_issues() {
  std::vector<config::Issue> out;
  // Fast DDS turns a SIMPLE participant into a client of these servers without a word;
  // discovery is the configuration's (dds.discovery), so the variable is refused.
  for (const char* var : {"ROS_DISCOVERY_SERVER", "FASTDDS_ENVIRONMENT_FILE"}) {
    const char* v = std::getenv(var);
    if (!v || !*v) continue;
    out.push_back({"", "dds.discovery",
                   std::string(var) + " unset (Fast DDS would switch this process to its discovery servers without "
                                      "saying so; give them as dds.discovery: server, dds.discovery_server: [...])",
                   std::string(var) + "='" + v + "'"});
  }
  return out;
}

std::vector<config::Issue> security_issues(const SecurityConfig& c, const std::string& identity) {
  std::vector<config::Issue> out;
  if (!c.given || c.keystore.empty()) return out;
  for (const auto& p : security::check_identity(c.keystore, identity))
    out.push_back({"", "dds.security", "a usable identity '" + identity + "' in keystore " + c.keystore, p.str()});
  return out;
}

std::string security_warning(const DdsConfig& c, const std::string& process) {
  if (!c.security.off) return "";
  return "hil-" + process + ": warning: dds.security: off on transport " + c.transport +
         ": any process " + (c.transport == "network" ? "on the network" : "on this host") +
         " that joins domain " + std::to_string(c.domain_id) + " can command the drives (docs/security.md)";
}

DdsConfig loadDdsConfig(const hil::config::Node& root) {
  DdsConfig c;
  const config::Node dds = root.optional_child("dds");
  if (dds.present() && dds.is_scalar("security")) {
    const std::string word = dds.text("security");
    if (word == "off") c.security.off = true;
    else dds.fail("security", "'off' or a mapping {keystore: DIR, identity: NAME}", "'" + word + "'");
  }
  config::read(root, visit, c);
  config::record(root, check(c));
  config::record(root, environment_issues());
  if (!c.profiles.empty()) {
    namespace fs = std::filesystem;
    fs::path p(c.profiles);
    if (p.is_relative()) p = fs::path(root.file()).parent_path() / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec) || !std::ifstream(p))
      root.fail("dds.profiles", "a readable Fast DDS XML profiles file", "'" + p.string() + "' (not found or unreadable)");
    c.profiles = p.string();
  }
  if (c.security.given && !c.security.keystore.empty()) {
    namespace fs = std::filesystem;
    fs::path p(c.security.keystore);
    if (p.is_relative()) p = fs::path(root.file()).parent_path() / p;
    c.security.keystore = p.lexically_normal().string();
  }
  if (const char* env_id = std::getenv("HIL_DOMAIN_ID")) {
    char* end = nullptr;
    const long v = std::strtol(env_id, &end, 10);
    if (end != env_id && *end == '\0' && v >= 0 && v <= 232) c.domain_id = static_cast<int>(v);
    else root.fail("dds.domain_id", "HIL_DOMAIN_ID in 0..232", std::string("'") + env_id + "'");
  }
  return c;
}

}  // namespace hil::dds
