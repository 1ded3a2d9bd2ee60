// chassis-security: the DDS Security keystore of a deployment — a CA, one
// identity per service instance, signed governance and permissions derived
// from the endpoint table (docs/security.md).
#include <cstdio>
#include <iostream>
#include <string>

#include "chassis/cli/cli.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/endpoints.hpp"
#include "deployment.hpp"
#include "keystore_ops.hpp"
#include "pki.hpp"

#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif

namespace {

namespace cs = chassis;
namespace sec = chassis::security;

sec::Level level(const std::string& s) { return s == "signed" ? sec::Level::Signed : sec::Level::Encrypted; }

}  // namespace

int main(int argc, char** argv) {
  cs::cli::App app("chassis-security",
                   "chassis-security — DDS Security keystores of deployments: one CA, one identity per\n"
                   "<service>@<host> (and each host's launcher@ and status@), a signed governance document and per\n"
                   "identity signed permissions that allow exactly the topics the endpoint table (libs/service) says\n"
                   "its program writes and reads. Copy each host its share, KEYSTORE/<host>/; the CA's key stays in\n"
                   "KEYSTORE/ca/ (docs/security.md).",
                   "Exit status: 0 done, 1 failed, 64 usage, 65 an identity's files do not pass (check),\n"
                   "78 bad deployment file.");
  app.require_subcommand(1);

  std::string deployment, keystore, bin_dir = CHASSIS_BIN_DIR, name, commands = "encrypted", state = "encrypted";
  int days = 365, ca_days = 3650;
  bool revoke_old = false;
  std::vector<std::string> publish, subscribe;
  const std::vector<std::string> levels{"signed", "encrypted"};

  auto* provision = app.add_subcommand(
      "provision", "create the keystore of a deployment, or complete it (new services, changed endpoints)");
  provision->add_option("deployment", deployment, "deployment file (deploy/*.yaml)")->required()->check(CLI::ExistingFile);
  provision->add_option("-o,--keystore", keystore,
                        "keystore directory (default: the deployment's security.keystore)");
  provision->add_option("--days", days, "validity of identities and permissions, days")->capture_default_str()
      ->check(cs::cli::in_range(1, 36500));
  provision->add_option("--ca-days", ca_days, "validity of a new CA, days")->capture_default_str()
      ->check(cs::cli::in_range(1, 36500));
  provision->add_option("--commands", commands, "payload protection of command topics")->capture_default_str()
      ->check(cs::cli::one_of(levels));
  provision->add_option("--state", state, "payload protection of every other topic")->capture_default_str()
      ->check(cs::cli::one_of(levels));
  provision->add_option("--bin-dir", bin_dir, "where the service executables are")->capture_default_str();

  auto* reissue = app.add_subcommand("reissue", "a new key, certificate and permissions for one identity");
  reissue->add_option("keystore", keystore)->required()->check(CLI::ExistingDirectory);
  reissue->add_option("identity", name, "<service>@<host>")->required();
  reissue->add_option("--days", days, "validity, days")->capture_default_str()->check(cs::cli::in_range(1, 36500));
  reissue->add_flag("--revoke-old", revoke_old, "put the old certificate on the revocation list (a lost key)");

  auto* revoke = app.add_subcommand("revoke", "revoke one identity and delete its key");
  revoke->add_option("keystore", keystore)->required()->check(CLI::ExistingDirectory);
  revoke->add_option("identity", name, "<service>@<host>")->required();

  auto* add = app.add_subcommand("add", "an identity for a program that is no deployment service");
  add->add_option("keystore", keystore)->required()->check(CLI::ExistingDirectory);
  add->add_option("identity", name, "<who>@<host>")->required();
  add->add_option("--publish", publish, "topic (pattern) it may publish; repeatable")->delimiter(',');
  add->add_option("--subscribe", subscribe, "topic (pattern) it may subscribe to; repeatable")->delimiter(',');
  std::string role;
  add->add_option("--role", role, "and what this row of the endpoint table writes and reads (e.g. experiment)");
  add->add_option("--days", days, "validity, days")->capture_default_str()->check(cs::cli::in_range(1, 36500));

  auto* list = app.add_subcommand("list", "the identities of a keystore, their validity and revocations");
  list->add_option("keystore", keystore)->required()->check(CLI::ExistingDirectory);

  std::string dir;
  auto* check = app.add_subcommand("check", "check one identity directory as a DDS participant would");
  check->add_option("identity_dir", dir)->required()->check(CLI::ExistingDirectory);

  if (auto code = app.parse_command_line(argc, argv)) return *code;

  try {
    if (provision->parsed()) {
      cs::launcher::Overrides ov;
      const auto d = cs::launcher::load_deployment(deployment, bin_dir, ov);
      sec::ProvisionOptions o;
      o.keystore = keystore.empty() ? d.keystore : std::filesystem::path(keystore);
      if (o.keystore.empty()) {
        return app.usage_error(deployment + " has no security.keystore: give -o KEYSTORE");
      }
      o.identity_days = days;
      o.ca_days = ca_days;
      o.protection = {level(commands), level(state)};
      sec::provision(d, o, std::cout);
    } else if (reissue->parsed()) {
      sec::reissue(keystore, name, days, revoke_old, std::cout);
    } else if (revoke->parsed()) {
      sec::revoke(keystore, name, std::cout);
    } else if (add->parsed()) {
      if (!role.empty()) {
        const auto* row = cs::endpoints::find(role);
        if (row == nullptr) return app.usage_error("--role " + role + ": no such row in the endpoint table");
        for (auto t : row->writes) publish.emplace_back(t);
        for (auto t : row->reads) subscribe.emplace_back(t);
      }
      sec::add(keystore, name, publish, subscribe, days, std::cout);
    } else if (list->parsed()) {
      sec::list(keystore, std::cout);
    } else if (check->parsed()) {
      const auto info = cs::dds::check_security_files(cs::dds::SecurityFiles::in_directory(dir));
      std::printf("%s: %s, certificate until %s, permissions until %s, %zu identities in peers.pem\n", dir.c_str(),
                  info.name.c_str(), sec::human_date(info.not_after).c_str(),
                  sec::human_date(info.permissions_not_after).c_str(), info.peers.size());
    }
  } catch (const cs::config::Error& e) {
    std::fprintf(stderr, "chassis-security: %s\n", e.what());
    return cs::exit_code::kConfig;
  } catch (const cs::dds::Error& e) {
    std::fprintf(stderr, "chassis-security: %s\n", e.what());
    return cs::exit_code::kData;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-security: %s\n", e.what());
    return cs::exit_code::kFailure;
  }
  return cs::exit_code::kOk;
}
