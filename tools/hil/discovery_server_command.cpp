#include "discovery_server_command.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/dds/participant.hpp"
#include "hil/run/shutdown.hpp"

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

namespace hil::tools {

namespace {

struct Options {
  std::string listen = "127.0.0.1:11811";
  int id = 0;
  int domain = 0;
};

int serve(const Options& o) {
  dds::ServerAddress a;
  if (const std::string why = dds::parse_server_address(o.listen, &a); !why.empty()) {
    std::fprintf(stderr, "hil discovery-server: --listen: expected %s, found '%s'\n", why.c_str(), o.listen.c_str());
    return cli::kUsage;
  }
  install_shutdown_handlers();
  std::unique_ptr<dds::DiscoveryServer> server;
  try {
    server = std::make_unique<dds::DiscoveryServer>(o.domain, o.id, a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil discovery-server: %s\n", e.what());
    return cli::kProcessFailed;
  }
  std::printf("hil discovery-server: server id %d listening on %s:%d (clients: dds.discovery: server, "
              "dds.discovery_server entry %d = \"%s:%d\")\n",
              o.id, a.ip.c_str(), a.port, o.id, a.ip.c_str(), a.port);
  std::fflush(stdout);
  // Clients coming and going, for the operator.
  std::map<dds::GuidPrefix, std::string> known;
  while (!shutdown_requested()) {
    std::map<dds::GuidPrefix, std::string> now;
    for (const auto& p : server->directory().participants()) now[p.prefix] = p.str();
    for (const auto& [k, v] : now)
      if (!known.count(k)) std::printf("hil discovery-server: + %s\n", v.c_str());
    for (const auto& [k, v] : known)
      if (!now.count(k)) std::printf("hil discovery-server: - %s\n", v.c_str());
    if (now != known) std::fflush(stdout);
    known = std::move(now);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::printf("hil discovery-server: stopped\n");
  return cli::kDone;
}

}  // namespace

void add_discovery_server_command(cli::Program& hil) {
  auto o = std::make_shared<Options>();
  auto& cmd = hil.command("discovery-server",
                          "run a Fast DDS discovery server for runs with dds.discovery: server (until Ctrl-C)",
                          [o] { return serve(*o); });
  cmd.add_option("--listen", o->listen, "the UDPv4 address and port to listen on (an address of this host)")
      ->capture_default_str()
      ->type_name("ADDRESS:PORT");
  cmd.add_option("--id", o->id, "server id: the position of this server in the clients' dds.discovery_server")
      ->capture_default_str()
      ->check(cli::integer_in(0, 255))
      ->type_name("N");
  cmd.add_option("--domain", o->domain, "DDS domain of the server's own participant")
      ->capture_default_str()
      ->check(cli::integer_in(0, 232))
      ->type_name("N");
}

}  // namespace hil::tools
