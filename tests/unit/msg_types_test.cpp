// The generated message types behave as plain values.
#include <gtest/gtest.h>

#include <string>
#include <type_traits>
#include <vector>

#include "chassis/msg/types.hpp"

namespace chassis::msg {
namespace {

TEST(MsgTypes, MessagesAreTriviallyCopyable) {
  // The real-time loop copies messages; a copy must never allocate. Every
  // one of the stack's own topic types is a plain value (tools/idlgen.py
  // refuses sequences and unbounded strings in them); ROS types are not.
  std::size_t own = 0;
  for (const auto& t : kTopicTypes) {
    visit_topic_type(t.id, [&]<class T>() {
      if (TypeTraits<T>::ros_name.empty()) {
        EXPECT_TRUE(std::is_trivially_copyable_v<T>) << t.name;
        EXPECT_TRUE(TypeTraits<T>::stamped) << t.name;
        ++own;
      } else {
        EXPECT_FALSE(TypeTraits<T>::stamped) << t.name;
      }
    });
  }
  EXPECT_GE(own, 16u);
  static_assert(std::is_trivially_copyable_v<WheelState>);
  static_assert(!std::is_trivially_copyable_v<sensor_msgs::msg::JointState>);
}

TEST(MsgTypes, RosTypesCarryTheirDdsAndRosNames) {
  // The DDS type name is what ROS 2 puts on the wire (rmw's dds_ sub-module
  // and trailing underscore); C++ drops both, as rclcpp does.
  EXPECT_EQ(TypeTraits<geometry_msgs::msg::Twist>::name, "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(TypeTraits<geometry_msgs::msg::Twist>::ros_name, "geometry_msgs/msg/Twist");
  EXPECT_EQ(TypeTraits<nav_msgs::msg::Odometry>::name, "nav_msgs::msg::dds_::Odometry_");
  EXPECT_TRUE(TypeTraits<builtin_interfaces::msg::Time>::is_topic);
  EXPECT_EQ(TypeTraits<WheelState>::ros_name, "");
  // Constants of a ROS message are static members of its struct.
  EXPECT_EQ(diagnostic_msgs::msg::DiagnosticStatus::STALE, 3);
  // Field defaults of the ROS definitions: the identity rotation.
  EXPECT_EQ(geometry_msgs::msg::Quaternion{}.w, 1.0);
  EXPECT_EQ(geometry_msgs::msg::Quaternion{}.x, 0.0);
  // The ros2msg schema: own fields first, then each message used, after a
  // separator line, as rosbag2 writes it.
  const std::string_view text = TypeTraits<geometry_msgs::msg::TwistStamped>::ros2msg;
  EXPECT_EQ(text.substr(0, 49), "std_msgs/Header header\ngeometry_msgs/Twist twist\n");
  EXPECT_NE(text.find("\n" + std::string(80, '=') + "\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"),
            std::string_view::npos)
      << text;
  EXPECT_NE(TypeTraits<diagnostic_msgs::msg::DiagnosticStatus>::ros2msg.find("byte STALE=3\n"), std::string_view::npos);
  EXPECT_NE(TypeTraits<sensor_msgs::msg::JointState>::ros2msg.find("string[] name\nfloat64[] position\n"),
            std::string_view::npos);
}

TEST(MsgTypes, RosTypesHoldStringsAndSequences) {
  sensor_msgs::msg::JointState j;
  j.name = {"wheel_0", "wheel_1"};
  j.position = {1.0, 2.0};
  static_assert(std::is_same_v<decltype(j.name), std::vector<std::string>>);
  static_assert(is_sequence_v<decltype(j.position)> && !is_array_v<decltype(j.position)>);
  static_assert(is_string_v<std::string> && is_string_v<String<3>>);
  sensor_msgs::msg::JointState k = j;
  EXPECT_EQ(k, j);
  k.name[1] = "other";
  EXPECT_FALSE(k == j);
}

TEST(MsgTypes, BoundedStringTruncatesAndCompares) {
  String<4> s = "abcdef";
  EXPECT_EQ(s.view(), "abcd");
  EXPECT_EQ(s.size(), 4u);
  EXPECT_STREQ(s.c_str(), "abcd");
  s = "xy";
  EXPECT_EQ(s.view(), "xy");
  EXPECT_STREQ(s.c_str(), "xy");  // the old tail is cleared
  EXPECT_EQ(s, String<4>("xy"));
  EXPECT_FALSE(s == String<4>("xyz"));
}

TEST(MsgTypes, TraitsNameTheIdlTypes) {
  EXPECT_EQ(TypeTraits<WheelState>::name, "chassis::WheelState");
  EXPECT_TRUE(TypeTraits<WheelState>::is_topic);
  EXPECT_FALSE(TypeTraits<ChannelState>::is_topic);
  EXPECT_NE(TypeTraits<WheelState>::idl.find("struct WheelState"), std::string_view::npos);
  EXPECT_NE(TypeTraits<WheelState>::idl.find("struct MessageHeader"), std::string_view::npos);
  // Every topic type is listed once, in TypeId order.
  for (std::size_t i = 0; i < kTopicTypes.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(kTopicTypes[i].id), i);
  }
  static_assert(TopicType<EStop>);
  static_assert(!TopicType<ChannelState>);
}

TEST(MsgTypes, VisitorSeesEveryFieldInOrder) {
  WheelState w;
  std::string names;
  visit_fields(w, [&](std::string_view name, const auto&) { names += std::string(name) + ","; });
  EXPECT_EQ(names, "header,speed_radps,position_rad,current_a,temperature_c,status,fault_code,");
}

TEST(MsgTypes, EnumsNameTheirIdlValues) {
  EXPECT_EQ(to_string(DriveMode::Oblique), "MODE_OBLIQUE");
  EXPECT_EQ(static_cast<int>(DiagnosticLevel::Error), 3);
}

}  // namespace
}  // namespace chassis::msg
