// What chassis-security does to a keystore (tools/launcher/keystore.hpp has
// its layout): provision it from a deployment, re-issue or revoke one
// identity, add one by hand, list what is in it.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "deployment.hpp"
#include "policy.hpp"

namespace chassis::security {

struct ProvisionOptions {
  std::filesystem::path keystore;
  int identity_days = 365;  // certificates and permissions
  int ca_days = 3650;
  Protection protection;
};

// Creates the keystore, or completes it: a CA (once), the governance, and
// for every identity of the deployment a key, a certificate and signed
// permissions from the endpoint table. What exists and still fits is kept
// as it is: an identity is issued again only when missing, expired or
// revoked; its permissions are signed again only when they changed.
void provision(const launcher::Deployment& d, const ProvisionOptions& o, std::ostream& log);

// A new key, certificate and permissions for one identity, with the same
// subject (so the same DDS participant GUID prefix): nothing of any other
// identity changes. With `revoke_old`, the old certificate goes on the
// revocation list, which every host then needs again.
void reissue(const std::filesystem::path& keystore, const std::string& name, int days, bool revoke_old,
             std::ostream& log);

// Puts the identity's certificate on the revocation list (written into
// every identity directory: copy each host its share again) and deletes its
// private key from the keystore.
void revoke(const std::filesystem::path& keystore, const std::string& name, std::ostream& log);

// An identity that no deployment service is: a tool on a service laptop, a
// test's own participant. `name` is "<who>@<host>"; it may publish
// `publish` and subscribe to `subscribe` (topic patterns).
void add(const std::filesystem::path& keystore, const std::string& name, const std::vector<std::string>& publish,
         const std::vector<std::string>& subscribe, int days, std::ostream& log);

// Every identity: host, serial, valid until, revoked or not.
void list(const std::filesystem::path& keystore, std::ostream& out);

}  // namespace chassis::security
