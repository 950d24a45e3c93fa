#include "crypto.hpp"

#include <fcntl.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hil::security::detail {

std::string ssl_errors() {
  std::string out;
  while (unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!out.empty()) out += "; ";
    out += buf;
  }
  return out;
}

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  const std::string ssl = ssl_errors();
  throw Error(file + ": " + what + (ssl.empty() ? "" : " (" + ssl + ")"));
}

std::string bio_text(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

Bio mem_bio(const std::string& s) {
  return Bio(BIO_new_mem_buf(s.data(), static_cast<int>(s.size())));
}

}  // namespace

std::string read_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) throw Error(path + ": missing");
    throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_new_file(const std::string& path, const std::string& content, unsigned mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST) throw Error(path + ": already exists; not overwritten");
    throw Error(path + ": cannot create (" + std::strerror(errno) + ")");
  }
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw Error(path + ": cannot write (" + std::strerror(err) + ")");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
}

Cert load_cert(const std::string& path) {
  const std::string pem = read_file(path);
  Bio bio = mem_bio(pem);
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(path, "not a PEM certificate");
  return cert;
}

Key load_key(const std::string& path) {
  const std::string pem = read_file(path);
  Bio bio = mem_bio(pem);
  Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  if (!key) fail(path, "not an unencrypted PEM private key");
  return key;
}

Key new_key() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) throw Error("cannot generate an ECDSA P-256 key (" + ssl_errors() + ")");
  return key;
}

std::string cert_pem(X509* cert) {
  Bio bio(BIO_new(BIO_s_mem()));
  if (!bio || PEM_write_bio_X509(bio.get(), cert) != 1)
    throw Error("cannot encode a certificate (" + ssl_errors() + ")");
  return bio_text(bio.get());
}

std::string key_pem(EVP_PKEY* key) {
  Bio bio(BIO_new(BIO_s_mem()));
  // PEM_write_bio_PrivateKey writes PKCS#8 ("BEGIN PRIVATE KEY"), which Fast DDS reads.
  if (!bio || PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1)
    throw Error("cannot encode a private key (" + ssl_errors() + ")");
  return bio_text(bio.get());
}

std::string name_string(const X509_NAME* name) {
  Bio bio(BIO_new(BIO_s_mem()));
  // RFC 2253 reverses the DER order (most specific first); without ESC_MSB UTF-8 stays readable.
  const unsigned long flags = XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB;
  if (!bio || X509_NAME_print_ex(bio.get(), name, 0, flags) < 0)
    throw Error("cannot print a certificate name (" + ssl_errors() + ")");
  return bio_text(bio.get());
}

std::string smime_sign(const std::string& content, X509* signer, EVP_PKEY* key) {
  constexpr int kFlags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio data = mem_bio(content);
  Pkcs7 p7(PKCS7_sign(signer, key, nullptr, data.get(), kFlags));
  if (!p7) throw Error("cannot sign (" + ssl_errors() + ")");
  // PKCS7_sign consumed `data`; the clear-text part is written from a fresh copy.
  Bio again = mem_bio(content);
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || SMIME_write_PKCS7(out.get(), p7.get(), again.get(), kFlags) != 1)
    throw Error("cannot write S/MIME (" + ssl_errors() + ")");
  return bio_text(out.get());
}

Verified smime_verify(const std::string& smime, X509* ca) {
  Verified v;
  ssl_errors();  // start from an empty queue so the reason is this verify's
  Bio in = mem_bio(smime);
  BIO* indata_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &indata_raw));
  Bio indata(indata_raw);
  if (!p7) {
    v.error = "not an S/MIME signed document (" + ssl_errors() + ")";
    return v;
  }
  if (!indata) {
    v.error = "not a clear-signed (multipart/signed) document";
    return v;
  }
  Store store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) {
    v.error = "cannot build a store (" + ssl_errors() + ")";
    return v;
  }
  // The CA's own validity is reported on the CA file; here only the signature counts.
  X509_STORE_set_flags(store.get(), X509_V_FLAG_NO_CHECK_TIME);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), indata.get(), out.get(), PKCS7_TEXT) != 1) {
    v.error = ssl_errors();
    return v;
  }
  v.ok = true;
  v.content = bio_text(out.get());
  return v;
}

namespace {

bool to_tm(const ASN1_TIME* t, std::tm& tm) { return t && ASN1_TIME_to_tm(t, &tm) == 1; }

std::string format(const std::tm& tm, const char* fmt) {
  char buf[64];
  const std::size_t n = std::strftime(buf, sizeof buf, fmt, &tm);
  return std::string(buf, n);
}

}  // namespace

std::string time_text(const ASN1_TIME* t) {
  std::tm tm{};
  if (!to_tm(t, tm)) return "(unreadable time)";
  return format(tm, "%Y-%m-%d %H:%M:%S UTC");
}

std::string time_xml(const ASN1_TIME* t) {
  std::tm tm{};
  if (!to_tm(t, tm)) throw Error("cannot read a certificate time (" + ssl_errors() + ")");
  return format(tm, "%Y-%m-%dT%H:%M:%S");
}

std::time_t time_of(const ASN1_TIME* t) {
  std::tm tm{};
  if (!to_tm(t, tm)) throw Error("cannot read a certificate time (" + ssl_errors() + ")");
  return ::timegm(&tm);
}

std::string time_text(std::time_t t) {
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  return format(tm, "%Y-%m-%d %H:%M:%S UTC");
}

bool valid_name(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  for (char ch : name) {
    const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
                    ch == '_' || ch == '.' || ch == '-';
    if (!ok) return false;
  }
  return true;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string xml_unescape(const std::string& s) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool replaced = false;
    if (s[i] == '&') {
      for (const auto& [entity, c] : kEntities) {
        if (s.compare(i, std::strlen(entity), entity) == 0) {
          out += c;
          i += std::strlen(entity);
          replaced = true;
          break;
        }
      }
    }
    if (!replaced) out += s[i++];
  }
  return out;
}

bool xml_element(const std::string& xml, const std::string& tag, std::string& out,
                 std::size_t from) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const std::size_t b = xml.find(open, from);
  if (b == std::string::npos) return false;
  const std::size_t e = xml.find(close, b + open.size());
  if (e == std::string::npos) return false;
  std::string text = xml.substr(b + open.size(), e - b - open.size());
  // Trim the whitespace a hand-edited document may carry around the value.
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto last = text.find_last_not_of(" \t\r\n");
  text = first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  out = xml_unescape(text);
  return true;
}

}  // namespace hil::security::detail
