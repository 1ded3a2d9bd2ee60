// What the logger's commands share: topic filters with wildcards, the DDS
// QoS as MCAP channel metadata, and the channel metadata keys.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/dds/qos.hpp"
#include "chassis/mcap/mcap.hpp"

namespace chassis::logger {

// Glob match: '*' any run of characters (also '/'), '?' one character.
bool glob_match(std::string_view pattern, std::string_view text);

// Allow list (empty: everything) minus block list.
struct TopicFilter {
  std::vector<std::string> include;
  std::vector<std::string> exclude;
  [[nodiscard]] bool accepts(std::string_view topic) const;
};

// Splits "a,b,c" (a command-line list); empty items are dropped.
std::vector<std::string> split_list(std::string_view s);

// Channel metadata keys written by the recorder and read by the replayer.
inline constexpr std::string_view kMetaTypeName = "dds.type_name";
inline constexpr std::string_view kMetaReliability = "dds.reliability";   // reliable | best_effort
inline constexpr std::string_view kMetaDurability = "dds.durability";     // volatile | transient_local
inline constexpr std::string_view kMetaDepth = "dds.history_depth";
inline constexpr std::string_view kMetaDeadline = "dds.deadline_ns";      // 0: none
inline constexpr std::string_view kMetaLiveliness = "dds.liveliness_lease_ns";  // 0: infinite
inline constexpr std::string_view kMetaPartition = "dds.partition";
inline constexpr std::string_view kMetaQos = "dds.qos";                   // human-readable summary

// MCAP's ros2 profile: the channel of a ROS topic carries its writers' QoS
// as rosbag2 writes it (a YAML list of rmw QoS profiles).
inline constexpr std::string_view kMetaRosQos = "offered_qos_profiles";

void qos_to_metadata(const dds::Qos& q, mcap::KeyValues& out);
// The offered_qos_profiles text for one writer's QoS. History depth is not
// announced by discovery, so history is "unknown" (3) with depth 0, as
// rosbag2 records a discovered writer.
std::string ros2_qos_profiles(const dds::Qos& q);

// How a topic is named in a recording: a ROS topic (a ROS type on "rt/...")
// by its ROS name ("/odom"), as rosbag2 and Foxglove name it; everything
// else by its DDS name.
std::string recorded_topic_name(std::string_view dds_topic, bool ros_type);
// The inverse, for replay.
std::string dds_topic_of_recorded(std::string_view recorded_topic, bool ros_type);
// Throws std::runtime_error naming the key for a value it cannot read;
// nullopt when the channel carries no QoS at all (a file from another tool).
std::optional<dds::Qos> qos_from_metadata(const mcap::KeyValues& m);

// "12.3 MiB"
std::string human_bytes(double bytes);
// "2026-12-12T12:00:01.234567890Z"
std::string utc_time(std::int64_t ns);

}  // namespace chassis::logger
