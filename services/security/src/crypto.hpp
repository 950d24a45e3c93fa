#pragma once
// libcrypto helpers shared by the keystore's parts (not installed): owning pointers,
// PEM files in and out, S/MIME sign and verify, times. Every failure throws Error naming the file.

#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include <ctime>
#include <memory>
#include <string>

#include "hil/security/keystore.hpp"

namespace hil::security::detail {

template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;

/// The queued OpenSSL errors as one line ("" when none), and clears the queue.
std::string ssl_errors();

/// The whole file; throws Error "FILE: missing" / "FILE: cannot read (...)".
std::string read_file(const std::string& path);
/// Writes a new file (O_CREAT|O_EXCL with `mode`, so nothing existing is overwritten and a key
/// is never readable by others, not even briefly); throws Error naming the file.
void write_new_file(const std::string& path, const std::string& content, unsigned mode);

Cert load_cert(const std::string& path);
Key load_key(const std::string& path);
/// A fresh ECDSA P-256 key.
Key new_key();
std::string cert_pem(X509* cert);
/// Unencrypted PKCS#8 PEM.
std::string key_pem(EVP_PKEY* key);

/// RFC 2253 order (most specific first), UTF-8 kept as is.
std::string name_string(const X509_NAME* name);

/// `content` clear-signed (multipart/signed, text/plain part) by `signer`, as `openssl smime -sign -text`.
std::string smime_sign(const std::string& content, X509* signer, EVP_PKEY* key);
/// Result of verifying a clear-signed document against one CA.
struct Verified {
  bool ok = false;
  std::string content;  // the signed text (the MIME text header removed) when ok
  std::string error;    // why not, when !ok
};
Verified smime_verify(const std::string& smime, X509* ca);

/// "YYYY-MM-DD HH:MM:SS UTC".
std::string time_text(const ASN1_TIME* t);
/// "YYYY-MM-DDTHH:MM:SS" (DDS-Security permissions <validity>), UTC.
std::string time_xml(const ASN1_TIME* t);
/// The same instant as time_t; throws Error when `t` cannot be read.
std::time_t time_of(const ASN1_TIME* t);
/// "YYYY-MM-DD HH:MM:SS UTC" of a time_t.
std::string time_text(std::time_t t);

/// XML text with & < > " ' escaped, and back.
std::string xml_escape(const std::string& s);
std::string xml_unescape(const std::string& s);
/// The text of the first <tag>...</tag> at or after `from` (unescaped); false when there is none.
bool xml_element(const std::string& xml, const std::string& tag, std::string& out,
                 std::size_t from = 0);

/// An identity name: [A-Za-z0-9_.-]+, not "." or ".." (it is a folder name).
bool valid_name(const std::string& name);

/// The governance and permissions documents (documents.cpp).
std::string governance_xml(const InitOptions& o);
std::string permissions_xml(const std::string& grant_name, const std::string& subject,
                            const std::string& not_before, const std::string& not_after,
                            int domain_min, int domain_max, const Grant& grant);

}  // namespace hil::security::detail
