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

ChannelTable::ChannelTable(ChannelSettings settings) : s_(std::move(settings)) {
  rules_ = s_.rules;
  for (auto& r : default_rules()) rules_.push_back(std::move(r));
}

bool ChannelTable::accepts(std::string_view topic) const {
  return logger::TopicFilter{s_.include, s_.exclude}.accepts(topic);
}

QueuePolicy ChannelTable::policy_for(std::string_view topic, const dds::Qos& writer_qos) const {
  Priority p = writer_qos.reliability == dds::Reliability::BestEffort ? Priority::State : Priority::Bulk;
  for (const auto& r : rules_) {
    if (logger::glob_match(r.pattern, topic)) {
      p = r.priority;
      break;
    }
  }
  const auto i = static_cast<int>(p);
  return {p, s_.depth[i], s_.max_age_ns[i]};
}

std::vector<ChannelTable::Change> ChannelTable::apply(service::TopicCatalog::Change change, std::uint32_t index,
                                                      const service::CatalogTopic& topic) {
  using C = service::TopicCatalog::Change;
  std::vector<Change> out;
  const std::uint32_t id = index + 1;
  if (topic.schema.encoding.empty()) {
    skipped_.insert(topic.topic + " (" + topic.type_name + ")");
    return out;
  }
  auto it = known_.find(id);
  if (it == known_.end()) {
    ChannelInfo c;
    c.id = id;
    c.topic = topic.topic;
    c.type_name = topic.type_name;
    c.schema_name = std::string(topic.schema.name);
    c.schema = std::string(topic.schema.text);
    c.schema_encoding = std::string(topic.schema.encoding);
    c.policy = policy_for(topic.topic, topic.writer_qos);
    it = known_.emplace(id, std::move(c)).first;
  }
  it->second.reader_qos = topic.reader_qos;
  switch (change) {
    case C::Added:
    case C::WritersBack:
      if (live_.insert(id).second) out.push_back({Change::Kind::Added, it->second});
      break;
    case C::WritersGone:
      if (live_.erase(id) > 0) out.push_back({Change::Kind::Removed, it->second});
      break;
    case C::ReaderQos:
      if (live_.contains(id)) out.push_back({Change::Kind::ReaderChanged, it->second});
      break;
  }
  return out;
}

std::optional<ChannelInfo> ChannelTable::find(std::uint32_t id) const {
  if (!live_.contains(id)) return std::nullopt;
  return known_.at(id);
}

}  // namespace chassis::bridge
