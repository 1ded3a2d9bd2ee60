#include "channels.hpp"

#include <algorithm>

#include "chassis/msg/types.hpp"
#include "chassis/service/topics.hpp"
#include "common.hpp"  // services/logger: glob_match, TopicFilter

namespace chassis::bridge {

std::vector<PriorityRule> default_rules() {
  std::vector<PriorityRule> r;
  auto add = [&](std::string_view topic, Priority p) { r.push_back({std::string(topic), p}); };
  add(topics::estop.name, Priority::Safety);
  add(topics::diagnostics.name, Priority::Events);
  add("chassis/health/*", Priority::Events);
  add("chassis/recorder/*", Priority::Events);
  add("chassis/replay/*", Priority::Events);
  add(topics::operator_input.name, Priority::Commands);
  add(topics::body_setpoint.name, Priority::Commands);
  add(topics::wheel_targets.name, Priority::Commands);
  add(topics::motor_commands.name, Priority::Commands);
  add(topics::wheel_state.name, Priority::State);
  add(topics::odometry.name, Priority::State);
  add(topics::controller_state.name, Priority::State);
  add(topics::loop_stats.name, Priority::State);
  add(topics::true_pose.name, Priority::State);
  return r;
}

dds::Qos reader_qos_for(const dds::Qos& w) {
  dds::Qos q;
  q.reliability = w.reliability;
  q.durability = w.durability;
  q.depth = std::max(w.depth, 16);
  return q;
}

bool weaken_to_match(dds::Qos& r, const dds::Qos& w) {
  bool changed = false;
  if (r.reliability == dds::Reliability::Reliable && w.reliability != dds::Reliability::Reliable) {
    r.reliability = dds::Reliability::BestEffort;
    changed = true;
  }
  if (r.durability == dds::Durability::TransientLocal && w.durability != dds::Durability::TransientLocal) {
    r.durability = dds::Durability::Volatile;
    changed = true;
  }
  return changed;
}

ChannelTable::ChannelTable(ChannelSettings settings) : s_(std::move(settings)) {
  rules_ = s_.rules;
  for (auto& r : default_rules()) rules_.push_back(std::move(r));
}

QueuePolicy ChannelTable::policy_for(std::string_view topic, const dds::Qos& writer_qos) const {
  Priority p = writer_qos.reliability == dds::Reliability::BestEffort ? Priority::State : Priority::Bulk;
  for (const auto& r : rules_) {
    if (logger::glob_match(r.pattern, topic)) {
      p = r.priority;
      break;
    }
  }
  return {p, s_.depth[static_cast<int>(p)], s_.max_age_ns[static_cast<int>(p)]};
}

std::vector<ChannelTable::Change> ChannelTable::apply(const dds::DiscoveredEndpoint& e) {
  std::vector<Change> out;
  if (e.kind != dds::DiscoveredEndpoint::Kind::Writer) return out;

  if (!e.alive) {
    const auto w = writer_channel_.find(e.guid);
    if (w == writer_channel_.end()) return out;
    const auto it = channels_.find(w->second);
    writer_channel_.erase(w);
    if (it == channels_.end()) return out;
    it->second.writers.erase(e.guid);
    if (it->second.writers.empty()) {
      out.push_back({Change::Kind::Removed, it->second.info});
      channels_.erase(it);
    }
    return out;
  }

  const bool same_partition =
      s_.partition.empty()
          ? (e.partitions.empty() || std::find(e.partitions.begin(), e.partitions.end(), "") != e.partitions.end())
          : std::find(e.partitions.begin(), e.partitions.end(), s_.partition) != e.partitions.end();
  if (!same_partition) return out;
  if (!logger::TopicFilter{s_.include, s_.exclude}.accepts(e.topic)) return out;

  std::string_view schema;
  for (const auto& t : msg::kTopicTypes) {
    if (t.name == e.type_name) schema = t.idl;
  }
  if (schema.empty()) {
    skipped_.insert(e.topic + " (" + e.type_name + ")");
    return out;
  }

  const std::string key = e.topic + "\n" + e.type_name;
  auto [id_it, fresh] = ids_.try_emplace(key, next_id_);
  if (fresh) ++next_id_;
  const std::uint32_t id = id_it->second;
  writer_channel_[e.guid] = id;

  auto it = channels_.find(id);
  if (it == channels_.end()) {
    Entry entry;
    entry.info.id = id;
    entry.info.topic = e.topic;
    entry.info.type_name = e.type_name;
    entry.info.schema = std::string(schema);
    entry.info.writer_qos = e.qos;
    entry.info.reader_qos = reader_qos_for(e.qos);
    entry.info.policy = policy_for(e.topic, e.qos);
    entry.writers.insert(e.guid);
    it = channels_.emplace(id, std::move(entry)).first;
    out.push_back({Change::Kind::Added, it->second.info});
    return out;
  }
  it->second.writers.insert(e.guid);
  if (weaken_to_match(it->second.info.reader_qos, e.qos)) out.push_back({Change::Kind::ReaderChanged, it->second.info});
  return out;
}

std::vector<ChannelInfo> ChannelTable::live() const {
  std::vector<ChannelInfo> out;
  out.reserve(channels_.size());
  for (const auto& [id, e] : channels_) out.push_back(e.info);
  return out;
}

std::optional<ChannelInfo> ChannelTable::find(std::uint32_t id) const {
  const auto it = channels_.find(id);
  if (it == channels_.end()) return std::nullopt;
  return it->second.info;
}

}  // namespace chassis::bridge
