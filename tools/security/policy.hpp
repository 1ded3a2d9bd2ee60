// The governance and permissions documents of a keystore (OMG DDS Security
// 1.1, the builtin Access-Permissions plugin), written from the topic table
// and the endpoint table of libs/service. docs/security.md says why each
// topic class is protected as it is.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pki.hpp"

namespace chassis::security {

enum class Level { Signed, Encrypted };
const char* to_string(Level l);

// How the two topic classes are protected. Commands (operator input,
// setpoints, wheel targets, motor commands, the e-stop, the logger's remote
// control): payload `commands`, submessage the same with origin
// authentication. State and everything else: payload `state`, submessage
// signed with origin authentication.
struct Protection {
  Level commands = Level::Encrypted;
  Level state = Level::Encrypted;
};

struct Domains {
  std::uint32_t min = 0;
  std::uint32_t max = 230;  // the highest domain id Cyclone DDS's governance parser accepts
};

// Which topics are commands (the rest is state).
const std::vector<std::string>& command_topics();

std::string governance_xml(const Domains& domains, const Protection& protection);

struct Grant {
  std::string name;     // "<service>@<host>"
  std::string subject;  // the certificate's subject, RFC 2253
  Validity validity;
  std::vector<std::string> publish;      // topic patterns
  std::vector<std::string> subscribe;
  std::vector<std::string> deny_publish;  // before the allow rule (a replayer's exclusions)
  std::string partition = "*";           // the deployment's, or any
};

std::string permissions_xml(const Grant& grant, const Domains& domains);

}  // namespace chassis::security
