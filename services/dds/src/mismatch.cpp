#include "hil/dds/mismatch.hpp"

#include <algorithm>

namespace hil::dds {

namespace {

const char* durability_name(int d) {
  switch (d) {
    case 0: return "volatile";
    case 1: return "transient-local";
    case 2: return "transient";
    case 3: return "persistent";
    default: return "?";
  }
}

std::string partitions_text(const std::vector<std::string>& p) {
  if (p.empty()) return "the default partition";
  std::string s = p.size() == 1 ? "partition " : "partitions ";
  for (std::size_t i = 0; i < p.size(); ++i) s += (i ? ", '" : "'") + p[i] + "'";
  return s;
}

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

/// The first reason `theirs` (the other side) cannot match `mine`, or "".
std::string mismatch(const LocalEndpoint& mine, const RemoteEndpoint& theirs, const std::string& who,
                     const std::string& self) {
  const char* verb = theirs.writer ? "publishes" : "reads";
  const char* my_verb = mine.writer ? "publishes" : "reads";
  if (!has(theirs.partitions, mine.partition))
    return who + " " + verb + " " + mine.topic + " on " + partitions_text(theirs.partitions) + " but this " + self +
           " is on '" + mine.partition + "'";
  if (theirs.type != mine.type)
    return who + " " + verb + " " + mine.topic + " as type '" + theirs.type + "' but this " + self + " " + my_verb +
           " '" + mine.type + "'";
  // Offered (the writer's) must be at least what is requested (the reader's).
  const bool w_rel = mine.writer ? mine.reliable : theirs.reliable;
  const bool r_rel = mine.writer ? theirs.reliable : mine.reliable;
  const int w_dur = mine.writer ? mine.durability : theirs.durability;
  const int r_dur = mine.writer ? theirs.durability : mine.durability;
  const std::string side = theirs.writer ? "writer" : "reader";
  const std::string my_side = mine.writer ? "writer" : "reader";
  if (r_rel && !w_rel)
    return who + "'s " + side + " on " + mine.topic + (theirs.writer ? " offers best-effort" : " requests reliable") +
           " but this " + self + "'s " + my_side + (mine.writer ? " offers best-effort" : " requests reliable");
  if (r_dur > w_dur)
    return who + "'s " + side + " on " + mine.topic + (theirs.writer ? " offers " : " requests ") +
           durability_name(theirs.durability) + " but this " + self + "'s " + my_side +
           (mine.writer ? " offers " : " requests ") + durability_name(mine.durability);
  return "";
}

}  // namespace

std::string explain_unmatched(const Directory& d, const LocalEndpoint& mine, const std::string& peer,
                              const std::string& self) {
  const auto participants = d.participants();
  const auto endpoints = d.endpoints();
  auto on_topic = [&](const GuidPrefix& prefix) {
    std::vector<RemoteEndpoint> out;
    for (const auto& e : endpoints)
      if (prefix_of(e.guid) == prefix && e.topic == mine.topic && e.writer != mine.writer) out.push_back(e);
    return out;
  };
  // Candidates by name, this partition first.
  std::vector<PeerInfo> named;
  for (const auto& p : participants)
    if (p.name == peer) named.push_back(p);
  std::stable_sort(named.begin(), named.end(),
                   [&](const PeerInfo& a, const PeerInfo& b) { return (a.partition == mine.partition) > (b.partition == mine.partition); });
  std::string why;
  for (const auto& p : named) {
    const auto eps = on_topic(p.prefix);
    std::string reason;
    for (const auto& e : eps) {
      reason = mismatch(mine, e, p.str(), self);
      if (reason.empty()) {
        reason = "discovered, matching";
        break;
      }
    }
    if (eps.empty()) {
      if (!p.partition.empty() && p.partition != mine.partition)
        reason = p.str() + " is on partition '" + p.partition + "' but this " + self + " is on '" + mine.partition + "'";
      else
        reason = p.str() + " is discovered but has no " + (mine.writer ? "reader of " : "writer on ") + mine.topic;
    }
    if (reason == "discovered, matching") return reason;  // one compatible candidate: only time is missing
    if (why.empty()) why = reason;
  }
  if (!named.empty()) return why;
  // Not discovered by name: a process of the peer's role under another name, or one that
  // announces no role (another vendor's), on the topic in this partition is worth naming.
  const std::string peer_role = peer.substr(0, peer.find('-'));
  std::string foreign;
  int shown = 0;
  for (const auto& e : endpoints) {
    if (e.topic != mine.topic || e.writer == mine.writer || !has(e.partitions, mine.partition)) continue;
    const auto who = d.find(prefix_of(e.guid));
    const std::string name = who ? who->str() : "participant " + to_string(prefix_of(e.guid));
    if (who && (who->name == peer || (!who->role.empty() && who->role != peer_role))) continue;
    if (shown++ == 2) {
      foreign += ", ...";
      break;
    }
    foreign += (foreign.empty() ? "" : ", ") + name;
  }
  std::string out = "not discovered";
  if (!foreign.empty())
    out += std::string("; ") + (mine.writer ? "a reader" : "a writer") + " on " + mine.topic + " in '" + mine.partition +
           "' belongs to " + foreign + ", not to " + peer;
  return out;
}

}  // namespace hil::dds
