// DDS Security files as chassis-security writes them and as libs/dds checks
// them: every identity of a deployment passes; a missing, unreadable,
// expired, revoked, edited or foreign file is refused with a message naming
// the file and what is wrong; a participant asked for security is never
// created without it. Keystores are provisioned here, at run time.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/keystore.hpp"

namespace chassis {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Keystore;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& data) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << data;
}

// The error check_security_files() raises for `dir`, or "" if none.
std::string problem(const fs::path& dir, std::chrono::system_clock::time_point now = std::chrono::system_clock::now()) {
  try {
    (void)dds::check_security_files(dds::SecurityFiles::in_directory(dir.string()), now);
  } catch (const dds::Error& e) {
    return e.what();
  }
  return "";
}

// One keystore of deploy/sim.yaml for the whole suite (provisioning signs a
// dozen documents), and a second one with a CA of its own.
class SecurityFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ks_ = new Keystore(testing::source_path("deploy/sim.yaml"));
    other_ = new Keystore(testing::source_path("deploy/sim.yaml"));
  }
  static void TearDownTestSuite() {
    delete ks_;
    delete other_;
  }

  // A copy of one identity directory to spoil, the keystore left intact.
  fs::path copy_of(const std::string& name) {
    const fs::path to = fs::path(scratch_.path()) / name;
    fs::copy(ks_->identity(name), to, fs::copy_options::recursive);
    return to;
  }

  static Keystore* ks_;
  static Keystore* other_;
  testing::TempDir scratch_;
};
Keystore* SecurityFiles::ks_ = nullptr;
Keystore* SecurityFiles::other_ = nullptr;

const std::vector<std::string> kSimIdentities = {"sim@local",     "distributor@local", "fuzzy_pid@local",
                                                 "planner@local", "recorder@local",    "teleop@local",
                                                 "bridge@local",   "launcher@local",    "status@local"};

TEST_F(SecurityFiles, EveryIdentityOfTheDeploymentPasses) {
  for (const auto& name : kSimIdentities) {
    const auto info = dds::check_security_files(dds::SecurityFiles::in_directory(ks_->identity(name)));
    EXPECT_EQ(info.name, name);
    EXPECT_EQ(info.subject, "CN=" + name + ",O=sim");
    EXPECT_EQ(info.peers.size(), kSimIdentities.size()) << name;
    std::set<std::string> peers;
    for (const auto& [bits, cn] : info.peers) peers.insert(cn);
    EXPECT_EQ(peers, std::set<std::string>(kSimIdentities.begin(), kSimIdentities.end()));
    const auto days = std::chrono::duration_cast<std::chrono::hours>(info.not_after - std::chrono::system_clock::now()).count() / 24;
    EXPECT_GE(days, 364);
    EXPECT_LE(days, 365);
  }
}

TEST_F(SecurityFiles, PrivateKeysAreTheOwnersAloneAndTheCaStaysInItsDirectory) {
  for (const auto& name : kSimIdentities) {
    struct stat st {};
    ASSERT_EQ(stat((fs::path(ks_->identity(name)) / "key.pem").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u) << name;
    ASSERT_EQ(stat(ks_->identity(name).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0700u) << name;
    // The CA's key is never part of a host's share.
    EXPECT_FALSE(fs::exists(fs::path(ks_->identity(name)) / "ca.key"));
  }
  struct stat st {};
  ASSERT_EQ(stat((fs::path(ks_->path()) / "ca" / "ca.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(stat((fs::path(ks_->path()) / "ca").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
}

// Permissions come from libs/service's endpoint table, not from a file
// someone wrote.
TEST_F(SecurityFiles, PermissionsAreTheEndpointTable) {
  EXPECT_EQ(read(fs::path(ks_->identity("teleop@local")) / "grant.txt"),
            "publish chassis/diagnostics\npublish chassis/health/service\npublish chassis/operator_input\n");
  const std::string recorder = read(fs::path(ks_->identity("recorder@local")) / "grant.txt");
  EXPECT_NE(recorder.find("subscribe *\n"), std::string::npos) << recorder;
  const std::string perm = read(fs::path(ks_->identity("fuzzy_pid@local")) / "permissions.xml");
  EXPECT_NE(perm.find("<topic>chassis/motor_commands</topic>"), std::string::npos);
  EXPECT_EQ(perm.find("<topic>chassis/body_setpoint</topic>"), std::string::npos) << "fuzzy_pid neither writes nor reads it";
}

// A replayer may publish exactly what its configuration stands in for.
TEST_F(SecurityFiles, AReplayerMayPublishWhatItReplays) {
  Keystore ks(testing::source_path("deploy/replay_operator.yaml"));
  const std::string grant = read(fs::path(ks.identity("operator@local")) / "grant.txt");
  EXPECT_NE(grant.find("publish chassis/operator_input\n"), std::string::npos) << grant;
  EXPECT_EQ(grant.find("publish *"), std::string::npos) << grant;
  EXPECT_NE(grant.find("subscribe chassis/replay/command\n"), std::string::npos) << grant;
}

// The bridge may publish operator input only where its configuration lets
// clients publish (deploy/sim.yaml's does not).
TEST_F(SecurityFiles, TheBridgePublishesOperatorInputOnlyWhenConfiguredTo) {
  const std::string shipped = read(fs::path(ks_->identity("bridge@local")) / "grant.txt");
  EXPECT_NE(shipped.find("publish chassis/health/bridge\n"), std::string::npos) << shipped;
  EXPECT_NE(shipped.find("subscribe *\n"), std::string::npos) << shipped;
  EXPECT_EQ(shipped.find("publish chassis/operator_input\n"), std::string::npos) << shipped;

  testing::TempDir dir;
  std::string config = read(testing::source_path("deploy/config/bridge.yaml"));
  const auto at = config.find("client_publish: false");
  ASSERT_NE(at, std::string::npos);
  config.replace(at, std::string("client_publish: false").size(), "client_publish: true");
  const std::string bridge = dir.write("bridge.yaml", config);
  const std::string deployment = dir.write(
      "panel.yaml", "name: panel\nhosts:\n  local:\n    address: 127.0.0.1\nservices:\n  bridge:\n    host: local\n"
                    "    config: " + bridge + "\n");
  Keystore ks(deployment);
  const std::string grant = read(fs::path(ks.identity("bridge@local")) / "grant.txt");
  EXPECT_NE(grant.find("publish chassis/operator_input\n"), std::string::npos) << grant;
}

TEST_F(SecurityFiles, ProvisioningAgainKeepsWhatFits) {
  const fs::path planner = ks_->identity("planner@local");
  const std::string key = read(planner / "key.pem"), perm = read(planner / "permissions.p7s");
  std::string out;
  ASSERT_EQ(ks_->run({"provision", testing::source_path("deploy/sim.yaml"), "-o", ks_->path()}, &out), 0) << out;
  EXPECT_NE(out.find("(0 issued, " + std::to_string(kSimIdentities.size()) + " kept), 0 permissions signed"),
            std::string::npos)
      << out;
  EXPECT_EQ(read(planner / "key.pem"), key);
  EXPECT_EQ(read(planner / "permissions.p7s"), perm);
}

TEST_F(SecurityFiles, AMissingFileIsNamed) {
  const auto dir = copy_of("teleop@local");
  fs::remove(dir / "permissions.p7s");
  EXPECT_EQ(problem(dir), "DDS Security: " + (dir / "permissions.p7s").string() + ": cannot read: No such file or directory");
}

TEST_F(SecurityFiles, AKeyOthersMayReadIsRefused) {
  const auto dir = copy_of("teleop@local");
  chmod((dir / "key.pem").c_str(), 0644);
  EXPECT_NE(problem(dir).find("key.pem: the private key may be read by others (mode 0644)"), std::string::npos)
      << problem(dir);
}

TEST_F(SecurityFiles, AnotherIdentitysKeyIsRefused) {
  const auto dir = copy_of("teleop@local");
  fs::copy_file(fs::path(ks_->identity("planner@local")) / "key.pem", dir / "key.pem",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(problem(dir).find("key.pem: not the private key of " + (dir / "cert.pem").string()), std::string::npos)
      << problem(dir);
}

TEST_F(SecurityFiles, AnExpiredCertificateIsRefused) {
  const auto dir = copy_of("teleop@local");
  const auto later = std::chrono::system_clock::now() + std::chrono::hours(24 * 400);
  EXPECT_NE(problem(dir, later).find("cert.pem: the certificate expired on "), std::string::npos) << problem(dir, later);
}

TEST_F(SecurityFiles, EditedPermissionsAreRefused) {
  const auto dir = copy_of("teleop@local");
  std::string p7s = read(dir / "permissions.p7s");
  // teleop grants itself the motor commands, without the CA.
  const auto at = p7s.find("chassis/operator_input");
  ASSERT_NE(at, std::string::npos);
  p7s.replace(at, std::string("chassis/operator_input").size(), "chassis/motor_commands");
  write(dir / "permissions.p7s", p7s);
  EXPECT_NE(problem(dir).find("permissions.p7s: the permissions document was changed after it was signed"),
            std::string::npos)
      << problem(dir);
}

TEST_F(SecurityFiles, PermissionsSignedByAnotherCaAreRefused) {
  const auto dir = copy_of("teleop@local");
  // The same subject, signed by the other keystore's CA.
  fs::copy_file(fs::path(other_->identity("teleop@local")) / "permissions.p7s", dir / "permissions.p7s",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(problem(dir).find("permissions.p7s: the permissions document's signature does not verify against the "
                              "permissions CA"),
            std::string::npos)
      << problem(dir);
}

TEST_F(SecurityFiles, ExpiredPermissionsAreRefused) {
  const auto dir = copy_of("teleop@local");
  std::string xml = read(dir / "permissions.xml");
  xml = std::regex_replace(xml, std::regex("<not_after>[^<]*</not_after>"), "<not_after>2024-01-01T00:00:00</not_after>");
  write(dir / "expired.xml", xml);
  // Signed properly, by the keystore's own CA, with OpenSSL's command line.
  const fs::path ca = fs::path(ks_->path()) / "ca";
  const std::string cmd = "openssl smime -sign -text -in " + (dir / "expired.xml").string() + " -out " +
                          (dir / "permissions.p7s").string() + " -signer " + (ca / "ca.pem").string() + " -inkey " +
                          (ca / "ca.key").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(problem(dir).substr(problem(dir).find(": the permissions")),
            ": the permissions expired on 2024-01-01 00:00:00 UTC")
      << problem(dir);
}

TEST_F(SecurityFiles, AnotherIdentitysPermissionsAreRefused) {
  const auto dir = copy_of("teleop@local");
  fs::copy_file(fs::path(ks_->identity("fuzzy_pid@local")) / "permissions.p7s", dir / "permissions.p7s",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(problem(dir).find("the permissions are for 'CN=fuzzy_pid@local,O=sim', not for this certificate's "
                              "subject 'CN=teleop@local,O=sim'"),
            std::string::npos)
      << problem(dir);
}

TEST_F(SecurityFiles, EditedGovernanceIsRefused) {
  const auto dir = copy_of("teleop@local");
  std::string p7s = read(dir / "governance.p7s");
  const auto at = p7s.find("<allow_unauthenticated_participants>false");
  ASSERT_NE(at, std::string::npos);
  p7s.replace(at, std::string("<allow_unauthenticated_participants>false").size(),
              "<allow_unauthenticated_participants>true ");
  write(dir / "governance.p7s", p7s);
  EXPECT_NE(problem(dir).find("governance.p7s: the governance document was changed after it was signed"),
            std::string::npos)
      << problem(dir);
}

TEST_F(SecurityFiles, ACertificateOfAnotherCaIsRefused) {
  const auto dir = copy_of("teleop@local");
  for (const char* f : {"cert.pem", "key.pem"}) {
    fs::copy_file(fs::path(other_->identity("teleop@local")) / f, dir / f, fs::copy_options::overwrite_existing);
  }
  EXPECT_NE(problem(dir).find("cert.pem: the certificate does not verify against the identity CA"), std::string::npos)
      << problem(dir);
}

// Re-issue and revocation touch one identity: every other keeps its key,
// certificate and permissions.
TEST_F(SecurityFiles, ReissueAndRevokeTouchOneIdentityOnly) {
  Keystore ks(testing::source_path("deploy/sim.yaml"));
  const fs::path teleop = ks.identity("teleop@local"), planner = ks.identity("planner@local");
  auto files = [](const fs::path& d) {
    return read(d / "key.pem") + read(d / "cert.pem") + read(d / "permissions.p7s");
  };
  const std::string planner_before = files(planner), teleop_before = files(teleop);

  std::string out;
  ASSERT_EQ(ks.run({"reissue", ks.path(), "teleop@local"}, &out), 0) << out;
  EXPECT_NE(files(teleop), teleop_before);
  EXPECT_EQ(files(planner), planner_before);
  EXPECT_EQ(problem(teleop), "");
  // The same subject, so the same participant GUID prefix.
  EXPECT_EQ(dds::check_security_files(dds::SecurityFiles::in_directory(teleop.string())).subject,
            "CN=teleop@local,O=sim");

  ASSERT_EQ(ks.run({"revoke", ks.path(), "teleop@local"}, &out), 0) << out;
  EXPECT_FALSE(fs::exists(teleop)) << "its key stays in no keystore";
  EXPECT_EQ(files(planner), planner_before);
  EXPECT_EQ(problem(planner), "");
  ASSERT_EQ(ks.run({"list", ks.path()}, &out), 0);
  EXPECT_NE(out.find("revoked: teleop@local"), std::string::npos) << out;
}

TEST_F(SecurityFiles, ARevokedIdentityIsRefused) {
  Keystore ks(testing::source_path("deploy/sim.yaml"));
  const fs::path held = fs::path(scratch_.path()) / "teleop-held";
  fs::copy(ks.identity("teleop@local"), held, fs::copy_options::recursive);
  std::string out;
  ASSERT_EQ(ks.run({"revoke", ks.path(), "teleop@local"}, &out), 0) << out;
  // The files a thief kept, checked against the revocation list the hosts now have.
  fs::copy_file(fs::path(ks.identity("planner@local")) / "crl.pem", held / "crl.pem", fs::copy_options::overwrite_existing);
  EXPECT_NE(problem(held).find("cert.pem: the certificate was revoked"), std::string::npos) << problem(held);
}

// Asked for security, a participant is either secured or not created at all.
class SecuredParticipant : public SecurityFiles, public ::testing::WithParamInterface<dds::Vendor> {};

TEST_P(SecuredParticipant, IsCreatedWithGoodFilesAndNeverWithoutThem) {
  const auto iso = testing::isolate_dds();
  dds::ParticipantOptions o;
  o.vendor = GetParam();
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "teleop@local";
  o.security = dds::SecurityFiles::in_directory(ks_->identity("teleop@local"));
  {
    dds::Participant p(o);
    EXPECT_TRUE(p.secure());
    ASSERT_TRUE(p.identity().has_value());
    EXPECT_EQ(p.identity()->name, "teleop@local");
  }
  const auto dir = copy_of("teleop@local");
  std::string p7s = read(dir / "permissions.p7s");
  p7s.replace(p7s.find("chassis/operator_input"), 22, "chassis/motor_commands");
  write(dir / "permissions.p7s", p7s);
  o.security = dds::SecurityFiles::in_directory(dir.string());
  try {
    dds::Participant p(o);
    FAIL() << "a participant was created with edited permissions";
  } catch (const dds::Error& e) {
    EXPECT_NE(std::string(e.what()).find("permissions.p7s: the permissions document was changed"), std::string::npos)
        << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecuredParticipant, ::testing::Values(dds::Vendor::CycloneDds, dds::Vendor::FastDds),
                         [](const auto& i) { return std::string(dds::to_string(i.param)); });

}  // namespace
}  // namespace chassis
