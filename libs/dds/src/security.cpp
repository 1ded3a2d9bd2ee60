// DDS Security files checked with OpenSSL before a vendor sees them.
//
// Both vendors refuse bad files, but say little about why: Cyclone returns
// DDS_RETCODE_ERROR from dds_create_participant and writes the reason only
// to its trace (off by default), Fast DDS logs one line that names no file.
// The same checks here name the file and the problem.
#include "chassis/dds/security.hpp"

#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <vector>

#include "chassis/core/format.hpp"
#include "chassis/dds/dds.hpp"

namespace chassis::dds {
namespace {

using Clock = std::chrono::system_clock;

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using CrlPtr = std::unique_ptr<X509_CRL, Deleter<X509_CRL, X509_CRL_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw Error("DDS Security: " + file + ": " + what);
}

// The last OpenSSL error as text, and the queue cleared.
std::string openssl_error() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    out = buf;  // the last is the most specific
  }
  return out.empty() ? "no detail" : out;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot read: ") + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

BioPtr memory_bio(const std::string& data) {
  return BioPtr(BIO_new_mem_buf(data.data(), static_cast<int>(data.size())));
}

X509Ptr load_certificate(const std::string& path) {
  const std::string pem = read_file(path);
  auto bio = memory_bio(pem);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(path, "not a PEM certificate (" + openssl_error() + ")");
  return cert;
}

Clock::time_point to_time_point(const ASN1_TIME* t) {
  std::tm tm{};
  if (t == nullptr || ASN1_TIME_to_tm(t, &tm) != 1) return {};
  return Clock::from_time_t(timegm(&tm));
}

std::string format_utc(Clock::time_point t) {
  return chassis::format_utc(static_cast<std::int64_t>(Clock::to_time_t(t)), "%Y-%m-%d %H:%M:%S UTC");
}

void check_dates(const std::string& path, const char* what, Clock::time_point not_before, Clock::time_point not_after,
                 Clock::time_point now) {
  if (now < not_before) fail(path, std::string(what) + " is not valid before " + format_utc(not_before));
  if (now > not_after) fail(path, std::string(what) + " expired on " + format_utc(not_after));
}

void check_certificate_dates(const std::string& path, const X509* cert, Clock::time_point now) {
  check_dates(path, "the certificate", to_time_point(X509_get0_notBefore(cert)),
              to_time_point(X509_get0_notAfter(cert)), now);
}

std::string subject_text(const X509_NAME* name) {
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), name, 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string common_name(const X509_NAME* name) {
  const int i = X509_NAME_get_index_by_NID(name, NID_commonName, -1);
  if (i < 0) return {};
  const ASN1_STRING* s = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, i));
  return std::string(reinterpret_cast<const char*>(ASN1_STRING_get0_data(s)),
                     static_cast<std::size_t>(ASN1_STRING_length(s)));
}

// "CN=a, O=b" or "/O=b/CN=a" (both vendors accept either) as a set of
// "KEY=value" with the keys upper-case, for comparison regardless of order
// and spacing.
std::set<std::string> name_parts(std::string_view dn) {
  std::set<std::string> parts;
  std::string cur;
  auto flush = [&] {
    const auto b = cur.find_first_not_of(' ');
    const auto e = cur.find_last_not_of(' ');
    if (b != std::string::npos) {
      std::string p = cur.substr(b, e - b + 1);
      const auto eq = p.find('=');
      if (eq != std::string::npos) {
        for (std::size_t i = 0; i < eq; ++i) p[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(p[i])));
        // "key = value": no blanks around '='.
        std::string key = p.substr(0, eq), value = p.substr(eq + 1);
        while (!key.empty() && key.back() == ' ') key.pop_back();
        value.erase(0, value.find_first_not_of(' '));
        parts.insert(key + "=" + value);
      }
    }
    cur.clear();
  };
  for (std::size_t i = 0; i < dn.size(); ++i) {
    const char c = dn[i];
    if (c == '\\' && i + 1 < dn.size()) {
      cur += dn[++i];
    } else if (c == ',' || c == '/') {
      flush();
    } else {
      cur += c;
    }
  }
  flush();
  return parts;
}

// The text between <tag> and </tag>, first occurrence; nullopt if absent.
std::optional<std::string> element(const std::string& xml, const std::string& tag) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const auto b = xml.find(open);
  if (b == std::string::npos) return std::nullopt;
  const auto e = xml.find(close, b + open.size());
  if (e == std::string::npos) return std::nullopt;
  std::string v = xml.substr(b + open.size(), e - b - open.size());
  const auto first = v.find_first_not_of(" \t\r\n");
  const auto last = v.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? std::string() : v.substr(first, last - first + 1);
}

// An XML Schema dateTime as the permissions documents carry it
// (2030-01-01T00:00:00, optionally with Z or an offset; no offset = UTC).
std::optional<Clock::time_point> parse_date_time(const std::string& s) {
  std::tm tm{};
  int consumed = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec, &consumed) != 6) {
    return std::nullopt;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  std::time_t t = timegm(&tm);
  std::string rest = s.substr(static_cast<std::size_t>(consumed));
  if (!rest.empty() && rest[0] == '.') rest.erase(0, rest.find_first_not_of("0123456789", 1));
  if (!rest.empty() && rest != "Z") {
    int hh = 0, mm = 0;
    if ((rest[0] != '+' && rest[0] != '-') || std::sscanf(rest.c_str() + 1, "%2d:%2d", &hh, &mm) != 2) {
      return std::nullopt;
    }
    const int offset = (hh * 3600 + mm * 60) * (rest[0] == '+' ? 1 : -1);
    t -= offset;
  }
  return Clock::from_time_t(t);
}

// An S/MIME signed document: its content when the signature verifies
// against `ca`. `what` names the document in messages.
std::string verified_content(const std::string& path, const char* what, X509* ca, Clock::time_point now) {
  const std::string smime = read_file(path);
  // Parsed again for each verification: the content is read once.
  auto verify = [&](int flags) -> std::optional<std::string> {
    auto in = memory_bio(smime);
    BIO* content_raw = nullptr;
    Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content_raw));
    BioPtr content(content_raw);
    if (!p7) fail(path, std::string("not an S/MIME signed ") + what + " (" + openssl_error() + ")");
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca);
    X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store.get()), Clock::to_time_t(now));
    BioPtr out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), flags | PKCS7_TEXT) != 1) {
      return std::nullopt;
    }
    char* d = nullptr;
    const long n = BIO_get_mem_data(out.get(), &d);
    return std::string(d, static_cast<std::size_t>(n));
  };
  if (auto text = verify(0)) return *text;
  const std::string detail = openssl_error();
  // Tell "changed after signing" from "signed by someone else".
  const bool intact = verify(PKCS7_NOVERIFY).has_value();
  ERR_clear_error();
  if (!intact) {
    fail(path, std::string("the ") + what + " was changed after it was signed (its signature does not match: " +
                   detail + ")");
  }
  fail(path, std::string("the ") + what + "'s signature does not verify against the permissions CA (" + detail +
                 "): signed by another CA, or by an expired one");
}

}  // namespace

SecurityFiles SecurityFiles::in_directory(const std::string& dir) {
  SecurityFiles f;
  f.identity_ca = dir + "/ca.pem";
  f.certificate = dir + "/cert.pem";
  f.private_key = dir + "/key.pem";
  f.permissions_ca = dir + "/ca.pem";
  f.governance = dir + "/governance.p7s";
  f.permissions = dir + "/permissions.p7s";
  f.crl = dir + "/crl.pem";
  f.peers = dir + "/peers.pem";
  return f;
}

IdentityInfo check_security_files(const SecurityFiles& files, Clock::time_point now) {
  ERR_clear_error();
  IdentityInfo info;

  X509Ptr ca = load_certificate(files.identity_ca);
  check_certificate_dates(files.identity_ca, ca.get(), now);

  CrlPtr crl;
  if (!files.crl.empty()) {
    const std::string pem = read_file(files.crl);
    auto bio = memory_bio(pem);
    crl.reset(PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr));
    if (!crl) fail(files.crl, "not a PEM revocation list (" + openssl_error() + ")");
    if (X509_CRL_verify(crl.get(), X509_get0_pubkey(ca.get())) != 1) {
      ERR_clear_error();
      fail(files.crl, "the revocation list is not signed by the identity CA " + files.identity_ca);
    }
    const ASN1_TIME* next = X509_CRL_get0_nextUpdate(crl.get());
    if (next != nullptr && now > to_time_point(next)) {
      fail(files.crl, "the revocation list expired on " + format_utc(to_time_point(next)) +
                          " (chassis-security revoke writes a new one)");
    }
  }

  X509Ptr cert = load_certificate(files.certificate);
  check_certificate_dates(files.certificate, cert.get(), now);
  info.not_after = to_time_point(X509_get0_notAfter(cert.get()));
  info.subject = subject_text(X509_get_subject_name(cert.get()));
  info.name = common_name(X509_get_subject_name(cert.get()));
  {
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    if (crl) {
      X509_STORE_add_crl(store.get(), crl.get());
      X509_STORE_set_flags(store.get(), X509_V_FLAG_CRL_CHECK);
    }
    X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store.get()), Clock::to_time_t(now));
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1) {
      const int err = X509_STORE_CTX_get_error(ctx.get());
      ERR_clear_error();
      if (err == X509_V_ERR_CERT_REVOKED) fail(files.certificate, "the certificate was revoked (" + files.crl + ")");
      fail(files.certificate, std::string("the certificate does not verify against the identity CA ") +
                                  files.identity_ca + ": " + X509_verify_cert_error_string(err));
    }
  }

  {
    struct stat st {};
    if (stat(files.private_key.c_str(), &st) != 0) {
      fail(files.private_key, std::string("cannot read: ") + std::strerror(errno));
    }
    if ((st.st_mode & 077) != 0) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
      fail(files.private_key, std::string("the private key may be read by others (mode ") + mode +
                                  "); it must be readable by its owner only: chmod 600");
    }
    const std::string pem = read_file(files.private_key);
    auto bio = memory_bio(pem);
    KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, const_cast<char*>("")));
    if (!key) fail(files.private_key, "not an unencrypted PEM private key (" + openssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      fail(files.private_key, "not the private key of " + files.certificate);
    }
  }

  X509Ptr perm_ca = files.permissions_ca == files.identity_ca ? X509Ptr(X509_dup(ca.get()))
                                                              : load_certificate(files.permissions_ca);
  check_certificate_dates(files.permissions_ca, perm_ca.get(), now);

  (void)verified_content(files.governance, "governance document", perm_ca.get(), now);

  const std::string permissions = verified_content(files.permissions, "permissions document", perm_ca.get(), now);
  const auto subject = element(permissions, "subject_name");
  if (!subject) fail(files.permissions, "the permissions document has no <subject_name>");
  if (name_parts(*subject) != name_parts(info.subject)) {
    fail(files.permissions, "the permissions are for '" + *subject + "', not for this certificate's subject '" +
                                info.subject + "' (" + files.certificate + ")");
  }
  const auto nb = element(permissions, "not_before");
  const auto na = element(permissions, "not_after");
  if (!nb || !na) fail(files.permissions, "the permissions document has no <validity> with not_before and not_after");
  const auto nb_t = parse_date_time(*nb);
  const auto na_t = parse_date_time(*na);
  if (!nb_t || !na_t) fail(files.permissions, "unreadable <validity> dates '" + *nb + "', '" + *na + "'");
  check_dates(files.permissions, "the permissions", *nb_t, *na_t, now);
  info.permissions_not_after = *na_t;

  if (!files.peers.empty()) {
    // Only a name table (which CN a GUID prefix belongs to): whether a peer
    // may join at all, its dates and revocation, the vendor checks in the
    // handshake. Its own certificate is among them.
    const std::string pem = read_file(files.peers);
    auto bio = memory_bio(pem);
    while (X509Ptr peer{PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr)}) {
      const std::string cn = common_name(X509_get_subject_name(peer.get()));
      if (X509_verify(peer.get(), X509_get0_pubkey(ca.get())) != 1) {
        ERR_clear_error();
        fail(files.peers, "the certificate of '" + cn + "' is not signed by the identity CA " + files.identity_ca);
      }
      unsigned char* der = nullptr;
      const int len = i2d_X509_NAME(X509_get_subject_name(peer.get()), &der);
      if (len <= 0) fail(files.peers, "cannot encode the subject of '" + cn + "'");
      info.peers[guid_prefix_of_subject({reinterpret_cast<const char*>(der), static_cast<std::size_t>(len)})] = cn;
      OPENSSL_free(der);
    }
    ERR_clear_error();  // the end of the file reads as an error
    if (info.peers.empty()) fail(files.peers, "no PEM certificates");
  }
  return info;
}

GuidPrefixBits guid_prefix_of_subject(std::string_view subject_der) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(subject_der.data(), subject_der.size(), md, &n, EVP_sha256(), nullptr);
  GuidPrefixBits out{};
  out[0] = static_cast<std::uint8_t>(0x80 | (md[0] >> 1));
  for (std::size_t i = 1; i < out.size(); ++i) {
    out[i] = static_cast<std::uint8_t>((md[i - 1] << 7) | (md[i] >> 1));
  }
  return out;
}

}  // namespace chassis::dds
