// Where a deployment's DDS Security files are, and who has an identity:
// shared by chassis-security (which writes them), chassis-launch and its
// systemd units (which hand each process its own), and chassis-status.
//
//   KEYSTORE/ca/                      the CA's key and the list of issued certificates:
//                                     stays on the computer that provisions
//   KEYSTORE/<host>/                  the host's share: copy it to that host
//   KEYSTORE/<host>/<service>@<host>/ one identity (libs/dds SecurityFiles::in_directory)
//
// Every service of the deployment is an identity, "<service>@<host>", and
// so are each host's launcher ("launcher@<host>") and status tool
// ("status@<host>"). docs/security.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "deployment.hpp"

namespace chassis::launcher {

struct Identity {
  std::string name;     // "<service>@<host>"
  std::string host;
  std::string role;     // its row of the endpoint table (libs/service endpoints.hpp)
  const ServiceSpec* service = nullptr;  // nullptr for the launcher and the status tool
};

// Every identity of the deployment, host by host. Throws std::runtime_error
// naming the service when its program has no row in the endpoint table, or
// when a service's name is one of the tools' ("launcher", "status").
std::vector<Identity> identities(const Deployment& d);

// The identity directory of `name` on `host` within `keystore`.
std::filesystem::path identity_dir(const std::filesystem::path& keystore, const std::string& host,
                                   const std::string& name);

// Throws std::runtime_error when security is on and the deployment would
// need a secured handshake between a Fast DDS and a Cyclone DDS participant
// (docs/security.md, "Fast DDS and Cyclone DDS together"): Debian's Fast DDS
// 2.9 and Cyclone DDS 0.10 fail it whenever the Fast DDS side begins it.
// `default_vendor` is what a service without a vendor of its own runs
// (CHASSIS_DDS, else Cyclone DDS).
void check_secured_vendors(const Deployment& d, const std::string& default_vendor);

// Checks, before anything starts, that `host`'s share of the keystore holds
// every identity of the host and that each passes the checks of libs/dds
// (check_security_files): throws std::runtime_error with one line per
// problem, naming the file.
void check_host_share(const Deployment& d, const HostSpec& host);

// The vendor a process started here runs when the deployment names none:
// CHASSIS_DDS, else Cyclone DDS.
std::string default_vendor();

}  // namespace chassis::launcher
