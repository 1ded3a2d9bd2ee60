// Every topic on the domain, as DDS discovery reports it: its name, its type
// name, the QoS its writers offer, how many writers it has, and the type's
// definition as a schema (IDL text, `omgidl`; `ros2msg` for ROS types) where
// this build knows the type.
// The recorder (services/logger) records what it lists; a bridge can
// advertise it the same way.
//
//   TopicCatalog catalog(participant, {.accepts = [](std::string_view t) { return t != "x"; }});
//   for (;;) {
//     for (const auto& change : catalog.poll()) { ... catalog.topic(change.index) ... }
//   }
//
// Discovery runs on the vendor's thread and is only noted there; poll(), on
// the caller's thread, folds it into the catalog and says what changed.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/dds/dds.hpp"

namespace chassis::service {

// How a type's definition is written down for a reader of the recording:
// the stack's own types as IDL (omgidl, named by their DDS name), ROS types
// (idl/ros/) as ROS tools and rosbag2 write them (ros2msg: the .msg
// definitions, named pkg/msg/Name).
struct TopicSchema {
  std::string_view encoding;  // "omgidl" or "ros2msg"; empty: this build does not know the type
  std::string_view name;      // the type's name, as the definition names it
  std::string_view text;      // the definition
};

// The schema of a DDS type name, from the types this build was generated with.
TopicSchema schema_for(std::string_view type_name);

struct CatalogTopic {
  std::string topic;
  std::string type_name;
  std::string partition;  // the catalog's participant's
  dds::Qos writer_qos;    // offered by the first writer seen
  // What a reader should ask for to match every writer seen so far: the
  // writers' reliability and durability, at least the catalog's depth, and no
  // deadline or liveliness (a recorder never refuses a writer for those).
  dds::Qos reader_qos;
  TopicSchema schema;
  int writers = 0;  // alive now
};

struct CatalogOptions {
  std::function<bool(std::string_view topic)> accepts;  // empty: every topic
  std::int32_t reader_depth = 128;
};

class TopicCatalog {
 public:
  enum class Change {
    Added,         // a topic (with this type) seen for the first time
    ReaderQos,     // a new writer offers less: readers must be made again with reader_qos
    WritersGone,   // its last writer went away (the topic stays in the catalog)
    WritersBack,   // a writer appeared again after WritersGone
  };
  struct Event {
    Change change;
    std::uint32_t index;
    dds::Qos offered;  // what the writer that caused it offers
  };

  // Starts watching discovery on `p` (its only watcher: dds::Participant
  // keeps one). Topics in other partitions than p's are left out.
  TopicCatalog(dds::Participant& p, CatalogOptions options);
  ~TopicCatalog();
  TopicCatalog(const TopicCatalog&) = delete;
  TopicCatalog& operator=(const TopicCatalog&) = delete;

  // What discovery reported since the last call, folded into the catalog.
  std::vector<Event> poll();
  // No discovery callback runs after this returns.
  void stop();

  // Index: 0, 1, ... in order of discovery, never reused. Thread-safe.
  [[nodiscard]] CatalogTopic topic(std::uint32_t index) const;
  [[nodiscard]] std::size_t size() const;

 private:
  void on_endpoint(const dds::DiscoveredEndpoint& e);
  bool in_partition(const dds::DiscoveredEndpoint& e) const;

  dds::Participant& participant_;
  CatalogOptions options_;
  bool watching_ = false;

  std::mutex discovered_mutex_;
  std::vector<dds::DiscoveredEndpoint> discovered_;

  mutable std::mutex topics_mutex_;
  std::deque<CatalogTopic> topics_;
  std::map<std::string, std::uint32_t> index_;       // topic + '\n' + type name
  std::map<std::string, std::uint32_t> writer_of_;   // writer guid -> topic index
};

}  // namespace chassis::service
