// ROS 2 names on DDS (the mapping rmw_fastrtps and rmw_cyclonedds use): the
// ROS topic `/ns/cmd_vel` is the DDS topic `rt/ns/cmd_vel`. The type names
// need no mapping here: idl/ros/ declares the ROS types under their DDS
// names (`geometry_msgs::msg::dds_::Twist_`), and msg::TypeInfo::ros_name
// gives the ROS one (`geometry_msgs/msg/Twist`).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace chassis::dds {

inline constexpr std::string_view kRosTopicPrefix = "rt";

// A fully qualified ROS name from a namespace and a name: an absolute name
// ("/odom") stays as it is, a relative one ("odom") goes below the namespace
// ("/robot1" -> "/robot1/odom"; "" or "/" -> "/odom"). Throws
// std::invalid_argument for what ROS would refuse: empty parts, "//",
// characters other than letters, digits, '_' and '/', a part starting with a
// digit, a trailing '/', a private name ('~').
std::string resolve_ros_name(std::string_view ros_namespace, std::string_view name);

// "/ns/cmd_vel" -> "rt/ns/cmd_vel" (the name must be fully qualified).
std::string ros_topic_to_dds(std::string_view ros_topic);
// "rt/ns/cmd_vel" -> "/ns/cmd_vel"; nullopt for a topic outside ROS's prefix.
std::optional<std::string> dds_topic_to_ros(std::string_view dds_topic);

}  // namespace chassis::dds
