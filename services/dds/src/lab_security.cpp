#include "hil/dds/lab_security.hpp"

namespace hil::dds {

security::Grant lab_grant(Role r) {
  security::Grant g;
  for (const auto& t : topics()) {
    if (t.writers.has(r)) g.publish.push_back(t.name);
    if (t.readers.has(r)) g.subscribe.push_back(t.name);
  }
  return g;
}

security::InitOptions lab_governance(security::Protection payload) {
  security::InitOptions o;
  o.discovery = payload;
  o.liveliness = payload;
  for (const auto& t : topics()) {
    security::TopicRule r;
    r.topic = t.name;
    const bool command = t.guard == Guard::kCommand;
    r.data = command ? payload : security::Protection::kNone;
    r.metadata = command ? payload : security::Protection::kNone;
    o.rules.push_back(r);
  }
  security::TopicRule rest;
  rest.topic = "*";
  o.rules.push_back(rest);
  return o;
}

std::string lab_grants_markdown() {
  auto list = [](const std::vector<std::string>& topics) {
    std::string s;
    for (const auto& t : topics)
      if (t != "hil/heartbeat") s += (s.empty() ? "`" : ", `") + t + "`";
    return s.empty() ? std::string("nothing else") : s;
  };
  std::string s = "| role | writes | reads |\n|---|---|---|\n";
  for (int i = 0; i < kRoleCount; ++i) {
    const auto g = lab_grant(static_cast<Role>(i));
    s += std::string("| ") + role_name(static_cast<Role>(i)) + " | " + list(g.publish) + " | " + list(g.subscribe) + " |\n";
  }
  return s;
}

}  // namespace hil::dds
