// check_identity: what would make Fast DDS refuse (or silently fail) a participant with these
// files, found beforehand and named file by file.
#include <openssl/pem.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <optional>
#include <sstream>

#include "crypto.hpp"

namespace hil::security {

using namespace detail;

namespace {

class Checker {
 public:
  explicit Checker(std::vector<Problem>& out) : out_(out) {}

  void problem(const std::string& file, const std::string& reason) { out_.push_back({file, reason}); }

  /// The file's text, or nullopt after recording why it cannot be had.
  std::optional<std::string> read(const std::string& file) {
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) {
      problem(file, errno == ENOENT ? std::string("missing")
                                    : "cannot be read (" + std::string(std::strerror(errno)) + ")");
      return std::nullopt;
    }
    if (!S_ISREG(st.st_mode)) {
      problem(file, "not a regular file");
      return std::nullopt;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      problem(file, "cannot be read (" + std::string(std::strerror(errno)) + ")");
      return std::nullopt;
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  Cert cert(const std::string& file, const std::optional<std::string>& text) {
    if (!text) return nullptr;
    Bio bio(BIO_new_mem_buf(text->data(), static_cast<int>(text->size())));
    Cert c(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
    if (!c) {
      ssl_errors();
      problem(file, "not a PEM certificate");
      return nullptr;
    }
    if (X509_cmp_current_time(X509_get0_notAfter(c.get())) < 0)
      problem(file, "expired on " + time_text(X509_get0_notAfter(c.get())));
    else if (X509_cmp_current_time(X509_get0_notBefore(c.get())) > 0)
      problem(file, "not valid before " + time_text(X509_get0_notBefore(c.get())));
    return c;
  }

  Key key(const std::string& file, const std::optional<std::string>& text) {
    if (!text) return nullptr;
    struct stat st {};
    if (::stat(file.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
      char mode[16];
      std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
      problem(file, std::string((st.st_mode & 044) ? "readable" : "accessible") +
                        " by group or others (mode " + mode + "); chmod 600 it");
    }
    Bio bio(BIO_new_mem_buf(text->data(), static_cast<int>(text->size())));
    Key k(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!k) {
      ssl_errors();
      problem(file, "not an unencrypted PEM private key");
    }
    return k;
  }

  /// The signed text of a clear-signed document when it verifies against `ca`.
  std::optional<std::string> signed_text(const std::string& file,
                                         const std::optional<std::string>& text, X509* ca) {
    if (!text || !ca) return std::nullopt;
    Verified v = smime_verify(*text, ca);
    if (v.ok) return v.content;
    if (v.error.rfind("not ", 0) == 0)
      problem(file, v.error);
    else
      problem(file,
              "signature does not verify against the permissions CA (tampered, or signed by "
              "another CA)");
    return std::nullopt;
  }

 private:
  std::vector<Problem>& out_;
};

bool signed_by_ca_error(int err) {
  switch (err) {
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT:
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY:
    case X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE:
    case X509_V_ERR_CERT_SIGNATURE_FAILURE:
    case X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT:
    case X509_V_ERR_SELF_SIGNED_CERT_IN_CHAIN:
      return true;
    default:
      return false;
  }
}

/// Why `cert` does not chain to `ca`, or "" when it does. Time is left out: it is reported
/// on its own, with the date.
std::string chain_problem(X509* cert, X509* ca) {
  Store store(X509_STORE_new());
  std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX_free>> ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1)
    return "cannot be checked (" + ssl_errors() + ")";
  X509_STORE_CTX_set_flags(ctx.get(), X509_V_FLAG_NO_CHECK_TIME);
  if (X509_verify_cert(ctx.get()) == 1) return "";
  const int err = X509_STORE_CTX_get_error(ctx.get());
  ssl_errors();
  const std::string issuer = name_string(X509_get_issuer_name(cert));
  const std::string why = X509_verify_cert_error_string(err);
  if (!signed_by_ca_error(err)) return "does not verify against this keystore's identity CA (" + why + ")";
  std::string same;
  if (issuer == name_string(X509_get_subject_name(ca))) same = ", the same name but another CA's key";
  return "not signed by this keystore's identity CA (issuer: " + issuer + same + "; " + why + ")";
}

/// "YYYY-MM-DDTHH:MM:SS" with an optional "Z" or "+HH:MM"/"-HH:MM", as an instant.
std::optional<std::time_t> parse_xml_time(const std::string& s) {
  std::tm tm{};
  int used = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &used) != 6)
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  std::time_t t = ::timegm(&tm);
  const std::string rest = s.substr(static_cast<std::size_t>(used));
  if (rest.empty() || rest == "Z") return t;
  int hh = 0, mm = 0;
  char sign = 0;
  if (std::sscanf(rest.c_str(), "%c%2d:%2d", &sign, &hh, &mm) == 3 && (sign == '+' || sign == '-') &&
      rest.size() == 6)
    return t - (sign == '+' ? 1 : -1) * (hh * 3600 + mm * 60);
  return std::nullopt;
}

void check_permissions(Checker& c, const std::string& file, const std::string& xml, X509* cert) {
  std::string subject;
  if (!xml_element(xml, "subject_name", subject)) {
    c.problem(file, "no <subject_name> in the signed permissions");
  } else if (cert) {
    const std::string actual = name_string(X509_get_subject_name(cert));
    if (subject != actual)
      c.problem(file, "permissions are for '" + subject + "' but the certificate is '" + actual + "'");
  }
  std::string nb, na;
  if (!xml_element(xml, "not_before", nb) || !xml_element(xml, "not_after", na)) {
    c.problem(file, "no <validity><not_before>/<not_after> in the signed permissions");
    return;
  }
  const auto from = parse_xml_time(nb), to = parse_xml_time(na);
  if (!from || !to) {
    c.problem(file, "unreadable <validity> '" + nb + "'..'" + na + "' (want YYYY-MM-DDTHH:MM:SS)");
    return;
  }
  const std::time_t now = std::time(nullptr);
  if (now > *to)
    c.problem(file, "permissions expired on " + time_text(*to));
  else if (now < *from)
    c.problem(file, "permissions not valid before " + time_text(*from));
}


}  // namespace

std::vector<Problem> check_identity(const std::string& dir, const std::string& name) {
  std::vector<Problem> out;
  Checker c(out);
  const Paths p{dir};
  if (!valid_name(name)) {
    c.problem(p.identity_dir(name), "bad identity name '" + name + "'");
    return out;
  }
  // Read everything first: a missing file is reported even when an earlier one is bad.
  const auto id_ca_text = c.read(p.identity_ca_cert());
  const auto perm_ca_text = c.read(p.permissions_ca_cert());
  const auto gov_text = c.read(p.governance_p7s());
  const auto cert_text = c.read(p.cert(name));
  const auto key_text = c.read(p.key(name));
  const auto perm_text = c.read(p.permissions_p7s(name));

  Cert id_ca = c.cert(p.identity_ca_cert(), id_ca_text);
  Cert perm_ca = c.cert(p.permissions_ca_cert(), perm_ca_text);
  Cert cert = c.cert(p.cert(name), cert_text);
  if (cert && id_ca) {
    const std::string why = chain_problem(cert.get(), id_ca.get());
    if (!why.empty()) c.problem(p.cert(name), why);
  }
  Key key = c.key(p.key(name), key_text);
  if (key && cert && X509_check_private_key(cert.get(), key.get()) != 1) {
    ssl_errors();
    c.problem(p.key(name), "private key does not match cert.pem");
  }
  c.signed_text(p.governance_p7s(), gov_text, perm_ca.get());
  if (const auto xml = c.signed_text(p.permissions_p7s(name), perm_text, perm_ca.get()))
    check_permissions(c, p.permissions_p7s(name), *xml, cert.get());
  return out;
}

}  // namespace hil::security
