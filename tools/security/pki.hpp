// The few PKI operations a keystore needs, on OpenSSL: ECDSA P-256 keys, a
// self-signed CA, identity certificates, a revocation list, S/MIME signing.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <openssl/evp.h>
#include <openssl/x509.h>

namespace chassis::security {

using Clock = std::chrono::system_clock;

struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct CertFree {
  void operator()(X509* c) const { X509_free(c); }
};
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Cert = std::unique_ptr<X509, CertFree>;

// A new ECDSA P-256 key.
Key generate_key();

// The subject of every certificate of a keystore: CN=<common_name>,O=<organization>.
struct Subject {
  std::string common_name;
  std::string organization;
};

struct Validity {
  Clock::time_point not_before;
  Clock::time_point not_after;
};

// A self-signed CA certificate for `key`.
Cert make_ca(const Key& key, const Subject& subject, const Validity& v);
// An identity certificate for `key`, signed by the CA. `serial` is its
// serial number (hex, as the keystore's index lists it).
Cert issue(const Key& key, const Subject& subject, const Validity& v, const Cert& ca, const Key& ca_key,
           std::string* serial);

struct Revoked {
  std::string serial;  // hex
  Clock::time_point when;
};
// A revocation list of the CA listing `revoked`, valid until the CA is.
std::string make_crl(const Cert& ca, const Key& ca_key, const std::vector<Revoked>& revoked);

// `document` signed by the CA as S/MIME (multipart/signed, text/plain
// content): what both vendors read as a signed governance or permissions
// document (the same as `openssl smime -sign -text`).
std::string sign_document(const std::string& document, const Cert& ca, const Key& ca_key);

std::string to_pem(const Key& key);
std::string to_pem(const Cert& cert);
Key read_key(const std::filesystem::path& file);
Cert read_cert(const std::filesystem::path& file);

std::string subject_text(const Cert& cert);  // RFC 2253: "CN=a@b,O=c"
std::string serial_hex(const Cert& cert);
Clock::time_point not_after(const Cert& cert);
Clock::time_point not_before(const Cert& cert);

// Writes `data` to `file` with `mode`, replacing it atomically (a temporary
// file in the same directory, renamed). Keys get 0600.
void write_file(const std::filesystem::path& file, const std::string& data, unsigned mode = 0644);
std::string read_text(const std::filesystem::path& file);

// "2027-12-18T10:00:00" (UTC): the date format of permissions documents.
std::string xml_date(Clock::time_point t);
// "2027-12-18 10:00 UTC": for people.
std::string human_date(Clock::time_point t);

}  // namespace chassis::security
