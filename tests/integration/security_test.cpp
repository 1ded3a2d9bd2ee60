// DDS Security between processes: every vendor pairing carries every type
// secured — or, for the one that Debian's Fast DDS 2.9 and Cyclone DDS 0.10
// cannot do, fails exactly as docs/security.md says; a reader learns the
// authenticated identity of a sample's writer.
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/testing/keystore.hpp"

namespace chassis {
namespace {

using testing::Keystore;
using testing::Process;
using namespace std::chrono_literals;

// Two identities of our own that may publish and read the probe's topics,
// in a keystore of the sim deployment.
class SecureProbes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ks_ = new Keystore(testing::source_path("deploy/sim.yaml"));
    for (const char* n : {"probe-a@local", "probe-b@local"}) ks_->add(n, {"probe/*"}, {"probe/*"});
    // Under DDS Security a participant's GUID prefix comes from its
    // certificate's subject; of two participants, the one with the smaller
    // prefix begins the handshake.
    const auto info = dds::check_security_files(dds::SecurityFiles::in_directory(ks_->identity("probe-a@local")));
    dds::GuidPrefixBits a{}, b{};
    for (const auto& [bits, cn] : info.peers) {
      if (cn == "probe-a@local") a = bits;
      if (cn == "probe-b@local") b = bits;
    }
    initiator_ = a < b ? "probe-a@local" : "probe-b@local";
    responder_ = a < b ? "probe-b@local" : "probe-a@local";
  }
  static void TearDownTestSuite() { delete ks_; }
  void TearDown() override { testing::clean_fastdds_shm(); }

  // dds_probe send as `writer_id` on `writer`, receive as `reader_id` on
  // `reader`; the receiver's exit code, both outputs into `out`.
  static int exchange(const std::string& writer, const std::string& writer_id, const std::string& reader,
                      const std::string& reader_id, std::chrono::milliseconds timeout, std::string* out) {
    const auto iso = testing::isolate_dds();
    auto env = [&](const std::string& id) { return ks_->env(id, iso.env()); };
    Process sender({testing::test_bin("dds_probe"), "send", "--vendor", writer, "--count", "3", "--hold-ms", "60000"},
                   env(writer_id));
    Process receiver({testing::test_bin("dds_probe"), "receive", "--vendor", reader, "--count", "3", "--timeout-ms",
                      std::to_string(timeout.count())},
                     env(reader_id));
    const int rc = receiver.wait(timeout + 20s);
    sender.stop();
    *out = "receiver (" + reader + " as " + reader_id + "):\n" + receiver.output() + "\nsender (" + writer + " as " +
           writer_id + "):\n" + sender.output();
    return rc;
  }

  static Keystore* ks_;
  static std::string initiator_, responder_;
};
Keystore* SecureProbes::ks_ = nullptr;
std::string SecureProbes::initiator_, SecureProbes::responder_;

struct Pairing {
  const char* writer;
  const char* reader;
  // Which side begins the handshake: the writer, or the reader.
  bool writer_initiates;
};

std::string name_of(const ::testing::TestParamInfo<Pairing>& p) {
  return std::string(p.param.writer) + "_to_" + p.param.reader + (p.param.writer_initiates ? "_writer_begins" : "_reader_begins");
}

// Every pairing that works: each vendor with itself, either side beginning;
// across vendors, with the Cyclone DDS side beginning the handshake.
const Pairing kWorking[] = {
    {"cyclonedds", "cyclonedds", true}, {"cyclonedds", "cyclonedds", false}, {"fastdds", "fastdds", true},
    {"fastdds", "fastdds", false},      {"cyclonedds", "fastdds", true},     {"fastdds", "cyclonedds", false},
};

class SecureInterop : public SecureProbes, public ::testing::WithParamInterface<Pairing> {};

TEST_P(SecureInterop, EveryTypeArrivesFieldForField) {
  const auto& p = GetParam();
  const std::string writer_id = p.writer_initiates ? initiator_ : responder_;
  const std::string reader_id = p.writer_initiates ? responder_ : initiator_;
  std::string out;
  const int rc = exchange(p.writer, writer_id, p.reader, reader_id, 30s, &out);
  EXPECT_EQ(rc, 0) << out;
  for (const auto& t : msg::kTopicTypes) {
    EXPECT_NE(out.find("OK " + std::string(t.name) + " "), std::string::npos) << t.name << "\n" << out;
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecureInterop, ::testing::ValuesIn(kWorking), name_of);

// The pairing that fails, cut down to its cause (docs/security.md, "Fast
// DDS and Cyclone DDS together"): when the Fast DDS participant begins the
// handshake it offers DH+MODP-2048 with its public key as raw bytes, which
// Cyclone DDS takes for an ASN.1 integer and refuses — whichever side
// writes. When this starts to pass, an upstream fix has reached Debian: the
// launcher may then allow mixed-vendor secured deployments.
TEST_F(SecureProbes, CrossVendorHandshakeBegunByFastDdsFailsInCycloneDds) {
  for (const bool fast_writes : {true, false}) {
    const std::string fast_id = initiator_, cyclone_id = responder_;
    std::string out;
    const int rc = fast_writes ? exchange("fastdds", fast_id, "cyclonedds", cyclone_id, 8s, &out)
                               : exchange("cyclonedds", cyclone_id, "fastdds", fast_id, 8s, &out);
    EXPECT_EQ(rc, 2) << "the receiver should time out with nothing received\n" << out;
    EXPECT_NE(out.find("Begin handshake reply failed: Failed to convert octet sequence to ASN1 integer"),
              std::string::npos)
        << out;
  }
}

// A reader learns who wrote a sample: the identity its writer authenticated as.
class WriterIdentity : public SecureProbes, public ::testing::WithParamInterface<const char*> {};

TEST_P(WriterIdentity, IsTheWritersCertificate) {
  const auto iso = testing::isolate_dds();
  Process sender({testing::test_bin("dds_probe"), "send", "--vendor", GetParam(), "--count", "3", "--hold-ms", "60000"},
                 ks_->env("probe-a@local", iso.env()));
  dds::ParticipantOptions o;
  o.vendor = *dds::parse_vendor(GetParam());
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "probe-b@local";
  o.security = dds::SecurityFiles::in_directory(ks_->identity("probe-b@local"));
  dds::Participant p(o);
  std::mutex m;
  std::vector<std::string> identities;
  std::vector<std::array<std::uint8_t, 16>> guids;
  dds::Reader<msg::EStop> r(p, "probe/latched/EStop", dds::Qos::latched().with_depth(5),
                            [&](const msg::EStop&, const dds::SampleInfo& info) {
                              std::lock_guard l(m);
                              identities.emplace_back(info.writer_identity);
                              guids.push_back(info.writer_guid);
                            });
  for (int i = 0; i < 300; ++i) {
    {
      std::lock_guard l(m);
      if (identities.size() >= 3) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  sender.stop();
  std::lock_guard l(m);
  ASSERT_EQ(identities.size(), 3u) << sender.output();
  for (const auto& id : identities) EXPECT_EQ(id, "probe-a@local");
  // The writer's GUID carries that identity; this participant's own is another.
  EXPECT_EQ(p.identity_of(guids.front()), "probe-a@local");
}

INSTANTIATE_TEST_SUITE_P(Vendors, WriterIdentity, ::testing::Values("cyclonedds", "fastdds"),
                         [](const auto& i) { return std::string(i.param); });

}  // namespace
}  // namespace chassis
