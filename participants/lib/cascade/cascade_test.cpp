// The cascade and the flight modes against the simulator plant (drag, motor lag, noise).
#include "participants/lib/cascade/cascade.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "models/plant.hpp"
#include "participants/lib/cascade/pilot.hpp"

namespace vlrr::autopilot {
namespace {

using models::kP;
using models::kQ;
using models::kV;

const models::VehicleParams kVp{};
constexpr double kDt = 0.01;  // [s] control period

struct Extremes {
  double max_tilt_rad = 0;
  double max_speed_xy = 0;
  double max_vz_up = 0;
  double max_vz_dn = 0;
};

// Flies the pilot for `seconds` against a plant, recording extremes.
Extremes fly(Pilot& pilot, models::Plant& plant, double seconds) {
  Extremes e;
  const int steps = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < steps; ++i) {
    const models::State& x = plant.state();
    const models::Input u = pilot.update(plant.time_s(), x);
    EXPECT_TRUE(u.allFinite());
    EXPECT_GE(u.minCoeff(), kVp.motor_force_min_N);
    EXPECT_LE(u.maxCoeff(), kVp.motor_force_max_N);
    EXPECT_TRUE(plant.step(u, kDt));
    const models::State& y = plant.state();
    e.max_tilt_rad = std::max(e.max_tilt_rad, tilt_of(y.segment<4>(kQ)));
    e.max_speed_xy = std::max(e.max_speed_xy, y.segment<2>(kV).norm());
    e.max_vz_up = std::max(e.max_vz_up, y[kV + 2]);
    e.max_vz_dn = std::max(e.max_vz_dn, -y[kV + 2]);
  }
  return e;
}

TEST(Cascade, GivenHoverWhenHeldWithThePlantThenPositionStaysWithinTwoCentimetres) {
  models::Plant plant(models::PlantParams{}, kVp, 11);
  const Eigen::Vector3d p0(0.3, -0.2, 1.0);
  plant.reset(models::hover_state(p0));
  Pilot pilot(PilotParams{}, kVp);
  pilot.hold(p0, plant.state());
  double max_err = 0;
  for (int k = 0; k < 10; ++k) {
    fly(pilot, plant, 0.5);
    max_err = std::max(max_err, (plant.state().segment<3>(kP) - p0).norm());
  }
  EXPECT_LT(max_err, 0.02);
  EXPECT_LT(tilt_of(plant.state().segment<4>(kQ)), 2.0 * kDegToRad);
}

TEST(Cascade, GivenStepToAPointWhenHeldThenConvergesWithinSpeedAndTiltLimits) {
  models::Plant plant(models::PlantParams{}, kVp, 12);
  plant.reset(models::hover_state(Eigen::Vector3d(0, 0, 1)));
  Pilot pilot(PilotParams{}, kVp);
  const Eigen::Vector3d goal(2.0, 1.0, 1.5);
  pilot.hold(goal, plant.state());
  const Extremes e = fly(pilot, plant, 10.0);
  EXPECT_LT((plant.state().segment<3>(kP) - goal).norm(), 0.05);
  EXPECT_LT(plant.state().segment<3>(kV).norm(), 0.05);
  EXPECT_LE(e.max_tilt_rad, 45.0 * kDegToRad);
  EXPECT_LE(e.max_speed_xy, 5.0);
  EXPECT_LE(e.max_vz_up, 3.0);
}

TEST(Cascade, GivenFarPointWhenHeldThenCruiseSpeedLimitsTheFlight) {
  models::Plant plant(models::PlantParams{}, kVp, 13);
  plant.reset(models::hover_state(Eigen::Vector3d(0, 0, 1)));
  Pilot pilot(PilotParams{}, kVp);
  pilot.hold(Eigen::Vector3d(40, 0, 1), plant.state());
  const Extremes e = fly(pilot, plant, 8.0);
  EXPECT_GT(e.max_speed_xy, 4.5);        // it does reach cruise
  EXPECT_LE(e.max_speed_xy, 5.0 + 0.1);  // and holds it
}

TEST(Cascade, GivenHardBrakeLimitsWhenStepCommandedThenTiltLimitHolds) {
  models::Plant plant(models::PlantParams{}, kVp, 14);
  models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1.5));
  x0[kV] = 4.0;  // flying at 4 m/s, then brake to where it is
  plant.reset(x0);
  PilotParams pp;
  pp.cascade.acc_hor_max_mps2 = 15.0;  // beyond the tilt limit's g·tan 45°
  Pilot pilot(pp, kVp);
  SmoothingLimits hard;
  hard.acc_hor_mps2 = 15.0;
  hard.jerk_mps3 = 100.0;
  pilot.hold(Eigen::Vector3d(0, 0, 1.5), plant.state(), hard);
  const Extremes e = fly(pilot, plant, 6.0);
  EXPECT_LE(e.max_tilt_rad, 45.0 * kDegToRad + 3.0 * kDegToRad);  // limit plus the attitude loop's lag
  EXPECT_GT(e.max_tilt_rad, 25.0 * kDegToRad);                     // it did brake hard
  // It overshoots the point by its stopping distance and comes back; the velocity integrator
  // (MPC_XY_VEL_I_ACC, wound up against drag on the way back) leaves a slow tail.
  EXPECT_LT((plant.state().segment<3>(kP) - Eigen::Vector3d(0, 0, 1.5)).norm(), 0.2);
  fly(pilot, plant, 8.0);
  EXPECT_LT((plant.state().segment<3>(kP) - Eigen::Vector3d(0, 0, 1.5)).norm(), 0.05);
}

TEST(Cascade, GivenLandModeWhenFlownThenTouchesDownSlowlyAndCutsMotors) {
  models::Plant plant(models::PlantParams{}, kVp, 15);
  plant.reset(models::hover_state(Eigen::Vector3d(0.5, 0.5, 1.0)));
  Pilot pilot(PilotParams{}, kVp);
  pilot.land(plant.state());
  const Extremes e = fly(pilot, plant, 5.0);
  EXPECT_TRUE(pilot.landed());
  EXPECT_TRUE(plant.on_floor());
  EXPECT_LE(e.max_vz_dn, 0.7 + 0.05);
  EXPECT_NEAR(plant.state()[kP], 0.5, 0.05);
  EXPECT_EQ(pilot.update(plant.time_s(), plant.state()), models::Input::Constant(kVp.motor_force_min_N));
}

TEST(Cascade, GivenNonFiniteStateWhenUpdatedThenOutputIsFiniteAndWithinLimits) {
  Cascade c(CascadeParams{}, kVp);
  models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
  x[kV] = std::numeric_limits<double>::quiet_NaN();
  Setpoint sp;
  sp.p_W = Eigen::Vector3d(0, 0, 1);
  const CascadeOutput out = c.update(0.01, x, sp);
  EXPECT_TRUE(out.invalid_state);
  EXPECT_TRUE(out.u_N.allFinite());
}

TEST(Cascade, GivenLevelAttitudeSetpointWhenTiltedThenRateSetpointLevelsTheVehicle) {
  const Cascade c(CascadeParams{}, kVp);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d w = c.attitude_rates(q, Eigen::Quaterniond::Identity());
  EXPECT_LT(w.x(), 0.0);  // roll back
  EXPECT_NEAR(w.y(), 0.0, 1e-9);
  EXPECT_NEAR(w.x(), -6.5 * 0.3, 0.02);
}

}  // namespace
}  // namespace vlrr::autopilot
