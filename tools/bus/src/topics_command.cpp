// `hil topics`: every topic on a domain and partition from discovery, with its type and
// its writers and readers by process and host, our topics and others alike.
#include "bus.hpp"
#include "commands.hpp"

#include "hil/cli/exit_codes.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <thread>

namespace hil::tools::bus {

namespace {

struct TopicsOptions {
  BusOptions bus;
  double wait_s = 2.0;
  bool all_partitions = false;
};

int topics(const TopicsOptions& o) {
  const Settings s = load_settings(o.bus, "monitor");
  // A participant without endpoints of its own: discovery reports this process's own
  // endpoints too, and they are no part of the bus being listed.
  Presence me(s.dds, own_name("monitor"), dds::Role::kMonitor);
  const auto& dir = me.participant().directory();
  // Discovery has no end: listen at least 1 s (participants announce every 100 ms at
  // first), then until nothing new came for 0.5 s, at most --wait.
  const auto start = std::chrono::steady_clock::now();
  auto last_change = start;
  std::size_t seen = 0;
  for (;;) {
    const std::size_t n = dir.participants().size() + dir.endpoints().size();
    const auto now = std::chrono::steady_clock::now();
    if (n != seen) {
      seen = n;
      last_change = now;
    }
    const double t = std::chrono::duration<double>(now - start).count();
    if (t >= o.wait_s || (t >= std::min(1.0, o.wait_s) && now - last_change > std::chrono::milliseconds(500))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  const std::string& part = s.dds.partition;
  auto in_partition = [&](const std::vector<std::string>& ps) {
    if (o.all_partitions) return true;
    for (const auto& p : ps)
      if (p == part) return true;
    return false;
  };
  struct Row {
    std::set<std::string> types;
    std::vector<std::string> writers, readers;
  };
  std::map<std::string, Row> rows;
  std::set<std::string> processes;
  std::size_t elsewhere = 0;
  for (const auto& e : dir.endpoints()) {
    if (!in_partition(e.partitions)) {
      ++elsewhere;
      continue;
    }
    const auto peer = dir.find(dds::prefix_of(e.guid));
    const std::string who = peer ? label(*peer) : "participant " + dds::to_string(dds::prefix_of(e.guid));
    Row& r = rows[e.topic];
    r.types.insert(e.type);
    (e.writer ? r.writers : r.readers).push_back(who);
    if (peer) processes.insert(peer->name);
  }
  for (const auto& p : dir.participants())
    if (o.all_partitions || p.partition == part || p.partition.empty()) processes.insert(p.name);
  if (rows.empty() && processes.empty()) {
    std::fprintf(stderr, "hil topics: nothing discovered on %s within %g s%s\n", where(s.dds).c_str(), o.wait_s,
                 elsewhere ? (" (" + std::to_string(elsewhere) + " endpoints in other partitions: --all-partitions)").c_str()
                           : "");
    return cli::kProcessFailed;
  }
  std::printf("%s: %zu topics, %zu processes\n", o.all_partitions ? ("domain " + std::to_string(s.dds.domain_id)).c_str()
                                                                    : where(s.dds).c_str(),
              rows.size(), processes.size());
  for (auto& [name, r] : rows) {
    const auto* t = dds::find_topic(name);
    std::string type = join({r.types.begin(), r.types.end()}, " | ");
    std::string note;
    if (!t) note = "  (not a testbed topic)";
    else if (r.types.size() != 1 || *r.types.begin() != t->type)
      note = std::string("  (the topology table says ") + t->type + ")";
    std::printf("%s  %s%s\n", name.c_str(), type.c_str(), note.c_str());
    std::sort(r.writers.begin(), r.writers.end());
    std::sort(r.readers.begin(), r.readers.end());
    std::printf("  writers: %s\n", r.writers.empty() ? "none" : join(r.writers).c_str());
    std::printf("  readers: %s\n", r.readers.empty() ? "none" : join(r.readers).c_str());
  }
  if (elsewhere && !o.all_partitions)
    std::printf("(%zu endpoints in other partitions: --all-partitions lists them)\n", elsewhere);
  return cli::kDone;
}

}  // namespace

void add_topics_command(cli::Program& hil) {
  auto o = std::make_shared<TopicsOptions>();
  auto& cmd = hil.command("topics", "list every topic on the bus with its type, writers and readers (from discovery)",
                          [o] { return topics(*o); });
  add_bus_options(cmd, o->bus);
  cmd.add_option("--wait", o->wait_s, "listen to discovery at most this long, s (default 2)")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.1, 60.0))
      ->type_name("S");
  cmd.add_flag("--all-partitions", o->all_partitions, "list the endpoints of every partition of the domain");
}

}  // namespace hil::tools::bus
