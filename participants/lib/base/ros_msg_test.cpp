// The ROS 2 .msg form generated from idl/ (ros_msg.hpp); Foxglove's own parser judges the
// same text in tests/npm (FoxgloveRosmsg).
#include "participants/lib/base/ros_msg.hpp"

#include <gtest/gtest.h>

#include <string>

namespace vlrr::idl {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

TEST(RosMsg, GivenDdsNamesThenMsgReferencesArePkgSlashName) {
  EXPECT_EQ(msg_reference("vlrr_msgs::msg::dds_::MissionPlan_"), "vlrr_msgs/MissionPlan");
  EXPECT_EQ(msg_reference("builtin_interfaces::msg::dds_::Time_"), "builtin_interfaces/Time");
  EXPECT_EQ(msg_reference("vlrr_msgs::msg::MissionPlan"), "");  // not the DDS form
  EXPECT_EQ(msg_reference("::msg::dds_::X_"), "");
}

TEST(RosMsg, GivenMissionPlanThenConstantsThenFieldsInIdlOrderWithRosTypes) {
  const std::string t = ros_msg_text(Schema::builtin(), "vlrr_msgs::msg::dds_::MissionPlan_");
  EXPECT_EQ(t.rfind("uint8 STATUS_OK=0\nuint8 STATUS_ERROR=1\n\nstring request_id\nbuiltin_interfaces/Time stamp\n", 0), 0u) << t;
  EXPECT_NE(t.find("uint8 status\n"), std::string::npos) << t;
  EXPECT_NE(t.find("float64 flight_altitude_m\n"), std::string::npos) << t;
  EXPECT_NE(t.find("vlrr_msgs/PlanPoint[] targets\n"), std::string::npos) << t;
}

TEST(RosMsg, GivenMotorCommandThenTheFixedArrayKeepsItsLength) {
  const std::string t = ros_msg_text(Schema::builtin(), "vlrr_msgs::msg::dds_::MotorCommand_");
  EXPECT_NE(t.find("float64[4] force_newton\n"), std::string::npos) << t;
}

TEST(RosMsg, GivenTheFullDefinitionThenEveryUsedTypeOnceAfterItsSeparator) {
  const std::string d = ros_msg_definition(Schema::builtin(), "vlrr_msgs::msg::dds_::MissionPlan_");
  const std::string sep = std::string(80, '=') + "\nMSG: ";
  EXPECT_EQ(count(d, sep + "builtin_interfaces/Time\n"), 1u) << d;
  EXPECT_EQ(count(d, sep + "vlrr_msgs/PlanPoint\n"), 1u) << d;
  EXPECT_EQ(count(d, sep + "geometry_msgs/Point\n"), 1u) << d;  // used by PlanPoint only
  EXPECT_EQ(count(d, sep), 3u) << d;
  EXPECT_EQ(d.rfind(ros_msg_text(Schema::builtin(), "vlrr_msgs::msg::dds_::MissionPlan_"), 0), 0u);
}

TEST(RosMsg, GivenEveryVlrrMsgsTypeThenEachHasAValidDefinition) {
  const auto types = package_types(Schema::builtin(), "vlrr_msgs");
  EXPECT_GE(types.size(), 7u);
  for (const auto& t : types) EXPECT_NO_THROW(ros_msg_definition(Schema::builtin(), t)) << t;
}

TEST(RosMsg, GivenANameRosRejectsThenAnErrorNamingTheField) {
  Schema s;
  s.parse("module p { module msg { module dds_ { struct A_ { double force_N; }; }; }; };", "a.idl");
  try {
    ros_msg_text(s, "p::msg::dds_::A_");
    FAIL() << "accepted force_N";
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("p::msg::dds_::A_.force_N: not a ROS 2 field name"), std::string::npos) << e.what();
  }
  Schema c;
  c.parse("module p { module msg { module A_Constants { const long lower = 1; }; module dds_ { struct A_ { long x; }; }; }; };",
          "c.idl");
  EXPECT_THROW(ros_msg_text(c, "p::msg::dds_::A_"), IdlError);
  EXPECT_THROW(ros_msg_text(c, "p::msg::dds_::Missing_"), IdlError);
}

}  // namespace
}  // namespace vlrr::idl
