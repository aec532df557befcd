#include "participants/lib/base/topics.hpp"

#include <gtest/gtest.h>

#include <set>

namespace vlrr::topics {
namespace {

TEST(Topics, GivenRegistryThenEveryNameIsUniqueAndUnderVlrr) {
  std::set<std::string> names;
  for (const auto& t : all()) {
    EXPECT_TRUE(names.insert(t.ros_name).second) << t.ros_name;
    // Everything under /vlrr/ but TF, which tf2 and rviz2 expect at /tf and /tf_static.
    if (t.ros_name != "/tf" && t.ros_name != "/tf_static") {
      EXPECT_EQ(t.ros_name.rfind("/vlrr/", 0), 0u) << t.ros_name;
    }
    EXPECT_FALSE(t.profile.empty());
    EXPECT_FALSE(t.writer.empty());
    EXPECT_GE(t.rate_hz, 0.0);
  }
  EXPECT_EQ(names.size(), 18u);
}

TEST(Topics, GivenRosNamesThenDdsNamesHaveRtPrefix) {
  EXPECT_EQ(dds_topic_name(odom().ros_name), "rt/vlrr/odom");
  EXPECT_EQ(ros_topic_name("rt/vlrr/odom"), "/vlrr/odom");
  EXPECT_EQ(ros_topic_name("ros_discovery_info"), "");
}

TEST(Topics, GivenRosTypesThenDdsTypeNamesFollowRmwConvention) {
  EXPECT_EQ(dds_type_name("nav_msgs/msg/Odometry"), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(ros_type_name("nav_msgs::msg::dds_::Odometry_"), "nav_msgs/msg/Odometry");
  EXPECT_EQ(ros_type_name("Odometry"), "");
  EXPECT_EQ(ros_type_name("a::dds_::"), "");
  for (const auto& t : all()) EXPECT_EQ(ros_type_name(dds_type_name(t.ros_type)), t.ros_type);
}

TEST(Topics, GivenNameWhenLookedUpThenFoundOrEmpty) {
  ASSERT_TRUE(find("/vlrr/odom"));
  EXPECT_EQ(find("/vlrr/odom")->ros_type, "nav_msgs/msg/Odometry");
  const auto pose = find("/vlrr/mocap/quad7/pose");
  ASSERT_TRUE(pose);
  EXPECT_EQ(pose->ros_type, "geometry_msgs/msg/PoseStamped");
  EXPECT_FALSE(find("/vlrr/mocap/a/b/pose"));
  EXPECT_FALSE(find("/vlrr/nothing"));
  EXPECT_FALSE(find(""));
}

TEST(Topics, GivenTableOfArchitectureThenWritersAndProfilesMatchIt) {
  EXPECT_EQ(control_approved().writer, "safety_monitor");
  EXPECT_EQ(control_proposed().writer, "nmpc");
  EXPECT_EQ(mission_plan().profile, "reliable_transient_local");
  EXPECT_EQ(odom().profile, "sensor_deadline");
}

}  // namespace
}  // namespace vlrr::topics
