#include "pki.hpp"

#include <fcntl.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "chassis/core/format.hpp"

namespace chassis::security {
namespace {

struct BioFree {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
using Bio = std::unique_ptr<BIO, BioFree>;

[[noreturn]] void openssl_fail(const std::string& what) {
  std::string detail;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    detail = buf;
  }
  throw std::runtime_error(what + (detail.empty() ? "" : " (" + detail + ")"));
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

Bio memory(const std::string& s) { return Bio(BIO_new_mem_buf(s.data(), static_cast<int>(s.size()))); }

void set_time(ASN1_TIME* t, Clock::time_point when) {
  if (ASN1_TIME_set(t, Clock::to_time_t(when)) == nullptr) openssl_fail("cannot set a certificate date");
}

Clock::time_point to_time_point(const ASN1_TIME* t) {
  std::tm tm{};
  if (t == nullptr || ASN1_TIME_to_tm(t, &tm) != 1) return {};
  return Clock::from_time_t(timegm(&tm));
}

void set_subject(X509_NAME* name, const Subject& s) {
  // CN first, as "CN=<identity>,O=<deployment>" reads.
  if (X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(s.organization.c_str()), -1, -1, 0) != 1 ||
      X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(s.common_name.c_str()), -1, -1, 0) != 1) {
    openssl_fail("cannot build the subject '" + s.common_name + "'");
  }
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr || X509_add_ext(cert, ext, -1) != 1) openssl_fail(std::string("cannot add extension ") + value);
  X509_EXTENSION_free(ext);
}

// A random positive 128-bit serial number.
void set_random_serial(X509* cert) {
  unsigned char bytes[16];
  if (RAND_bytes(bytes, sizeof bytes) != 1) openssl_fail("no random bytes for a serial number");
  bytes[0] &= 0x7f;
  bytes[0] |= 0x40;  // never a leading zero octet
  BIGNUM* bn = BN_bin2bn(bytes, sizeof bytes, nullptr);
  if (bn == nullptr || BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert)) == nullptr) {
    openssl_fail("cannot set a serial number");
  }
  BN_free(bn);
}

Cert new_cert(const Key& key, const Subject& subject, const Validity& v) {
  Cert cert(X509_new());
  if (!cert || X509_set_version(cert.get(), 2) != 1) openssl_fail("cannot create a certificate");
  set_random_serial(cert.get());
  set_time(X509_getm_notBefore(cert.get()), v.not_before);
  set_time(X509_getm_notAfter(cert.get()), v.not_after);
  set_subject(X509_get_subject_name(cert.get()), subject);
  if (X509_set_pubkey(cert.get(), key.get()) != 1) openssl_fail("cannot set the public key");
  return cert;
}

}  // namespace

Key generate_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) openssl_fail("cannot generate an ECDSA P-256 key");
  return k;
}

Cert make_ca(const Key& key, const Subject& subject, const Validity& v) {
  Cert cert = new_cert(key, subject, v);
  X509_set_issuer_name(cert.get(), X509_get_subject_name(cert.get()));
  add_extension(cert.get(), cert.get(), NID_basic_constraints, "critical,CA:TRUE");
  add_extension(cert.get(), cert.get(), NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  add_extension(cert.get(), cert.get(), NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), key.get(), EVP_sha256()) <= 0) openssl_fail("cannot sign the CA certificate");
  return cert;
}

Cert issue(const Key& key, const Subject& subject, const Validity& v, const Cert& ca, const Key& ca_key,
           std::string* serial) {
  Cert cert = new_cert(key, subject, v);
  X509_set_issuer_name(cert.get(), X509_get_subject_name(ca.get()));
  add_extension(cert.get(), ca.get(), NID_basic_constraints, "critical,CA:FALSE");
  add_extension(cert.get(), ca.get(), NID_key_usage, "critical,digitalSignature,keyAgreement");
  add_extension(cert.get(), ca.get(), NID_subject_key_identifier, "hash");
  add_extension(cert.get(), ca.get(), NID_authority_key_identifier, "keyid:always");
  if (X509_sign(cert.get(), ca_key.get(), EVP_sha256()) <= 0) {
    openssl_fail("cannot sign the certificate of '" + subject.common_name + "'");
  }
  if (serial != nullptr) *serial = serial_hex(cert);
  return cert;
}

std::string make_crl(const Cert& ca, const Key& ca_key, const std::vector<Revoked>& revoked) {
  std::unique_ptr<X509_CRL, decltype(&X509_CRL_free)> crl(X509_CRL_new(), &X509_CRL_free);
  if (!crl || X509_CRL_set_version(crl.get(), 1) != 1 ||
      X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca.get())) != 1) {
    openssl_fail("cannot create a revocation list");
  }
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> now(ASN1_TIME_new(), &ASN1_TIME_free);
  set_time(now.get(), Clock::now());
  X509_CRL_set1_lastUpdate(crl.get(), now.get());
  X509_CRL_set1_nextUpdate(crl.get(), X509_get0_notAfter(ca.get()));
  for (const auto& r : revoked) {
    X509_REVOKED* entry = X509_REVOKED_new();
    BIGNUM* bn = nullptr;
    if (BN_hex2bn(&bn, r.serial.c_str()) == 0) openssl_fail("bad serial number '" + r.serial + "'");
    ASN1_INTEGER* serial = BN_to_ASN1_INTEGER(bn, nullptr);
    BN_free(bn);
    std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> when(ASN1_TIME_new(), &ASN1_TIME_free);
    set_time(when.get(), r.when);
    X509_REVOKED_set_serialNumber(entry, serial);
    X509_REVOKED_set_revocationDate(entry, when.get());
    ASN1_INTEGER_free(serial);
    X509_CRL_add0_revoked(crl.get(), entry);
  }
  X509_CRL_sort(crl.get());
  if (X509_CRL_sign(crl.get(), ca_key.get(), EVP_sha256()) <= 0) openssl_fail("cannot sign the revocation list");
  Bio out(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509_CRL(out.get(), crl.get());
  return bio_text(out.get());
}

std::string sign_document(const std::string& document, const Cert& ca, const Key& ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio in = memory(document);
  std::unique_ptr<PKCS7, decltype(&PKCS7_free)> p7(PKCS7_sign(ca.get(), ca_key.get(), nullptr, in.get(), flags),
                                                    &PKCS7_free);
  if (!p7) openssl_fail("cannot sign a document");
  Bio again = memory(document);  // PKCS7_sign read the first one
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) != 1) openssl_fail("cannot write S/MIME");
  return bio_text(out.get());
}

std::string to_pem(const Key& key) {
  Bio out(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PrivateKey(out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    openssl_fail("cannot write a private key");
  }
  return bio_text(out.get());
}

std::string to_pem(const Cert& cert) {
  Bio out(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(out.get(), cert.get());
  return bio_text(out.get());
}

Key read_key(const std::filesystem::path& file) {
  const std::string pem = read_text(file);
  Bio in = memory(pem);
  Key k(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!k) openssl_fail(file.string() + ": not a PEM private key");
  return k;
}

Cert read_cert(const std::filesystem::path& file) {
  const std::string pem = read_text(file);
  Bio in = memory(pem);
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) openssl_fail(file.string() + ": not a PEM certificate");
  return c;
}

std::string subject_text(const Cert& cert) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert.get()), 0, XN_FLAG_RFC2253);
  return bio_text(out.get());
}

std::string serial_hex(const Cert& cert) {
  BIGNUM* bn = ASN1_INTEGER_to_BN(X509_get0_serialNumber(cert.get()), nullptr);
  char* hex = BN_bn2hex(bn);
  std::string out(hex);
  OPENSSL_free(hex);
  BN_free(bn);
  return out;
}

Clock::time_point not_after(const Cert& cert) { return to_time_point(X509_get0_notAfter(cert.get())); }
Clock::time_point not_before(const Cert& cert) { return to_time_point(X509_get0_notBefore(cert.get())); }

void write_file(const std::filesystem::path& file, const std::string& data, unsigned mode) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) throw std::runtime_error(tmp.string() + ": cannot create: " + std::strerror(errno));
  // The mode asked for whatever the umask, and before a byte is written.
  if (fchmod(fd, mode) != 0 || ::write(fd, data.data(), data.size()) != static_cast<ssize_t>(data.size()) ||
      fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error(tmp.string() + ": cannot write: " + std::strerror(e));
  }
  ::close(fd);
  std::filesystem::rename(tmp, file);
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string xml_date(Clock::time_point t) { return format_utc(Clock::to_time_t(t), "%Y-%m-%dT%H:%M:%S"); }

std::string human_date(Clock::time_point t) { return format_utc(Clock::to_time_t(t), "%Y-%m-%d %H:%M UTC"); }

}  // namespace chassis::security
