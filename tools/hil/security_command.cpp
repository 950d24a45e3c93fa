#include "security_command.hpp"

#include "hil/cli/exit_codes.hpp"
#include "hil/dds/lab_security.hpp"
#include "hil/security/keystore.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace hil::tools {

namespace {

struct InitArgs {
  std::string dir;
  std::string protection = "encrypt";
  std::string organization = "hil lab";
  long days = 3650;
};

struct AddArgs {
  std::string dir, role, name;
  long days = 365;
};

int init(const InitArgs& a) {
  security::InitOptions o = dds::lab_governance(a.protection == "sign" ? security::Protection::kSign
                                                                         : security::Protection::kEncrypt);
  o.organization = a.organization;
  o.ca_days = a.days;
  try {
    security::init(a.dir, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil security init: %s\n", e.what());
    return cli::kConfigRefused;
  }
  const security::Paths k{a.dir};
  std::printf("hil security init: keystore %s (organization '%s', payloads of command topics: %s, CAs valid %ld days)\n"
              "  identity CA     %s\n  permissions CA  %s\n  governance      %s\n"
              "next: hil security add %s ROLE NAME for each process (roles: %s)\n",
              a.dir.c_str(), a.organization.c_str(), a.protection == "sign" ? "signed" : "encrypted", a.days,
              k.identity_ca_cert().c_str(), k.permissions_ca_cert().c_str(), k.governance_p7s().c_str(), a.dir.c_str(),
              dds::role_names().c_str());
  return cli::kDone;
}

int add(const AddArgs& a) {
  const auto role = dds::parse_role(a.role);
  if (!role) {
    std::fprintf(stderr, "hil security add: ROLE: expected one of %s, found '%s'\n", dds::role_names().c_str(),
                 a.role.c_str());
    return cli::kUsage;
  }
  security::AddOptions o;
  o.role = a.role;
  o.name = a.name;
  o.grant = dds::lab_grant(*role);
  o.days = a.days;
  try {
    security::add(a.dir, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil security add: %s\n", e.what());
    return cli::kConfigRefused;
  }
  const security::Paths k{a.dir};
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& t : v) s += (s.empty() ? "" : ", ") + t;
    return s.empty() ? std::string("nothing") : s;
  };
  std::printf("hil security add: identity %s (role %s, valid %ld days) in %s\n  writes %s\n  reads  %s\n"
              "hand %s (key.pem stays 0600) with the CA certificates and governance to its machine; its file says\n"
              "  dds: {security: {keystore: %s, identity: %s}}\n",
              a.name.c_str(), a.role.c_str(), a.days, k.identity_dir(a.name).c_str(), list(o.grant.publish).c_str(),
              list(o.grant.subscribe).c_str(), k.identity_dir(a.name).c_str(), a.dir.c_str(), a.name.c_str());
  return cli::kDone;
}

int check(const std::string& dir, const std::string& name) {
  const auto problems = security::check_identity(dir, name);
  for (const auto& p : problems) std::fprintf(stderr, "hil security check: %s\n", p.str().c_str());
  if (!problems.empty()) return cli::kConfigRefused;
  std::printf("hil security check: identity %s in %s can join (%s)\n", name.c_str(), dir.c_str(),
              security::subject_string(security::Paths{dir}.cert(name)).c_str());
  return cli::kDone;
}

int list(const std::string& dir) {
  const auto names = security::identities(dir);
  std::printf("keystore %s: %zu identities\n", dir.c_str(), names.size());
  for (const auto& n : names) {
    const auto problems = security::check_identity(dir, n);
    std::printf("  %-20s %-45s %s\n", n.c_str(), security::subject_string(security::Paths{dir}.cert(n)).c_str(),
                problems.empty() ? "ok" : problems.front().str().c_str());
  }
  return cli::kDone;
}

}  // namespace

void add_security_command(cli::Program& hil) {
  static InitArgs ia;
  static AddArgs aa;
  static std::string check_dir, check_name, list_dir;
  static CLI::App *i = nullptr, *a = nullptr, *c = nullptr;
  auto& sec = hil.command("security", "the lab's DDS-Security keystore: init, add, check, list (docs/security.md)", [] {
    if (i->parsed()) return init(ia);
    if (a->parsed()) return add(aa);
    if (c->parsed()) return check(check_dir, check_name);
    return list(list_dir);
  });
  sec.require_subcommand(1);
  i = sec.add_subcommand("init", "create a lab keystore: identity CA, permissions CA, signed governance");
  i->add_option("DIR", ia.dir, "the keystore folder to create")->required();
  i->add_option("--protection", ia.protection, "payloads of the command topics: sign or encrypt")
      ->check(cli::one_of({"sign", "encrypt"}))
      ->capture_default_str();
  i->add_option("--organization", ia.organization, "O= of every certificate")->capture_default_str();
  i->add_option("--days", ia.days, "validity of the CAs, days")->check(cli::integer_in(1, 36500))->capture_default_str();
  a = sec.add_subcommand("add", "add an identity with the permissions of its role");
  a->add_option("DIR", aa.dir, "the keystore")->required()->check(CLI::ExistingDirectory);
  a->add_option("ROLE", aa.role, "plant | controller | gateway | operator | recorder | monitor")->required();
  a->add_option("NAME", aa.name, "the identity (a process name: controller, operator-anna)")->required();
  a->add_option("--days", aa.days, "validity of the certificate and the grant, days")
      ->check(cli::integer_in(1, 36500))
      ->capture_default_str();
  c = sec.add_subcommand("check", "say whether a process can join with an identity, or why not");
  c->add_option("DIR", check_dir, "the keystore")->required();
  c->add_option("NAME", check_name, "the identity")->required();
  auto* l = sec.add_subcommand("list", "the identities of a keystore and whether each is usable");
  l->add_option("DIR", list_dir, "the keystore")->required()->check(CLI::ExistingDirectory);
}

}  // namespace hil::tools
