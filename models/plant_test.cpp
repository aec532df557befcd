// The simulator's plant: drag, motor lag, noise, floor, collisions, determinism.
#include "models/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vlrr::models {
namespace {

const VehicleParams kVp{};

PlantParams ideal() {  // every effect off: the plant is the paper's model
  PlantParams p;
  p.drag_enabled = false;
  p.motor_lag_enabled = false;
  p.thrust_noise_enabled = false;
  return p;
}

State moving(double vx) {
  State x = hover_state(Eigen::Vector3d(0, 0, 1));
  x[kV + 0] = vx;
  return x;
}

TEST(Plant, GivenIdealPlantAtHoverWhenSteppedThenStateStaysStill) {
  Plant plant(ideal(), kVp, 1);
  plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(plant.step(hover_input(kVp), 0.01));
  EXPECT_LT((plant.state() - hover_state(Eigen::Vector3d(0, 0, 1))).norm(), 1e-10);
  EXPECT_NEAR(plant.time_s(), 1.0, 1e-12);
}

TEST(Plant, GivenDragWhenVehicleMovesThenItSlowsDownExponentially) {
  PlantParams p = ideal();
  p.drag_enabled = true;
  Plant with(p, kVp, 1), without(ideal(), kVp, 1);
  with.reset(moving(2.0));
  without.reset(moving(2.0));
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(with.step(hover_input(kVp), 0.01));
    ASSERT_TRUE(without.step(hover_input(kVp), 0.01));
  }
  EXPECT_NEAR(without.state()[kV + 0], 2.0, 1e-9);
  // v(t) = v0 exp(−d t / m)
  EXPECT_NEAR(with.state()[kV + 0], 2.0 * std::exp(-p.drag_coeff_N_per_mps[0] / kVp.mass_kg), 1e-5);
  EXPECT_LT(with.state()[kP + 0], without.state()[kP + 0]);
}

TEST(Plant, GivenAVehicleWhoseModelHasDragThenThePlantCountsOnlyItsOwnDrag) {
  // The controllers' drag model (VehicleParams) is not a second drag on the plant.
  VehicleParams modelled = kVp;
  modelled.drag_coeff_N_per_mps = {0.5, 0.5, 0.5};
  PlantParams p = ideal();
  p.drag_enabled = true;
  Plant a(p, kVp, 1), b(p, modelled, 1);
  a.reset(moving(2.0));
  b.reset(moving(2.0));
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(a.step(hover_input(kVp), 0.01));
    ASSERT_TRUE(b.step(hover_input(kVp), 0.01));
  }
  EXPECT_NEAR(b.state()[kV + 0], a.state()[kV + 0], 1e-12);
}

TEST(Plant, GivenMotorLagWhenCommandStepsThenThrustFollowsFirstOrderResponse) {
  PlantParams p = ideal();
  p.motor_lag_enabled = true;
  Plant plant(p, kVp, 1);
  plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  const Input h = hover_input(kVp);
  const Input cmd = h + Input::Constant(1.0);
  ASSERT_TRUE(plant.step(cmd, 0.005));
  EXPECT_LT(plant.motor_forces_N()[0], cmd[0] - 0.5);  // still far from the command
  for (int i = 1; i < 6; ++i) ASSERT_TRUE(plant.step(cmd, 0.005));  // t = tau = 0.03 s
  EXPECT_NEAR(plant.motor_forces_N()[0], h[0] + (1.0 - std::exp(-1.0)), 1e-6);
  // Without lag the force is there at once.
  Plant fast(ideal(), kVp, 1);
  fast.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  ASSERT_TRUE(fast.step(cmd, 0.005));
  EXPECT_DOUBLE_EQ(fast.motor_forces_N()[0], cmd[0]);
  EXPECT_GT(fast.state()[kV + 2], plant.state()[kV + 2] * 0.0);  // climbing
}

TEST(Plant, GivenMotorCommandBeyondLimitsWhenSteppedThenForcesSaturate) {
  Plant plant(ideal(), kVp, 1);
  plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  ASSERT_TRUE(plant.step(Input(100, -5, 2, 2), 0.01));
  EXPECT_DOUBLE_EQ(plant.motor_forces_N()[0], kVp.motor_force_max_N);
  EXPECT_DOUBLE_EQ(plant.motor_forces_N()[1], kVp.motor_force_min_N);
}

TEST(Plant, GivenVehicleOnFloorWithThrustBelowWeightWhenSteppedThenItRestsAtZ0) {
  Plant plant(PlantParams{}, kVp, 7);
  State x0 = hover_state();
  plant.reset(x0, Input::Zero());
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(plant.step(Input::Constant(1.0), 0.01));
  EXPECT_DOUBLE_EQ(plant.state()[kP + 2], 0.0);
  EXPECT_DOUBLE_EQ(plant.state()[kV + 2], 0.0);
  EXPECT_TRUE(plant.on_floor());
}

TEST(Plant, GivenFallingVehicleWhenItHitsTheFloorThenItNeverGoesBelowAndStops) {
  Plant plant(PlantParams{}, kVp, 7);
  plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  double lowest = 1.0;
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(plant.step(Input::Zero(), 0.01));
    lowest = std::min(lowest, plant.state()[kP + 2]);
  }
  EXPECT_GE(lowest, 0.0);
  EXPECT_DOUBLE_EQ(plant.state()[kP + 2], 0.0);
  EXPECT_DOUBLE_EQ(plant.state()[kV + 2], 0.0);
  EXPECT_TRUE(plant.on_floor());
}

TEST(Plant, GivenVehicleOnFloorWhenThrustExceedsWeightThenItTakesOff) {
  Plant plant(PlantParams{}, kVp, 7);
  plant.reset(hover_state(), Input::Zero());
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(plant.step(Input::Constant(1.2 * kVp.hover_force_N()), 0.01));
  EXPECT_GT(plant.state()[kP + 2], 0.3);
  EXPECT_FALSE(plant.on_floor());
}

TEST(Plant, GivenFlightIntoCylinderWhenSteppedThenCollisionIsCountedAndSimulationGoesOn) {
  Plant plant(ideal(), kVp, 1);
  plant.set_obstacles({{1.5, 0.0, 0.1, 2.0}, {1.5, 3.0, 0.1, 2.0}});
  plant.reset(moving(2.0));
  EXPECT_NEAR(plant.min_clearance_m(), 1.5 - 0.1 - 0.26, 1e-12);
  for (int i = 0; i < 150; ++i) ASSERT_TRUE(plant.step(hover_input(kVp), 0.01));  // passes x = 1.5 at t = 0.75
  EXPECT_EQ(plant.collisions(), 1);
  ASSERT_EQ(plant.collision_events().size(), 1u);
  EXPECT_EQ(plant.collision_events()[0].obstacle, 0);
  EXPECT_NEAR(plant.collision_events()[0].t_s, (1.5 - 0.36) / 2.0, 0.011);
  EXPECT_LT(plant.min_clearance_m(), -0.3);
  EXPECT_NEAR(plant.state()[kP + 0], 3.0, 1e-9);  // flew on through
  EXPECT_FALSE(plant.in_collision());
}

TEST(Plant, GivenFlightOverShortCylinderWhenSteppedThenNoCollision) {
  Plant plant(ideal(), kVp, 1);
  plant.set_obstacles({{1.5, 0.0, 0.1, 0.5}});
  plant.reset(moving(2.0));
  for (int i = 0; i < 150; ++i) ASSERT_TRUE(plant.step(hover_input(kVp), 0.01));
  EXPECT_EQ(plant.collisions(), 0);
  EXPECT_NEAR(plant.min_clearance_m(), 0.5, 1e-9);  // height above the top
  Plant empty(ideal(), kVp, 1);
  EXPECT_TRUE(std::isinf(empty.min_clearance_m()));
}

std::vector<State> fly(std::uint64_t seed) {
  Plant plant(PlantParams{}, kVp, seed);
  plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  std::vector<State> out;
  for (int i = 0; i < 50; ++i) {
    EXPECT_TRUE(plant.step(Input(2.0, 2.1, 1.9, 2.0), 0.01));
    out.push_back(plant.state());
  }
  return out;
}

TEST(Plant, GivenSameSeedWhenFlownTwiceThenTrajectoriesAreIdentical) {
  const auto a = fly(42), b = fly(42), c = fly(43);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "step " << i;
  EXPECT_NE(a.back(), c.back());
  // reset() reseeds: a second run on the same object repeats the first.
  Plant plant(PlantParams{}, kVp, 42);
  for (int run = 0; run < 2; ++run) {
    plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(plant.step(Input(2.0, 2.1, 1.9, 2.0), 0.01));
    EXPECT_EQ(plant.state(), a.back()) << "run " << run;
  }
}

TEST(Plant, GivenNonFiniteCommandOrBadDtWhenSteppedThenErrorAndStateUnchanged) {
  Plant plant(PlantParams{}, kVp, 1);
  plant.reset(hover_state(Eigen::Vector3d(0, 0, 1)));
  const State x0 = plant.state();
  EXPECT_FALSE(plant.step(Input::Constant(NAN), 0.01).ok);
  EXPECT_FALSE(plant.step(hover_input(kVp), 0.0).ok);
  EXPECT_EQ(plant.state(), x0);
  EXPECT_DOUBLE_EQ(plant.time_s(), 0.0);
}

}  // namespace
}  // namespace vlrr::models
