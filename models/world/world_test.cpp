#include "models/world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlrr::world {
namespace {

const Obstacle kStand{1.0, 0.0, 0.10, 1.8};
constexpr double kVehicle = 0.26;

TEST(World, GivenObstacleThenKeepOutRadiusIsObstaclePlusVehiclePlusMargin) {
  EXPECT_DOUBLE_EQ(keep_out_radius_m(kStand, kVehicle, 0.0), 0.36);
  EXPECT_DOUBLE_EQ(keep_out_radius_m(kStand, kVehicle, 0.12), 0.48);
  // summed left to right, as every caller did: (r + vr) + m
  EXPECT_EQ(keep_out_radius_m(kStand, kVehicle, 0.05), (0.10 + 0.26) + 0.05);
}

TEST(World, GivenPointBelowTopThenClearanceIsHorizontalGap) {
  EXPECT_NEAR(clearance_m(kStand, {2.5, 0.0, 1.0}, kVehicle), 1.5 - 0.36, 1e-12);
  EXPECT_NEAR(clearance_m(kStand, {1.0, 0.2, 1.0}, kVehicle), 0.2 - 0.36, 1e-12);  // negative: in contact
}

TEST(World, GivenPointAboveTopThenClearanceIsLargerOfGapAndHeightAboveTop) {
  EXPECT_NEAR(clearance_m(kStand, {1.0, 0.0, 2.3}, kVehicle), 0.5, 1e-12);        // straight over: height above
  EXPECT_NEAR(clearance_m(kStand, {3.0, 0.0, 1.9}, kVehicle), 2.0 - 0.36, 1e-12);  // beside: the gap is larger
  // exactly at the top counts as above it (the plant's rule): over the axis, clearance 0
  EXPECT_EQ(clearance_m(kStand, {1.0, 0.0, 1.8}, kVehicle), 0.0);
}

TEST(World, GivenObstacleListThenClearanceIsSmallestAndInfiniteWhenEmpty) {
  const std::vector<Obstacle> two{kStand, {-1.0, 0.0, 0.20, 1.8}};
  EXPECT_NEAR(clearance_m(two, {-0.2, 0.0, 1.0}, kVehicle), 0.8 - 0.46, 1e-12);
  EXPECT_TRUE(std::isinf(clearance_m(std::vector<Obstacle>{}, {0, 0, 1}, kVehicle)));
}

TEST(World, GivenContactTestThenStrictInsideRadiusAndBelowTop) {
  EXPECT_TRUE(in_contact(kStand, {1.3, 0.0, 1.0}, kVehicle));
  EXPECT_FALSE(in_contact(kStand, {1.4, 0.0, 1.0}, kVehicle));   // 0.4 > 0.36
  EXPECT_FALSE(in_contact(kStand, {1.0, 0.0, 1.8}, kVehicle));   // at the top: not below it
  EXPECT_FALSE(in_contact(kStand, {1.0, 0.0, 2.0}, kVehicle));
  EXPECT_EQ(in_contact(kStand, {1.3, 0.0, 1.0}, kVehicle), clearance_m(kStand, {1.3, 0.0, 1.0}, kVehicle) < 0);
}

TEST(World, GivenSegmentThenDistanceIsToNearestPointOfIt) {
  EXPECT_NEAR(segment_point_distance_m({0, 0}, {2, 0}, {1, 0.5}), 0.5, 1e-12);
  EXPECT_NEAR(segment_point_distance_m({0, 0}, {2, 0}, {3, 0}), 1.0, 1e-12);   // past the end
  EXPECT_NEAR(segment_point_distance_m({1, 1}, {1, 1}, {1, 2}), 1.0, 1e-12);   // a point
}

TEST(World, GivenSegmentWhenPassingBesideOrOverThenKeepOutAsItsMarginSays) {
  // passes 0.40 m from the axis: inside with margin 0.05 (0.41), outside without (0.36)
  EXPECT_TRUE(segment_in_keep_out(kStand, {0.0, 0.40, 1.0}, {2.0, 0.40, 1.0}, kVehicle, 0.05));
  EXPECT_FALSE(segment_in_keep_out(kStand, {0.0, 0.40, 1.0}, {2.0, 0.40, 1.0}, kVehicle, 0.0));
  // over the top: both ends at or above top + margin
  EXPECT_FALSE(segment_in_keep_out(kStand, {0.0, 0.0, 1.85}, {2.0, 0.0, 1.9}, kVehicle, 0.05));
  EXPECT_TRUE(segment_in_keep_out(kStand, {0.0, 0.0, 1.84}, {2.0, 0.0, 1.9}, kVehicle, 0.05));
}

// The bound against the profile it bounds, integrated finely: hold, jerk ramp, constant
// deceleration, from slow (stops within the ramp) to fast.
TEST(World, GivenBrakeModelThenStopDistanceBoundsTheJerkLimitedStopAndIsTightAtSpeed) {
  const BrakeModel b;  // 12 m/s², 200 m/s³, 0.05 s, 0.12 s
  EXPECT_DOUBLE_EQ(b.lead_s(), 0.05 + 0.12 + 12.0 / 400.0);
  EXPECT_DOUBLE_EQ(b.stop_distance_m(0.0), 0.0);
  for (double v0 : {0.1, 0.5, 1.0, 2.0, 4.0, 6.0}) {
    double v = v0, x = 0.0, t = 0.0;
    const double dt = 1e-6;
    while (v > 0.0) {
      const double t0 = b.reaction_s + b.turn_s;
      const double a = t < t0 ? 0.0 : std::min(b.accel_mps2, b.jerk_mps3 * (t - t0));
      x += v * dt;
      v -= a * dt;
      t += dt;
    }
    EXPECT_GE(b.stop_distance_m(v0), x - 1e-5) << v0;
    if (v0 >= b.accel_mps2 * b.accel_mps2 / (2 * b.jerk_mps3)) {  // the ramp completes: less by a³/(24 j²)
      EXPECT_NEAR(b.stop_distance_m(v0) - x, std::pow(b.accel_mps2, 3) / (24 * b.jerk_mps3 * b.jerk_mps3), 1e-4) << v0;
    }
  }
}

TEST(World, GivenConfigCornersThenArenaBoxHoldsThem) {
  const ArenaBox b = arena_box({-1, -2, 0}, {1, 2, 3});
  EXPECT_EQ(b.min_W, Eigen::Vector3d(-1, -2, 0));
  EXPECT_EQ(b.max_W, Eigen::Vector3d(1, 2, 3));
  const ArenaBox d;
  EXPECT_EQ(d.min_W, Eigen::Vector3d(-2.5, -2.5, 0));
  EXPECT_EQ(d.max_W, Eigen::Vector3d(2.5, 2.5, 3));
}

}  // namespace
}  // namespace vlrr::world
