#include "hil/gateway/backend_registry.hpp"

#include <stdexcept>

namespace hil::gateway {

BackendRegistry::BackendRegistry(std::vector<BackendInfo> backends) : all_(std::move(backends)) {
  for (std::size_t i = 0; i < all_.size(); ++i) {
    const BackendInfo& b = all_[i];
    if (b.name.empty() || !b.visit || !b.check || !b.make)
      throw std::logic_error("hil::gateway::BackendRegistry: backend " + std::to_string(i) + " ('" + b.name +
                             "') needs a name, its section's declarations, a check and a factory");
    for (std::size_t j = 0; j < i; ++j)
      if (all_[j].name == b.name)
        throw std::logic_error("hil::gateway::BackendRegistry: backend '" + b.name + "' registered twice");
  }
}

const BackendInfo* BackendRegistry::find(const std::string& name) const {
  for (const auto& b : all_)
    if (b.name == name) return &b;
  return nullptr;
}

std::vector<std::string> BackendRegistry::names() const {
  std::vector<std::string> n;
  for (const auto& b : all_) n.push_back(b.name);
  return n;
}

std::unique_ptr<DriveBackend> BackendRegistry::make(const GatewayParams& p) const {
  config::refuse("hil::gateway", check(p));
  return find(p.backend)->make(p);
}

}  // namespace hil::gateway
