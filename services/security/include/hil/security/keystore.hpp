#pragma once
// The lab's DDS-Security keystore: an identity CA and a permissions CA, one folder per
// identity (key, certificate, signed permissions) and the signed governance, in the
// formats Fast DDS 2.9's builtin PKI-DH / Access-Permissions plugins read (OMG DDS-Security 1.1).
// check_identity() finds what would make participant creation fail, naming the file,
// before a participant is created (Fast DDS itself fails without a reason).

#include <stdexcept>
#include <string>
#include <vector>

namespace hil::security {

/// Governance protection kinds NONE / SIGN / ENCRYPT.
enum class Protection { kNone, kSign, kEncrypt };
/// "none" | "sign" | "encrypt".
const char* protection_name(Protection);

/// Paths inside a keystore directory DIR (one place; everything else uses these).
struct Paths {
  std::string dir;
  std::string identity_ca_cert() const;     // DIR/ca/identity_ca.cert.pem
  std::string identity_ca_key() const;      // DIR/ca/identity_ca.key.pem      (mode 0600)
  std::string permissions_ca_cert() const;  // DIR/ca/permissions_ca.cert.pem
  std::string permissions_ca_key() const;   // DIR/ca/permissions_ca.key.pem   (mode 0600)
  std::string governance_xml() const;       // DIR/governance.xml (the unsigned text, for reading)
  std::string governance_p7s() const;       // DIR/governance.p7s (S/MIME signed by the permissions CA)
  std::string identity_dir(const std::string& name) const;     // DIR/identities/NAME
  std::string cert(const std::string& name) const;             // DIR/identities/NAME/cert.pem
  std::string key(const std::string& name) const;              // DIR/identities/NAME/key.pem (0600)
  std::string permissions_xml(const std::string& name) const;  // .../permissions.xml
  std::string permissions_p7s(const std::string& name) const;  // .../permissions.p7s
};

/// One governance topic rule.
struct TopicRule {
  std::string topic;  // topic expression, e.g. "hil/actuator_command" or "*"
  bool read_access_control = true;
  bool write_access_control = true;
  Protection data = Protection::kNone;      // data_protection_kind
  Protection metadata = Protection::kNone;  // metadata_protection_kind
};

struct InitOptions {
  std::string organization = "hil lab";          // O= of every subject
  int domain_min = 0, domain_max = 232;          // domains the governance and grants cover
  Protection discovery = Protection::kEncrypt;   // discovery_protection_kind
  Protection liveliness = Protection::kEncrypt;  // liveliness_protection_kind
  Protection rtps = Protection::kNone;           // rtps_protection_kind
  std::vector<TopicRule> rules;                  // in order; the caller puts a "*" rule last
  long ca_days = 3650;                           // validity of both CAs
};

/// Creates DIR (and parents) with both CAs (self-signed, ECDSA P-256, CA:TRUE basic constraint,
/// subjects "CN=hil identity CA,O=<org>" and "CN=hil permissions CA,O=<org>"), governance.xml and
/// governance.p7s. Refuses (throws Error) when DIR already holds a keystore (ca/identity_ca.cert.pem
/// exists) or cannot be written; the message names the file.
void init(const std::string& dir, const InitOptions& o);

struct Grant {
  std::vector<std::string> publish;    // topic names this identity may write
  std::vector<std::string> subscribe;  // topic names this identity may read
};

struct AddOptions {
  std::string role;  // OU= of the subject ("controller")
  std::string name;  // CN= of the subject and the identity's folder name ("controller", "operator-anna"); [A-Za-z0-9_.-]+
  Grant grant;
  long not_before_offset_s = 0;  // validity start relative to now (tests use >0 for not-yet-valid)
  long days = 365;               // validity length from the start (a start in the past + short days: expired)
};

/// Creates DIR/identities/NAME: key.pem (0600, ECDSA P-256), cert.pem signed by the identity CA,
/// subject "CN=<name>,OU=<role>,O=<org of the identity CA>", permissions.xml and permissions.p7s
/// signed by the permissions CA. The permissions' <validity> equals the certificate's. Refuses an
/// existing NAME, a bad name, a keystore without CAs. Throws Error naming the file.
void add(const std::string& dir, const AddOptions& o);

/// A problem with an identity's files, found before any DDS participant is created.
struct Problem {
  std::string file;    // the file at fault (as built from DIR)
  std::string reason;  // one line, e.g. "expired on 2026-01-01 00:00:00 UTC", "missing",
                       // "readable by group or others (mode 0644); chmod 600 it"
  std::string str() const;  // "FILE: REASON"
};

/// Every problem of identity NAME in keystore DIR: each of the seven files exists and is readable;
/// both CA certs parse and are within validity; cert.pem parses, is within validity, and verifies
/// against the identity CA; key.pem is not accessible by group/others and matches cert.pem;
/// governance.p7s and permissions.p7s verify against the permissions CA (a store holding only that
/// CA); the permissions' subject_name equals subject_string(cert.pem), and the current time is
/// inside the permissions' <validity>. Empty when usable.
std::vector<Problem> check_identity(const std::string& dir, const std::string& name);

/// A certificate's subject, most specific first, comma separated, as DDS-Security permissions
/// write it: "CN=controller,OU=controller,O=hil lab" (RFC 2253 order, without RFC 2253's escaping
/// of spaces). Fast DDS 2.9 fails participant creation, without a reason, on OpenSSL's default
/// one-line order ("O=..,OU=..,CN=.."). Throws Error naming the file when it cannot be read.
std::string subject_string(const std::string& cert_file);

/// The identities in a keystore (names of DIR/identities/*), sorted; empty when there are none.
std::vector<std::string> identities(const std::string& dir);

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace hil::security
