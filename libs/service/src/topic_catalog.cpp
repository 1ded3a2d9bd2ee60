#include "chassis/service/topic_catalog.hpp"

#include <algorithm>

#include "chassis/msg/types.hpp"

namespace chassis::service {
namespace {

// A reader that matches `w` and gets what it offers: same reliability and
// durability, deadline and liveliness left unrequested.
dds::Qos reader_qos_for(const dds::Qos& w, std::int32_t depth) {
  dds::Qos q;
  q.reliability = w.reliability;
  q.durability = w.durability;
  q.depth = std::max(depth, w.depth);
  return q;
}

// Whether a reader with QoS r matches a writer offering w.
bool matches(const dds::Qos& r, const dds::Qos& w) {
  if (r.reliability == dds::Reliability::Reliable && w.reliability != dds::Reliability::Reliable) return false;
  if (r.durability == dds::Durability::TransientLocal && w.durability != dds::Durability::TransientLocal) return false;
  return true;
}

}  // namespace

TopicSchema schema_for(std::string_view type_name) {
  for (const auto& t : msg::kTopicTypes) {
    if (t.name != type_name) continue;
    // ROS types as ROS tools know them: .msg definitions under pkg/msg/Name.
    if (!t.ros_name.empty()) return {"ros2msg", t.ros_name, t.ros2msg};
    return {"omgidl", t.name, t.idl};
  }
  return {};
}

TopicCatalog::TopicCatalog(dds::Participant& p, CatalogOptions options) : participant_(p), options_(std::move(options)) {
  participant_.watch_discovery([this](const dds::DiscoveredEndpoint& e) { on_endpoint(e); });
  watching_ = true;
}

TopicCatalog::~TopicCatalog() { stop(); }

void TopicCatalog::stop() {
  if (!watching_) return;
  watching_ = false;
  // A no-op, not an empty function: the backend replays known endpoints to it.
  participant_.watch_discovery([](const dds::DiscoveredEndpoint&) {});
}

void TopicCatalog::on_endpoint(const dds::DiscoveredEndpoint& e) {
  // The vendor's discovery thread: only note it.
  if (e.kind != dds::DiscoveredEndpoint::Kind::Writer) return;
  std::lock_guard lock(discovered_mutex_);
  discovered_.push_back(e);
}

bool TopicCatalog::in_partition(const dds::DiscoveredEndpoint& e) const {
  const auto& mine = participant_.options().partition;
  const auto& ps = e.partitions;
  if (mine.empty()) return ps.empty() || std::find(ps.begin(), ps.end(), "") != ps.end();
  return std::find(ps.begin(), ps.end(), mine) != ps.end();
}

std::vector<TopicCatalog::Event> TopicCatalog::poll() {
  std::vector<dds::DiscoveredEndpoint> found;
  {
    std::lock_guard lock(discovered_mutex_);
    found.swap(discovered_);
  }
  std::vector<Event> events;
  std::lock_guard lock(topics_mutex_);
  for (const auto& e : found) {
    if (!e.alive) {
      const auto w = writer_of_.find(e.guid);
      if (w == writer_of_.end()) continue;  // a writer the catalog left out
      auto& t = topics_[w->second];
      if (--t.writers == 0) events.push_back({Change::WritersGone, w->second, e.qos});
      writer_of_.erase(w);
      continue;
    }
    if (!in_partition(e) || (options_.accepts && !options_.accepts(e.topic))) continue;
    const std::string key = e.topic + "\n" + e.type_name;
    const auto it = index_.find(key);
    if (it == index_.end()) {
      const auto index = static_cast<std::uint32_t>(topics_.size());
      topics_.push_back({e.topic, e.type_name, participant_.options().partition, e.qos,
                         reader_qos_for(e.qos, options_.reader_depth), schema_for(e.type_name), 1});
      index_[key] = index;
      writer_of_[e.guid] = index;
      events.push_back({Change::Added, index, e.qos});
      continue;
    }
    const std::uint32_t index = it->second;
    auto& t = topics_[index];
    if (writer_of_.emplace(e.guid, index).second && ++t.writers == 1) events.push_back({Change::WritersBack, index, e.qos});
    if (matches(t.reader_qos, e.qos)) continue;
    // This writer offers less than the ones before it: the reader must ask
    // for less, or this writer's samples would never reach it.
    if (e.qos.reliability == dds::Reliability::BestEffort) t.reader_qos.reliability = dds::Reliability::BestEffort;
    if (e.qos.durability == dds::Durability::Volatile) t.reader_qos.durability = dds::Durability::Volatile;
    events.push_back({Change::ReaderQos, index, e.qos});
  }
  return events;
}

CatalogTopic TopicCatalog::topic(std::uint32_t index) const {
  std::lock_guard lock(topics_mutex_);
  return topics_.at(index);
}

std::size_t TopicCatalog::size() const {
  std::lock_guard lock(topics_mutex_);
  return topics_.size();
}

}  // namespace chassis::service
