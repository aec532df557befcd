// The visibility planner: straight when nothing blocks, around every keep-out otherwise,
// within the polygon bound of the true shortest path.
#include "participants/lib/autopilot/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vlrr::autopilot {
namespace {

const Eigen::Vector3d kMin(-10, -10, 0), kMax(10, 10, 3);

bool path_clear(const std::vector<Eigen::Vector3d>& path, const std::vector<KeepOutCircle>& circles) {
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!segment_clear(path[i - 1].head<2>(), path[i].head<2>(), circles, 1e-6)) return false;
  return true;
}

// Shortest length around one circle between two points outside it (tangents + arc).
double geodesic_around(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const KeepOutCircle& k) {
  if (world::segment_point_distance_m(a, b, k.c_W) >= k.r_m) return (b - a).norm();
  const double da = (a - k.c_W).norm(), db = (b - k.c_W).norm();
  const double ta = std::sqrt(da * da - k.r_m * k.r_m), tb = std::sqrt(db * db - k.r_m * k.r_m);
  const double ang = std::acos(std::clamp((a - k.c_W).dot(b - k.c_W) / (da * db), -1.0, 1.0));
  const double arc = ang - std::acos(k.r_m / da) - std::acos(k.r_m / db);
  return ta + tb + k.r_m * arc;
}

TEST(Planner, GivenNoObstacleWhenPlannedThenStraightLine) {
  const auto path = VisibilityPlanner().plan({0, 0, 1}, {2, 1, 1}, {}, world::ArenaBox{kMin, kMax}, 0.0);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_EQ(path.back(), Eigen::Vector3d(2, 1, 1));
}

TEST(Planner, GivenObstacleBesideTheLineWhenPlannedThenStraightLine) {
  const std::vector<KeepOutCircle> c{{Eigen::Vector2d(1, 1), 0.5}};
  const auto path = VisibilityPlanner().plan({0, 0, 1}, {2, 0, 1}, c, world::ArenaBox{kMin, kMax}, 0.0);
  EXPECT_EQ(path.size(), 2u);
}

TEST(Planner, GivenBlockingCircleWhenPlannedThenDetourIsClearAndNearTheShortest) {
  const KeepOutCircle k{Eigen::Vector2d(0, 0), 0.5};
  const Eigen::Vector2d a(-2, 0), b(2, 0);
  const double L_star = geodesic_around(a, b, k);
  for (int sides : {8, 16, 32}) {
    PlannerParams p;
    p.polygon_sides = sides;
    const auto path = VisibilityPlanner(p).plan({-2, 0, 1}, {2, 0, 1}, {k}, world::ArenaBox{kMin, kMax}, 0.0);
    ASSERT_GE(path.size(), 3u) << sides;
    EXPECT_TRUE(path_clear(path, {k}));
    const double L = path_length(path);
    EXPECT_GE(L, L_star - 1e-9) << sides;
    EXPECT_LE(L, L_star / std::cos(M_PI / sides) + 1e-9) << sides;
  }
}

TEST(Planner, GivenCircleOffsetBelowTheLineWhenPlannedThenDetourGoesOverTheShorterSide) {
  const KeepOutCircle k{Eigen::Vector2d(0, -0.2), 0.5};
  const auto path = VisibilityPlanner().plan({-2, 0, 1}, {2, 0, 1}, {k}, world::ArenaBox{kMin, kMax}, 0.0);
  ASSERT_GE(path.size(), 3u);
  for (std::size_t i = 1; i + 1 < path.size(); ++i) EXPECT_GT(path[i].y(), 0.0);
}

TEST(Planner, GivenGoalInsideAKeepOutWhenPlannedThenPathStillEndsAtTheGoal) {
  const KeepOutCircle k{Eigen::Vector2d(0, 0), 0.5};
  const auto path = VisibilityPlanner().plan({-2, 0, 1}, {0.3, 0, 1}, {k}, world::ArenaBox{kMin, kMax}, 0.0);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.back(), Eigen::Vector3d(0.3, 0, 1));
}

TEST(Planner, GivenArenaWallBesideTheObstacleWhenPlannedThenDetourStaysInside) {
  const KeepOutCircle k{Eigen::Vector2d(0, 1.9), 0.5};
  const Eigen::Vector3d lo(-2.5, -2.5, 0), hi(2.5, 2.5, 3);
  const auto path = VisibilityPlanner().plan({-2, 2, 1}, {2, 2, 1}, {k}, world::ArenaBox{lo, hi}, 0.3);
  ASSERT_GE(path.size(), 3u);
  EXPECT_TRUE(path_clear(path, {k}));
  for (std::size_t i = 1; i + 1 < path.size(); ++i) EXPECT_LE(path[i].y(), 2.2 + 1e-9);
}

TEST(Planner, GivenRandomCirclesWhenPlannedThenEveryPathAvoidsEveryInflatedCircle) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-2.0, 2.0), rad(0.3, 0.6);
  int planned = 0;
  for (int k = 0; k < 300; ++k) {
    std::vector<KeepOutCircle> c;
    for (int i = 0; i < 3; ++i) c.push_back({Eigen::Vector2d(pos(rng), pos(rng)), rad(rng)});
    Eigen::Vector3d a(pos(rng), pos(rng), 1), b(pos(rng), pos(rng), 1);
    bool ends_free = true;
    for (const auto& ci : c)
      if ((a.head<2>() - ci.c_W).norm() < ci.r_m || (b.head<2>() - ci.c_W).norm() < ci.r_m) ends_free = false;
    if (!ends_free) continue;
    const auto path = VisibilityPlanner().plan(a, b, c, world::ArenaBox{}, 0.0);
    if (path.empty()) continue;  // walled in (circles overlapping the arena edge)
    ++planned;
    ASSERT_TRUE(path_clear(path, c)) << k;
    ASSERT_GE(path_length(path), (b - a).norm() - 1e-9);
  }
  EXPECT_GT(planned, 100);
}

}  // namespace
}  // namespace vlrr::autopilot
