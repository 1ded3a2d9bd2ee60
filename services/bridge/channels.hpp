// What the bridge offers its clients: one channel per topic and type that has
// at least one live writer on the domain, kept up to date from DDS discovery.
//
// Each channel carries what a Foxglove client needs to decode it without
// knowing this stack — the type's IDL as an `omgidl` schema, the one the
// MCAP recordings carry — and what the bridge needs to forward it: the
// reader QoS that matches every writer, and the flow-control class and
// queue depth. A channel keeps its id for the life of the bridge, so a
// service that restarts comes back on the same id (the protocol allows it
// when topic, encoding and schema are unchanged).
//
// Not thread-safe: the bridge applies discovery events on one thread.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "flow.hpp"

namespace chassis::bridge {

// Which class and queue depth a topic gets: the first rule whose pattern
// matches wins ('*' any run of characters, '?' one), then the built-in
// table of the stack's topics (default_rules()), then the writer's QoS:
// best-effort is state, anything else bulk.
struct PriorityRule {
  std::string pattern;
  Priority priority = Priority::Bulk;
};
std::vector<PriorityRule> default_rules();  // from the topic table (chassis/service/topics.hpp)

struct ChannelSettings {
  std::vector<std::string> include;  // topics offered (empty: all)
  std::vector<std::string> exclude;  // minus these
  std::vector<PriorityRule> rules;   // before default_rules()
  // Per class, per client: queue depth, and the age past which a waiting
  // sample is dropped (0: none). State and setpoints are judged by age, so a
  // burst to a client that keeps up loses nothing and one that lags gets
  // only the last quarter second; e-stops and events by count, each matters.
  std::uint32_t depth[kPriorityCount] = {16, 64, 256, 1024, 16};
  std::int64_t max_age_ns[kPriorityCount] = {0, 0, 250'000'000, 250'000'000, 0};
  std::string partition;              // the bridge's own DDS partition ("" the default one)
};

struct ChannelInfo {
  std::uint32_t id = 0;
  std::string topic;
  std::string type_name;
  std::string schema;  // IDL text
  dds::Qos writer_qos;  // of the first writer seen
  dds::Qos reader_qos;  // what a reader must ask for to match every writer seen
  QueuePolicy policy;
};

class ChannelTable {
 public:
  explicit ChannelTable(ChannelSettings settings);

  struct Change {
    enum class Kind {
      Added,          // a first live writer: advertise
      Removed,        // its last writer went away: unadvertise
      ReaderChanged,  // a writer offers less than the reader asks for: recreate the reader
    };
    Kind kind;
    ChannelInfo channel;
  };
  // Applies one discovery event. Readers are ignored, so are other
  // partitions, filtered topics and types this build has no IDL for (those
  // are listed by skipped()).
  std::vector<Change> apply(const dds::DiscoveredEndpoint& e);

  [[nodiscard]] std::vector<ChannelInfo> live() const;
  [[nodiscard]] std::optional<ChannelInfo> find(std::uint32_t id) const;
  // Topics seen with a type that has no schema in this build: "topic (type)".
  [[nodiscard]] const std::set<std::string>& skipped() const { return skipped_; }

  // The class and depth a topic offered with `writer_qos` gets.
  [[nodiscard]] QueuePolicy policy_for(std::string_view topic, const dds::Qos& writer_qos) const;

 private:
  struct Entry {
    ChannelInfo info;
    std::set<std::string> writers;  // GUIDs of the live writers
  };
  ChannelSettings s_;
  std::vector<PriorityRule> rules_;  // settings' rules, then the defaults
  std::map<std::string, std::uint32_t> ids_;  // topic + '\n' + type -> id, never forgotten
  std::map<std::uint32_t, Entry> channels_;   // by id, present while a writer lives or lived
  std::map<std::string, std::uint32_t> writer_channel_;  // writer GUID -> channel id
  std::set<std::string> skipped_;
  std::uint32_t next_id_ = 1;
};

// The reader QoS that matches a writer offering `w`: its reliability and
// durability, deadline and liveliness not requested (the bridge must never be
// refused for a QoS it does not care about).
dds::Qos reader_qos_for(const dds::Qos& w);
// `r` weakened so that it also matches a writer offering `w`; false when `r` matched already.
bool weaken_to_match(dds::Qos& r, const dds::Qos& w);

}  // namespace chassis::bridge
