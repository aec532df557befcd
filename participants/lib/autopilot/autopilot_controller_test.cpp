// The autopilot baseline flies the paper's scenes in closed loop with the simulator plant.
#include "participants/lib/autopilot/autopilot_controller.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "models/plant.hpp"
#include "participants/lib/autopilot/test_support.hpp"

namespace vlrr::autopilot {
namespace {

using models::kP;

const models::VehicleParams kVp{};

struct Flight {
  double flight_s = -1;  // [s] until the last target was reached; -1 if not
  int reached = 0, total = 0, collisions = 0;
  double min_clearance_m = 0;
  double max_speed_mps = 0;
};

Flight fly_scene(const std::string& name, double t_max_s = 60.0) {
  const control::Mission mission = testing::mission_from_scene(load_scene(testing::scene_path(name)));
  const Scene scene = load_scene(testing::scene_path(name));
  models::Plant plant(models::PlantParams{}, kVp, 42);
  plant.set_obstacles(mission.obstacles);
  plant.reset(models::hover_state(Eigen::Vector3d(scene.start[0], scene.start[1], scene.start[2])));
  AutopilotController ctl(AutopilotParams{}, kVp);
  ctl.set_mission(mission, plant.state());
  Flight f;
  const double dt = 0.01;
  while (plant.time_s() < t_max_s) {
    const models::Input u = ctl.update(plant.time_s(), plant.state());
    EXPECT_TRUE(plant.step(u, dt));
    f.max_speed_mps = std::max(f.max_speed_mps, plant.state().segment<3>(models::kV).norm());
    if (ctl.sequencer().complete()) {
      f.flight_s = plant.time_s();
      break;
    }
  }
  f.reached = ctl.sequencer().reached();
  f.total = ctl.sequencer().total();
  f.collisions = plant.collisions();
  f.min_clearance_m = plant.min_clearance_m();
  std::printf("[autopilot] %s: flight %.2f s (acceptance 0.15 m), targets %d/%d, collisions %d, min clearance %.3f m, "
              "max speed %.2f m/s, %zu waypoints\n",
              name.c_str(), f.flight_s, f.reached, f.total, f.collisions, f.min_clearance_m, f.max_speed_mps,
              ctl.route().size());
  return f;
}

TEST(AutopilotController, GivenScene1WhenFlownWithThePlantThenEveryTargetReachedWithoutCollisionOrKeepOutEntry) {
  const Flight f = fly_scene("scene1");
  EXPECT_EQ(f.reached, f.total);
  EXPECT_EQ(f.total, 3);
  EXPECT_EQ(f.collisions, 0);
  // The safety monitor's keep-out is obstacle + vehicle radius + 0.05 m: never entered.
  EXPECT_GT(f.min_clearance_m, 0.05);
  EXPECT_GT(f.flight_s, 0.0);
  ::testing::Test::RecordProperty("flight_s", std::to_string(f.flight_s));
}

TEST(AutopilotController, GivenScene2WhenFlownWithThePlantThenEveryTargetReachedWithoutCollision) {
  const Flight f = fly_scene("scene2");
  EXPECT_EQ(f.reached, f.total);
  EXPECT_EQ(f.collisions, 0);
  EXPECT_GT(f.min_clearance_m, 0.05);
  ::testing::Test::RecordProperty("flight_s", std::to_string(f.flight_s));
}

TEST(AutopilotController, GivenScene1WhenRoutePlannedThenEveryLegAvoidsEveryInflatedCircle) {
  const control::Mission mission = testing::mission_from_scene(load_scene(testing::scene_path("scene1")));
  const PlannerParams planner;
  const auto route = plan_route(mission, mission.targets_W, Eigen::Vector3d(0, 0, 1), planner, kVp.radius_m);
  const auto circles = keep_out_circles(mission.obstacles, kVp.radius_m, planner.margin_m);
  Eigen::Vector2d from(0, 0);
  int targets = 0;
  for (const auto& wp : route) {
    EXPECT_TRUE(segment_clear(from, wp.p_W.head<2>(), circles, 1e-6));
    from = wp.p_W.head<2>();
    targets += wp.is_target ? 1 : 0;
  }
  EXPECT_EQ(targets, 3);
  EXPECT_GT(route.size(), 3u);  // scene 1 needs a detour
}

TEST(AutopilotController, GivenNonFiniteStateWhenUpdatedThenForcesFiniteAndWithinLimits) {
  AutopilotController ctl(AutopilotParams{}, kVp);
  models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
  ctl.set_mission(control::Mission{}, x);
  x[0] = std::numeric_limits<double>::infinity();
  const models::Input u = ctl.update(0.0, x);
  EXPECT_TRUE(u.allFinite());
  EXPECT_LE(u.maxCoeff(), kVp.motor_force_max_N);
  EXPECT_GE(u.minCoeff(), kVp.motor_force_min_N);
}

TEST(AutopilotController, GivenMissionWhenFlyingThenPredictedPathFollowsTheRoute) {
  const control::Mission mission = testing::mission_from_scene(load_scene(testing::scene_path("scene1")));
  AutopilotController ctl(AutopilotParams{}, kVp);
  const models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
  ctl.set_mission(mission, x);
  ctl.update(0.0, x);
  const auto path = ctl.predicted_path();
  ASSERT_GT(path.size(), 10u);
  EXPECT_LT((path.front().p_W - Eigen::Vector3d(0, 0, 1)).norm(), 1e-6);
  EXPECT_GT((path.back().p_W - path.front().p_W).norm(), 0.1);  // it goes somewhere
}

}  // namespace
}  // namespace vlrr::autopilot
