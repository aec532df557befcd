// The mixer inverts the paper's torque matrix and saturates roll/pitch > thrust > yaw.
#include "participants/lib/cascade/mixer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vlrr::autopilot {
namespace {

const models::VehicleParams kVp{};

TEST(Mixer, GivenFeasibleWrenchWhenMixedThenTorqueMatrixIsInvertedExactly) {
  const Mixer mixer(kVp);
  const double T = kVp.weight_N();
  const Eigen::Vector3d tau(0.05, -0.03, 0.01);
  const MixResult r = mixer.mix(T, tau);
  EXPECT_FALSE(r.saturated);
  EXPECT_NEAR(r.u_N.sum(), T, 1e-12);
  EXPECT_LT((kVp.torque_matrix() * r.u_N - tau).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(r.roll_pitch_scale, 1.0);
  EXPECT_DOUBLE_EQ(r.yaw_scale, 1.0);
}

TEST(Mixer, GivenHoverThrustWhenMixedThenFourEqualForces) {
  const MixResult r = Mixer(kVp).mix(kVp.weight_N(), Eigen::Vector3d::Zero());
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.u_N[i], kVp.hover_force_N(), 1e-12);
}

TEST(Mixer, GivenTooMuchYawWhenMixedThenThrustAndRollPitchKeptYawScaled) {
  const Mixer mixer(kVp);
  const double T = kVp.weight_N();
  const Eigen::Vector3d tau(0.1, 0.05, 1.0);  // 1 N·m yaw is far beyond k_t · range
  const MixResult r = mixer.mix(T, tau);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.thrust_N, T, 1e-9);
  EXPECT_NEAR(r.tau_B.x(), 0.1, 1e-9);
  EXPECT_NEAR(r.tau_B.y(), 0.05, 1e-9);
  EXPECT_GT(r.tau_B.z(), 0.0);
  EXPECT_LT(r.yaw_scale, 1.0);
  EXPECT_NEAR(r.tau_B.z(), r.yaw_scale * 1.0, 1e-9);
}

TEST(Mixer, GivenRollAtFullThrustWhenMixedThenThrustGivesWayToRoll) {
  const Mixer mixer(kVp);
  const double T = 4.0 * kVp.motor_force_max_N;  // full thrust, no headroom
  const Eigen::Vector3d tau(0.3, 0.0, 0.0);
  const MixResult r = mixer.mix(T, tau);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.tau_B.x(), 0.3, 1e-9);  // roll kept
  EXPECT_LT(r.thrust_N, T);             // thrust reduced just enough
  EXPECT_NEAR(r.u_N.maxCoeff(), kVp.motor_force_max_N, 1e-9);
}

TEST(Mixer, GivenRollBeyondMotorRangeWhenMixedThenScaledWithDirectionKept) {
  const Mixer mixer(kVp);
  const Eigen::Vector3d tau(5.0, 2.5, 0.0);  // impossible
  const MixResult r = mixer.mix(kVp.weight_N(), tau);
  EXPECT_LT(r.roll_pitch_scale, 1.0);
  EXPECT_NEAR(r.tau_B.x() / r.tau_B.y(), 2.0, 1e-9);
  EXPECT_NEAR(r.u_N.maxCoeff(), kVp.motor_force_max_N, 1e-9);
  EXPECT_NEAR(r.u_N.minCoeff(), kVp.motor_force_min_N, 1e-9);
}

TEST(Mixer, GivenNonFiniteRequestWhenMixedThenHoverForcesFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const MixResult r = Mixer(kVp).mix(nan, Eigen::Vector3d::Zero());
  EXPECT_TRUE(r.invalid_input);
  EXPECT_TRUE(r.u_N.allFinite());
  const MixResult r2 = Mixer(kVp).mix(1.0, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0));
  EXPECT_TRUE(r2.invalid_input);
}

TEST(Mixer, GivenRandomWrenchesWhenMixedThenForcesAlwaysWithinLimitsAndExactWhenFeasible) {
  const Mixer mixer(kVp);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> T(-5.0, 30.0), tq(-0.6, 0.6), ty(-0.1, 0.1);
  int exact = 0;
  for (int k = 0; k < 5000; ++k) {
    const double thrust = T(rng);
    const Eigen::Vector3d tau(tq(rng), tq(rng), ty(rng));
    const MixResult r = mixer.mix(thrust, tau);
    ASSERT_TRUE(r.u_N.allFinite());
    ASSERT_GE(r.u_N.minCoeff(), kVp.motor_force_min_N);
    ASSERT_LE(r.u_N.maxCoeff(), kVp.motor_force_max_N);
    const Eigen::Vector4d u_exact = mixer.allocation_inverse() * Eigen::Vector4d(thrust, tau.x(), tau.y(), tau.z());
    const bool feasible = u_exact.minCoeff() >= kVp.motor_force_min_N && u_exact.maxCoeff() <= kVp.motor_force_max_N;
    if (feasible) {
      ++exact;
      ASSERT_LT((r.u_N - u_exact).norm(), 1e-9);
    }
  }
  EXPECT_GT(exact, 100);
}

}  // namespace
}  // namespace vlrr::autopilot
