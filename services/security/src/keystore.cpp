// The keystore's files: both CAs and the governance (init), one identity (add), and the
// read-only queries (subject_string, identities).
#include <openssl/bn.h>
#include <openssl/rand.h>
#include <openssl/x509v3.h>

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "crypto.hpp"

namespace fs = std::filesystem;

namespace hil::security {

using namespace detail;

const char* protection_name(Protection p) {
  switch (p) {
    case Protection::kNone: return "none";
    case Protection::kSign: return "sign";
    case Protection::kEncrypt: return "encrypt";
  }
  return "none";
}

std::string Paths::identity_ca_cert() const { return dir + "/ca/identity_ca.cert.pem"; }
std::string Paths::identity_ca_key() const { return dir + "/ca/identity_ca.key.pem"; }
std::string Paths::permissions_ca_cert() const { return dir + "/ca/permissions_ca.cert.pem"; }
std::string Paths::permissions_ca_key() const { return dir + "/ca/permissions_ca.key.pem"; }
std::string Paths::governance_xml() const { return dir + "/governance.xml"; }
std::string Paths::governance_p7s() const { return dir + "/governance.p7s"; }
std::string Paths::identity_dir(const std::string& name) const { return dir + "/identities/" + name; }
std::string Paths::cert(const std::string& name) const { return identity_dir(name) + "/cert.pem"; }
std::string Paths::key(const std::string& name) const { return identity_dir(name) + "/key.pem"; }
std::string Paths::permissions_xml(const std::string& name) const {
  return identity_dir(name) + "/permissions.xml";
}
std::string Paths::permissions_p7s(const std::string& name) const {
  return identity_dir(name) + "/permissions.p7s";
}

std::string Problem::str() const { return file + ": " + reason; }

namespace {

constexpr unsigned kPublicMode = 0644;
constexpr unsigned kKeyMode = 0600;

void make_dirs(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create (" + ec.message() + ")");
}

void add_entry(X509_NAME* name, const char* field, const std::string& value) {
  if (value.empty()) return;  // an empty attribute is not valid DER; leave it out
  if (X509_NAME_add_entry_by_txt(name, field, MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(value.c_str()),
                                 static_cast<int>(value.size()), -1, 0) != 1)
    throw Error(std::string("cannot set ") + field + "=" + value + " (" + ssl_errors() + ")");
}

void add_ext(X509* cert, X509V3_CTX* ctx, int nid, const char* value) {
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, ctx, nid, value);
  if (!ext || X509_add_ext(cert, ext, -1) != 1) {
    X509_EXTENSION_free(ext);
    throw Error(std::string("cannot add extension ") + value + " (" + ssl_errors() + ")");
  }
  X509_EXTENSION_free(ext);
}

struct CertSpec {
  std::string cn, ou, o;
  long not_before_offset_s = 0;
  long days = 365;
  bool ca = false;
};

/// A v3 certificate for `key`, signed (SHA-256) by issuer/issuer_key, or self-signed when
/// issuer is null. Subject entries in DER order O, OU, CN, so RFC 2253 prints CN first.
Cert make_cert(const CertSpec& spec, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key) {
  Cert cert(X509_new());
  if (!cert || X509_set_version(cert.get(), 2) != 1) throw Error("cannot make a certificate");

  unsigned char serial[8];
  if (RAND_bytes(serial, sizeof serial) != 1) throw Error("no random serial (" + ssl_errors() + ")");
  serial[0] &= 0x7f;  // positive, as RFC 5280 asks
  serial[0] |= 0x01;  // and non-zero
  std::unique_ptr<BIGNUM, Deleter<BN_free>> bn(BN_bin2bn(serial, sizeof serial, nullptr));
  if (!bn || !BN_to_ASN1_INTEGER(bn.get(), X509_get_serialNumber(cert.get())))
    throw Error("cannot set a serial (" + ssl_errors() + ")");

  // One `now` for both ends, so the permissions' validity can repeat them exactly.
  std::time_t now = std::time(nullptr);  // non-const: X509_time_adj_ex takes time_t*
  if (!X509_time_adj_ex(X509_getm_notBefore(cert.get()), 0, spec.not_before_offset_s, &now) ||
      !X509_time_adj_ex(X509_getm_notAfter(cert.get()), static_cast<int>(spec.days),
                        spec.not_before_offset_s, &now))
    throw Error("cannot set the validity (" + ssl_errors() + ")");

  X509_NAME* subject = X509_get_subject_name(cert.get());
  add_entry(subject, "O", spec.o);
  add_entry(subject, "OU", spec.ou);
  add_entry(subject, "CN", spec.cn);
  X509_set_issuer_name(cert.get(), issuer ? X509_get_subject_name(issuer) : subject);
  if (X509_set_pubkey(cert.get(), key) != 1) throw Error("cannot set the public key");

  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer ? issuer : cert.get(), cert.get(), nullptr, nullptr, 0);
  if (spec.ca) {
    add_ext(cert.get(), &ctx, NID_basic_constraints, "critical,CA:TRUE");
    // digitalSignature too: the permissions CA signs the S/MIME documents itself.
    add_ext(cert.get(), &ctx, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
    add_ext(cert.get(), &ctx, NID_subject_key_identifier, "hash");
  } else {
    add_ext(cert.get(), &ctx, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(cert.get(), &ctx, NID_key_usage, "critical,digitalSignature,keyAgreement");
    add_ext(cert.get(), &ctx, NID_subject_key_identifier, "hash");
    // Tells a certificate of another keystore's CA (same CA name) from ours before the signature.
    add_ext(cert.get(), &ctx, NID_authority_key_identifier, "keyid:always");
  }

  if (X509_sign(cert.get(), issuer_key ? issuer_key : key, EVP_sha256()) <= 0)
    throw Error("cannot sign a certificate (" + ssl_errors() + ")");
  return cert;
}

void make_ca(const std::string& cert_path, const std::string& key_path, const std::string& cn,
             const InitOptions& o) {
  CertSpec spec;
  spec.cn = cn;
  spec.o = o.organization;
  spec.days = o.ca_days;
  spec.ca = true;
  Key key;
  Cert cert;
  try {
    key = new_key();
    cert = make_cert(spec, key.get(), nullptr, nullptr);
  } catch (const Error& e) {
    throw Error(cert_path + ": " + e.what());
  }
  write_new_file(key_path, key_pem(key.get()), kKeyMode);
  write_new_file(cert_path, cert_pem(cert.get()), kPublicMode);
}


std::string organization_of(X509* cert, const std::string& file) {
  X509_NAME* name = X509_get_subject_name(cert);
  const int i = X509_NAME_get_index_by_NID(name, NID_organizationName, -1);
  if (i < 0) return "";
  unsigned char* utf8 = nullptr;
  const int n = ASN1_STRING_to_UTF8(&utf8, X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, i)));
  if (n < 0) throw Error(file + ": unreadable O= in the subject (" + ssl_errors() + ")");
  std::string out(reinterpret_cast<char*>(utf8), static_cast<std::size_t>(n));
  OPENSSL_free(utf8);
  return out;
}

void governance_domains(const Paths& p, int& min, int& max) {
  const std::string xml = read_file(p.governance_xml());
  std::string a, b;
  if (!xml_element(xml, "min", a) || !xml_element(xml, "max", b))
    throw Error(p.governance_xml() + ": no <domains><id_range><min>/<max>");
  try {
    min = std::stoi(a);
    max = std::stoi(b);
  } catch (const std::exception&) {
    throw Error(p.governance_xml() + ": domain range '" + a + "'..'" + b + "' is not numbers");
  }
}

}  // namespace

void init(const std::string& dir, const InitOptions& o) {
  const Paths p{dir};
  std::error_code ec;
  if (fs::exists(p.identity_ca_cert(), ec))
    throw Error(p.identity_ca_cert() + ": already exists; " + dir + " holds a keystore");
  if (o.domain_min < 0 || o.domain_max < o.domain_min)
    throw Error(p.governance_xml() + ": bad domain range " + std::to_string(o.domain_min) + ".." +
                std::to_string(o.domain_max));
  make_dirs(dir + "/ca");

  make_ca(p.identity_ca_cert(), p.identity_ca_key(), "hil identity CA", o);
  make_ca(p.permissions_ca_cert(), p.permissions_ca_key(), "hil permissions CA", o);

  Cert ca = load_cert(p.permissions_ca_cert());
  Key ca_key = load_key(p.permissions_ca_key());
  const std::string xml = detail::governance_xml(o);
  write_new_file(p.governance_xml(), xml, kPublicMode);
  try {
    write_new_file(p.governance_p7s(), smime_sign(xml, ca.get(), ca_key.get()), kPublicMode);
  } catch (const Error& e) {
    throw Error(p.governance_p7s() + ": " + e.what());
  }
}

void add(const std::string& dir, const AddOptions& o) {
  const Paths p{dir};
  if (!valid_name(o.name))
    throw Error(p.identity_dir(o.name) + ": bad identity name '" + o.name +
                "' (use letters, digits, '_', '.', '-')");
  if (o.days <= 0) throw Error(p.cert(o.name) + ": validity of " + std::to_string(o.days) + " days");
  std::error_code ec;
  if (fs::exists(p.identity_dir(o.name), ec))
    throw Error(p.identity_dir(o.name) + ": identity '" + o.name + "' already exists");

  // Every CA file first, so a keystore without CAs leaves no half-made identity behind.
  Cert id_ca = load_cert(p.identity_ca_cert());
  Key id_ca_key = load_key(p.identity_ca_key());
  Cert perm_ca = load_cert(p.permissions_ca_cert());
  Key perm_ca_key = load_key(p.permissions_ca_key());
  int domain_min = 0, domain_max = 0;
  governance_domains(p, domain_min, domain_max);

  CertSpec spec;
  spec.cn = o.name;
  spec.ou = o.role;
  spec.o = organization_of(id_ca.get(), p.identity_ca_cert());
  spec.not_before_offset_s = o.not_before_offset_s;
  spec.days = o.days;
  Key key;
  Cert cert;
  try {
    key = new_key();
    cert = make_cert(spec, key.get(), id_ca.get(), id_ca_key.get());
  } catch (const Error& e) {
    throw Error(p.cert(o.name) + ": " + e.what());
  }

  const std::string subject = name_string(X509_get_subject_name(cert.get()));
  const std::string xml = detail::permissions_xml(
      o.name, subject, time_xml(X509_get0_notBefore(cert.get())),
      time_xml(X509_get0_notAfter(cert.get())), domain_min, domain_max, o.grant);
  std::string signed_xml;
  try {
    signed_xml = smime_sign(xml, perm_ca.get(), perm_ca_key.get());
  } catch (const Error& e) {
    throw Error(p.permissions_p7s(o.name) + ": " + e.what());
  }

  make_dirs(p.identity_dir(o.name));
  write_new_file(p.key(o.name), key_pem(key.get()), kKeyMode);
  write_new_file(p.cert(o.name), cert_pem(cert.get()), kPublicMode);
  write_new_file(p.permissions_xml(o.name), xml, kPublicMode);
  write_new_file(p.permissions_p7s(o.name), signed_xml, kPublicMode);
}

std::string subject_string(const std::string& cert_file) {
  Cert cert = load_cert(cert_file);
  return name_string(X509_get_subject_name(cert.get()));
}

std::vector<std::string> identities(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  const fs::path root = fs::path(dir) / "identities";
  if (!fs::is_directory(root, ec)) return names;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_directory(ec)) names.push_back(it->path().filename().string());
  }
  if (ec) throw Error(root.string() + ": cannot list (" + ec.message() + ")");
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace hil::security
