#include "hil/run/dds_config.hpp"
#include "hil/run/partition.hpp"

#include "hil/config/config.hpp"

#include <cstdlib>
#include <string>

namespace hil::dds {

const std::vector<std::string>& transports() {
  static const std::vector<std::string> t = {"loopback", "shm", "udp_loopback", "network"};
  return t;
}

void visit(config::Visitor& v, DdsConfig& c) {
  v.optional_section("dds", "DDS deployment, read by every process", [&] {
    v.integer("domain_id", c.domain_id, {0, 232}, "DDS domain; HIL_DOMAIN_ID in the environment overrides it");
    v.text("partition", c.partition, "one partition per bench keeps two rigs apart");
    v.choice("transport", c.transport, transports(),
             "loopback: shared memory + UDPv4 on 127.0.0.1; shm; udp_loopback; network: UDPv4 on `interfaces` "
             "+ shared memory");
    v.texts("interfaces", c.interfaces, "transport network: the local interface addresses to use");
    v.texts("peers", c.peers, "transport network: unicast discovery peers (addresses)");
  });
}

std::vector<config::Issue> check(const DdsConfig& c) {
  auto out = config::check(visit, c);
  if (c.transport == "network" && c.interfaces.empty())
    out.push_back({"", "dds.interfaces", "the local interface addresses to use with transport 'network'", "none"});
  if (const std::string why = partition_problem(c.partition); !why.empty())
    out.push_back({"", "dds.partition", why.substr(0, why.find(", found")), "'" + c.partition + "'"});
  return out;
}

DdsConfig loadDdsConfig(const hil::config::Node& root) {
  DdsConfig c;
  config::read(root, visit, c);
  config::record(root, check(c));
  if (const char* env = std::getenv("HIL_DOMAIN_ID")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && v >= 0 && v <= 232) c.domain_id = static_cast<int>(v);
    else root.fail("dds.domain_id", "HIL_DOMAIN_ID in 0..232", std::string("'") + env + "'");
  }
  return c;
}

}  // namespace hil::dds
