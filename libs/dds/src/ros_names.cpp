#include "chassis/dds/ros_names.hpp"

#include <stdexcept>

namespace chassis::dds {
namespace {

void check_ros_name(std::string_view full, std::string_view what) {
  auto bad = [&](const std::string& why) {
    throw std::invalid_argument(std::string(what) + " '" + std::string(full) + "': " + why);
  };
  if (full.empty() || full[0] != '/') bad("must start with '/'");
  if (full.size() > 1 && full.back() == '/') bad("must not end with '/'");
  bool part_start = true;
  for (std::size_t i = 1; i < full.size(); ++i) {
    const char c = full[i];
    if (c == '/') {
      if (part_start) bad("empty name part ('//')");
      part_start = true;
      continue;
    }
    const bool letter = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!letter && !digit) bad(std::string("character '") + c + "' is not allowed (letters, digits, '_', '/')");
    if (part_start && digit) bad("a name part must not start with a digit");
    part_start = false;
  }
}

}  // namespace

std::string resolve_ros_name(std::string_view ros_namespace, std::string_view name) {
  if (name.empty()) throw std::invalid_argument("empty ROS name");
  if (name[0] == '~') throw std::invalid_argument("ROS name '" + std::string(name) + "': private names are not supported");
  std::string full;
  if (name[0] == '/') {
    full = std::string(name);
  } else {
    std::string ns(ros_namespace);
    if (ns.empty() || ns[0] != '/') ns.insert(ns.begin(), '/');
    if (ns.size() > 1) check_ros_name(ns, "ROS namespace");
    full = (ns == "/" ? "" : ns) + "/" + std::string(name);
  }
  check_ros_name(full, "ROS name");
  return full;
}

std::string ros_topic_to_dds(std::string_view ros_topic) {
  check_ros_name(ros_topic, "ROS topic");
  return std::string(kRosTopicPrefix) + std::string(ros_topic);
}

std::optional<std::string> dds_topic_to_ros(std::string_view dds_topic) {
  if (dds_topic.size() <= kRosTopicPrefix.size() + 1 || dds_topic.substr(0, kRosTopicPrefix.size()) != kRosTopicPrefix ||
      dds_topic[kRosTopicPrefix.size()] != '/') {
    return std::nullopt;
  }
  return std::string(dds_topic.substr(kRosTopicPrefix.size()));
}

}  // namespace chassis::dds
