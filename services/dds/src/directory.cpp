#include "hil/dds/directory.hpp"

#include <cstdio>

namespace hil::dds {

std::string to_string(const GuidPrefix& p) {
  std::string s;
  char b[4];
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
    if (i % 4 == 3 && i + 1 < p.size()) s += '.';
  }
  return s;
}

std::string PeerInfo::str() const {
  std::string s = name.empty() ? "participant " + to_string(prefix) : name;
  if (!host.empty() || pid) s += " (host " + (host.empty() ? std::string("?") : host) + ", pid " + std::to_string(pid) + ")";
  return s;
}

void Directory::participant_seen(const PeerInfo& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  peers_[p.prefix] = p;
}

void Directory::set_secured(bool secured) {
  std::lock_guard<std::mutex> lock(mutex_);
  secured_ = secured;
}

void Directory::participant_authenticated(const GuidPrefix& prefix, bool ok) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (ok) authenticated_.insert(prefix);
  else authenticated_.erase(prefix);
}

bool Directory::visible(const GuidPrefix& prefix) const { return !secured_ || authenticated_.count(prefix) > 0; }

void Directory::participant_gone(const GuidPrefix& prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  peers_.erase(prefix);
  authenticated_.erase(prefix);
  for (auto it = endpoints_.begin(); it != endpoints_.end();) {
    if (prefix_of(it->first) == prefix) it = endpoints_.erase(it);
    else ++it;
  }
}

void Directory::endpoint_seen(const RemoteEndpoint& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_[e.guid] = e;
}

void Directory::endpoint_gone(const Guid& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.erase(guid);
}

std::optional<PeerInfo> Directory::find(const GuidPrefix& prefix) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = peers_.find(prefix);
  if (it == peers_.end() || !visible(prefix)) return std::nullopt;
  return it->second;
}

std::string Directory::name_of(const Guid& endpoint) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = peers_.find(prefix_of(endpoint));
  return it == peers_.end() || !visible(it->first) ? std::string() : it->second.name;
}

std::string Directory::identity_of(const Guid& endpoint, std::string* role) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = peers_.find(prefix_of(endpoint));
  if (it != peers_.end() && !visible(it->first)) it = peers_.end();
  if (role) *role = it == peers_.end() ? std::string() : it->second.identity_role;
  return it == peers_.end() ? std::string() : it->second.identity;
}

std::vector<PeerInfo> Directory::participants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<PeerInfo> out;
  for (const auto& [k, v] : peers_)
    if (visible(k)) out.push_back(v);
  return out;
}

std::vector<PeerInfo> Directory::unauthenticated() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<PeerInfo> out;
  for (const auto& [k, v] : peers_)
    if (!visible(k)) out.push_back(v);
  return out;
}

std::vector<RemoteEndpoint> Directory::endpoints() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<RemoteEndpoint> out;
  for (const auto& [k, v] : endpoints_)
    if (visible(prefix_of(k))) out.push_back(v);
  return out;
}

}  // namespace hil::dds
