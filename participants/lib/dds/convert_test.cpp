#include "participants/lib/dds/convert.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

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
TEST(Convert, GivenPlannedTrajectoryThenItRoundTripsAndBadMessagesAreRefusedWithAReason) {
  control::PlannedTrajectory t;
  t.id = 7;
  t.planned_s = 1.25;
  for (int k = 0; k < 3; ++k) {
    models::State x = models::hover_state(Eigen::Vector3d(0.1 * k, -0.2, 1.0));
    x[models::kV] = 0.5 * k;
    x[models::kW + 2] = 0.3;
    t.t_s.push_back(0.01 * k);
    t.x.push_back(x);
    t.u.push_back(models::Input(1.0 + k, 2.0, 3.0, 4.0));
  }
  const auto m = convert::to_trajectory(t, 1500000000LL, "req-1");
  EXPECT_EQ(m.plan_id(), "req-1");
  ASSERT_EQ(m.points().size(), 3u);
  const control::PlannedTrajectory back = convert::from_trajectory(m);
  ASSERT_TRUE(back.ok) << back.status;
  EXPECT_EQ(back.id, 7u);
  EXPECT_DOUBLE_EQ(back.planned_s, 1.25);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.t_s[i], t.t_s[i]);
    EXPECT_EQ(back.x[i], t.x[i]);
    EXPECT_EQ(back.u[i], t.u[i]);
  }

  auto bad = m;
  bad.points()[2].time_from_start_s(0.005);
  const auto r1 = convert::from_trajectory(bad);
  EXPECT_FALSE(r1.ok);
  EXPECT_NE(r1.status.find("point 2"), std::string::npos) << r1.status;
  EXPECT_TRUE(r1.t_s.empty());
  bad = m;
  bad.points()[1].orientation({std::nan(""), 0, 0, 0});
  EXPECT_FALSE(convert::from_trajectory(bad).ok);

  control::PlannedTrajectory none;
  none.ok = false;
  none.status = "target 2 inside a keep-out";
  const auto r2 = convert::from_trajectory(convert::to_trajectory(none, 0, "req-2"));
  EXPECT_FALSE(r2.ok);
  EXPECT_EQ(r2.status, "target 2 inside a keep-out");
}

}  // namespace vlrr::convert
