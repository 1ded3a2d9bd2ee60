// What the bridge offers its clients: one channel per topic and type that has
// at least one live writer on the domain. Discovery itself is the topic
// catalog's (libs/service, chassis/service/topic_catalog.hpp, the one the
// recorder lists the domain with); this table turns its events into channels.
//
// Each channel carries what a Foxglove client needs to decode it without
// knowing this stack — the schema the MCAP recordings carry: the type's IDL
// as `omgidl`, or for ROS types (idl/ros/) their .msg text as `ros2msg` — and what the bridge needs to forward it: the
// reader QoS that matches every writer, and the flow-control class, queue
// depth and maximum age. A channel keeps its id for the life of the bridge
// (the catalog's index + 1), so a service that restarts comes back on the
// same id (the protocol allows it when topic, encoding and schema are
// unchanged).
//
// Not thread-safe: the bridge applies the catalog's events on one thread.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topic_catalog.hpp"
#include "flow.hpp"

namespace chassis::bridge {

// Which class a topic gets: the first rule whose pattern matches wins ('*'
// any run of characters, '?' one), then the built-in table of the stack's
// topics (default_rules()), then the writer's QoS: best-effort is state,
// anything else bulk.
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
};

struct ChannelInfo {
  std::uint32_t id = 0;
  std::string topic;
  std::string type_name;
  std::string schema_name;      // the type as its schema names it
  std::string schema;           // the definition
  std::string schema_encoding;  // "omgidl" (the stack's types) or "ros2msg" (ROS types)
  dds::Qos reader_qos;  // what a reader must ask for to match every writer seen
  QueuePolicy policy;
};

class ChannelTable {
 public:
  explicit ChannelTable(ChannelSettings settings);

  // For the catalog's `accepts`: the topics this bridge offers.
  [[nodiscard]] bool accepts(std::string_view topic) const;

  struct Change {
    enum class Kind {
      Added,          // a first live writer, or one again: advertise
      Removed,        // its last writer went away: unadvertise
      ReaderChanged,  // a writer offers less than the reader asks for: remake the reader
    };
    Kind kind;
    ChannelInfo channel;
  };
  // One catalog event about `topic` (catalog index `index`). Types this build
  // has no IDL for are not offered (they are listed by skipped()).
  std::vector<Change> apply(service::TopicCatalog::Change change, std::uint32_t index,
                            const service::CatalogTopic& topic);

  [[nodiscard]] std::optional<ChannelInfo> find(std::uint32_t id) const;  // live channels only
  [[nodiscard]] std::size_t live() const { return live_.size(); }
  // Topics seen with a type that has no schema in this build: "topic (type)".
  [[nodiscard]] const std::set<std::string>& skipped() const { return skipped_; }

  // The class, depth and maximum age of a topic offered with `writer_qos`.
  [[nodiscard]] QueuePolicy policy_for(std::string_view topic, const dds::Qos& writer_qos) const;

 private:
  ChannelSettings s_;
  std::vector<PriorityRule> rules_;             // settings' rules, then the defaults
  std::map<std::uint32_t, ChannelInfo> known_;  // every channel ever offered, by id
  std::set<std::uint32_t> live_;                // those with a live writer now
  std::set<std::string> skipped_;
};

}  // namespace chassis::bridge
