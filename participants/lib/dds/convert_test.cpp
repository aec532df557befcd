#include "participants/lib/dds/convert.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace vlrr::convert {
namespace {

TEST(Convert, GivenStampsThenTimeRoundTripsIncludingNegative) {
  for (int64_t ns : {0LL, 1LL, 999999999LL, 1000000000LL, 1765600000123456789LL, -1LL, -1500000000LL}) {
    const auto t = to_time(ns);
    EXPECT_LT(t.nanosec(), 1000000000u);
    EXPECT_EQ(from_time(t), ns);
  }
}

TEST(Convert, GivenTiltedMovingStateThenOdometryTwistIsInBodyFrameAndRoundTrips) {
  models::State x = models::hover_state({1, 2, 3});
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  x.segment<4>(models::kQ) << q.w(), q.x(), q.y(), q.z();
  x.segment<3>(models::kV) << 1.0, -0.5, 0.25;
  x.segment<3>(models::kW) << 0.1, 0.2, 0.3;
  const auto m = to_odometry(x, 42);
  EXPECT_EQ(m.header().frame_id(), "world");
  EXPECT_EQ(m.child_frame_id(), "base_link");
  const Eigen::Vector3d v_B = q.conjugate() * Eigen::Vector3d(1.0, -0.5, 0.25);
  EXPECT_NEAR(m.twist().twist().linear().x(), v_B.x(), 1e-12);
  EXPECT_NEAR(m.pose().pose().orientation().w(), q.w(), 1e-12);
  const models::State back = from_odometry(m);
  EXPECT_LT((back - x).norm(), 1e-12);
}

TEST(Convert, GivenZeroQuaternionThenStateCarriesNaNNotGarbage) {
  nav_msgs::msg::dds_::Odometry_ m;  // all zero, orientation too
  const models::State x = from_odometry(m);
  EXPECT_TRUE(std::isnan(x[models::kQ]));
}

TEST(Convert, GivenPlanThenMissionTargetsAtFlightAltitude) {
  vlrr_msgs::msg::dds_::MissionPlan_ plan;
  plan.request_id("r");
  plan.flight_altitude_m(1.2);
  vlrr_msgs::msg::dds_::PlanPoint_ t;
  t.position().x(1.0);
  t.position().y(-1.0);
  plan.targets().push_back(t);
  vlrr_msgs::msg::dds_::PlanPoint_ o;
  o.position().x(0.5);
  o.radius_m(0.1);
  o.height_m(1.8);
  plan.obstacles().push_back(o);
  const auto m = to_mission(plan, world::arena_box({-2, -2, 0}, {2, 2, 3}));
  ASSERT_EQ(m.targets_W.size(), 1u);
  EXPECT_DOUBLE_EQ(m.targets_W[0].z(), 1.2);
  ASSERT_EQ(m.obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(m.obstacles[0].radius_m, 0.1);
  EXPECT_EQ(m.request_id, "r");
}

TEST(Convert, GivenMotorCommandThenForcesRoundTrip) {
  const models::Input u(1, 2, 3, 4);
  const auto m = to_motor_command(u, 5, 6, "nmpc");
  EXPECT_EQ(m.seq(), 6u);
  EXPECT_EQ(m.source(), "nmpc");
  EXPECT_EQ(from_motor_command(m), u);
}

}  // namespace
}  // namespace vlrr::convert
