// Jerk-limited rest-to-rest legs: limits hold, the leg ends at rest at its end point.
#include "participants/lib/cascade/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vlrr::autopilot {
namespace {

TEST(Trajectory, GivenLongLegWhenProfiledThenCruiseReachedAndLimitsHold) {
  const auto prof = JerkLimitedProfile::rest_to_rest(20.0, 5.0, 3.0, 4.0);
  EXPECT_NEAR(prof.peak_speed_mps(), 5.0, 1e-12);
  double v_prev = 0, a_prev = 0;
  const double dt = 1e-3;
  for (double t = 0; t <= prof.duration_s() + 0.1; t += dt) {
    const ProfileSample s = prof.at(t);
    ASSERT_LE(s.v, 5.0 + 1e-9);
    ASSERT_LE(std::abs(s.a), 3.0 + 1e-9);
    ASSERT_LE(std::abs(s.a - a_prev), 4.0 * dt + 1e-9);  // jerk
    ASSERT_GE(s.v, -1e-12);
    v_prev = s.v;
    a_prev = s.a;
  }
  (void)v_prev;
  EXPECT_NEAR(prof.at(prof.duration_s()).s, 20.0, 1e-12);
  EXPECT_NEAR(prof.at(prof.duration_s() - 1e-9).s, 20.0, 1e-6);
}

TEST(Trajectory, GivenShortLegWhenProfiledThenPeakSpeedBelowCruiseAndEndsAtRest) {
  for (double L : {0.01, 0.3, 1.0, 3.0, 6.0}) {
    const auto prof = JerkLimitedProfile::rest_to_rest(L, 5.0, 3.0, 4.0);
    EXPECT_LE(prof.peak_speed_mps(), 5.0);
    const ProfileSample end = prof.at(prof.duration_s() - 1e-9);
    EXPECT_NEAR(end.s, L, 1e-6) << L;
    EXPECT_NEAR(end.v, 0.0, 1e-6) << L;
    EXPECT_NEAR(end.a, 0.0, 1e-6) << L;
    // The middle is the fastest point (symmetric profile).
    EXPECT_NEAR(prof.at(0.5 * prof.duration_s()).v, prof.peak_speed_mps(), 1e-6) << L;
  }
}

TEST(Trajectory, GivenZeroLengthLegWhenProfiledThenDurationZero) {
  const auto prof = JerkLimitedProfile::rest_to_rest(0.0, 5.0, 3.0, 4.0);
  EXPECT_EQ(prof.duration_s(), 0.0);
  EXPECT_EQ(prof.at(1.0).s, 0.0);
}

TEST(Trajectory, GivenClimbingLegWhenProfiledThenVerticalLimitsBoundTheComponents) {
  TrajectoryParams p;
  const StraightLeg leg(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0, 10), p);
  for (double t = 0; t < leg.duration_s(); t += 0.01) {
    const LegSample s = leg.at(t);
    ASSERT_LE(s.v_W.z(), p.z_vel_max_up_mps + 1e-9);
    ASSERT_LE(s.a_W.z(), p.acc_up_mps2 + 1e-9);
  }
  EXPECT_LT((leg.at(leg.duration_s()).p_W - Eigen::Vector3d(0.5, 0, 10)).norm(), 1e-9);
}

}  // namespace
}  // namespace vlrr::autopilot
