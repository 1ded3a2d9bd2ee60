// DDS Security for a participant: the files of one identity, checked before
// either vendor sees them, and the identity behind a participant GUID.
//
// Both vendors run the OMG DDS Security 1.1 builtin plugins (PKI-DH
// authentication, Access-Permissions, AES-GCM-GMAC): Cyclone's from Debian's
// libddsc0debian, Fast DDS's built into its library. chassis-security
// (tools/security) writes the files; docs/security.md says what each protects.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace chassis::dds {

// The files of one identity. An identity directory, as chassis-security
// writes one per `<service>@<host>`, holds them under these names.
struct SecurityFiles {
  std::string identity_ca;     // ca.pem: the CA that signed every identity's certificate
  std::string certificate;     // cert.pem: this identity's certificate
  std::string private_key;     // key.pem: its private key, readable by its owner only
  std::string permissions_ca;  // ca.pem: the CA that signed governance and permissions
  std::string governance;      // governance.p7s: signed (S/MIME) governance document
  std::string permissions;     // permissions.p7s: this identity's signed permissions
  std::string crl;             // crl.pem: the CA's revocation list
  // peers.pem: the certificates of every identity of the deployment, by
  // which a writer's GUID is told apart (SampleInfo::writer_identity).
  std::string peers;

  // The files of the identity directory `dir` (ca.pem, cert.pem, key.pem,
  // governance.p7s, permissions.p7s, crl.pem, peers.pem).
  static SecurityFiles in_directory(const std::string& dir);
};

// A participant's GUID prefix as DDS Security binds it to an identity
// (§9.3.3 of the specification): its first 48 bits are 1 and the first 47
// bits of the SHA-256 of the certificate's subject name (DER). Both vendors'
// PKI-DH plugins derive their own GUID so and check a peer's against the
// certificate it authenticates with in the handshake.
using GuidPrefixBits = std::array<std::uint8_t, 6>;
GuidPrefixBits guid_prefix_of_subject(std::string_view subject_der);

// What check_security_files() learnt about an identity.
struct IdentityInfo {
  std::string subject;                              // "CN=teleop@planning,O=..." (RFC 2253)
  std::string name;                                 // the subject's CN: "<service>@<host>"
  std::chrono::system_clock::time_point not_after;  // the certificate's end
  std::chrono::system_clock::time_point permissions_not_after;
  // Every identity of peers.pem (signed by the identity CA): the GUID prefix
  // bits its certificate gives a participant -> its CN.
  std::map<GuidPrefixBits, std::string> peers;
};

// Checks an identity's files as both vendors would, with messages that name
// the file and what is wrong with it: missing or unreadable, a private key
// others may read, not PEM / not S/MIME, a certificate not yet valid or
// expired, not signed by the CA or revoked, a key that is not the
// certificate's, a governance or permissions document whose signature does
// not verify against the permissions CA (edited, or signed by another CA),
// permissions for another subject or outside their validity, a peers.pem
// certificate not of this CA. Throws dds::Error (dds.hpp) on the first
// problem.
IdentityInfo check_security_files(const SecurityFiles& files,
                                  std::chrono::system_clock::time_point now = std::chrono::system_clock::now());

}  // namespace chassis::dds
