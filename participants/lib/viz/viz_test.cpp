#include "participants/lib/viz/viz.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace vlrr::viz {
namespace {

StampedPose at(double x, double y, double z) {
  StampedPose p;
  p.p_W = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(VizTrail, GivenPosesCloserThanSpacingThenOnlyDistantOnesAreKept) {
  Trail t({0.1, 100});
  EXPECT_TRUE(t.add(at(0, 0, 1)));
  EXPECT_FALSE(t.add(at(0.05, 0, 1)));
  EXPECT_TRUE(t.add(at(0.11, 0, 1)));
  EXPECT_EQ(t.poses().size(), 2u);
}

TEST(VizTrail, GivenMoreThanMaxPosesThenOldestAreDropped) {
  Trail t({0.0, 3});
  for (int i = 0; i < 5; ++i) t.add(at(i, 0, 0));
  ASSERT_EQ(t.poses().size(), 3u);
  EXPECT_DOUBLE_EQ(t.poses().front().p_W.x(), 2.0);
  EXPECT_DOUBLE_EQ(t.poses().back().p_W.x(), 4.0);
}

TEST(VizTrail, GivenNonFinitePoseThenRefusedAndCounted) {
  Trail t({0.0, 10});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(t.add(at(nan, 0, 0)));
  StampedPose q = at(0, 0, 0);
  q.q_WB.w() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(t.add(q));
  EXPECT_TRUE(t.poses().empty());
  EXPECT_EQ(t.refused(), 2u);
}

// GIVEN a nadir camera WHEN yaw is 0 THEN it looks down, image right is +x, image up is +y.
TEST(VizCamera, GivenNadirCameraThenOpticalAxisPointsDownAndImageUpIsWorldY) {
  const auto T = camera_pose_W(0.5, -0.25, 3.0, 0.0, 0.0);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.5, -0.25, 3.0)));
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(T.linear().col(0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE((-T.linear().col(1)).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
}

TEST(VizCamera, GivenYawAndTiltThenAxesTurnAsSpecified) {
  const auto T = camera_pose_W(0, 0, 2.0, 90.0, 0.0);
  EXPECT_TRUE(T.linear().col(0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));  // image right = world +y
  const auto S = camera_pose_W(0, 0, 2.0, 0.0, 30.0);
  // Tilted toward the image top (+y): the axis gains a +y component and stays below the horizon.
  EXPECT_NEAR(S.linear().col(2).y(), std::sin(30.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR(S.linear().col(2).z(), -std::cos(30.0 * M_PI / 180.0), 1e-12);
}

}  // namespace
}  // namespace vlrr::viz
