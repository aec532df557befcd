#include "participants/lib/control/control.hpp"

#include <gtest/gtest.h>

namespace vlrr::control {
namespace {

TEST(TargetSequencer, GivenTargetsInOrderWhenVehicleArrivesThenAdvancesAndHoldsOverLast) {
  TargetSequencer s({0.15, "given"});
  s.set_mission({{1, 0, 1}, {2, 0, 1}}, {0, 0, 1});
  ASSERT_NE(s.current(), nullptr);
  EXPECT_EQ(s.current()->x(), 1.0);
  EXPECT_FALSE(s.update({0.5, 0, 1}));
  EXPECT_TRUE(s.update({1.1, 0.05, 1}));  // within 0.15
  EXPECT_EQ(s.reached(), 1);
  EXPECT_EQ(s.current()->x(), 2.0);
  EXPECT_EQ(s.next(), nullptr);
  EXPECT_TRUE(s.update({2.0, 0.1, 1.05}));
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.current()->x(), 2.0);  // holds over the last
  EXPECT_EQ(s.current_index(), 1);
}

TEST(TargetSequencer, GivenNoTargetsThenNothingCurrentAndNotComplete) {
  TargetSequencer s;
  s.set_mission({}, {0, 0, 1});
  EXPECT_EQ(s.current(), nullptr);
  EXPECT_FALSE(s.complete());
  EXPECT_EQ(s.current_index(), -1);
  EXPECT_FALSE(s.update({0, 0, 1}));
}

TEST(TargetSequencer, GivenShortestOrderThenTourIsNoLongerThanGiven) {
  const std::vector<Eigen::Vector3d> t = {{3, 0, 1}, {-1, 0, 1}, {1, 0, 1}};
  TargetSequencer s({0.15, "shortest"});
  s.set_mission(t, {0, 0, 1});
  ASSERT_EQ(s.ordered().size(), 3u);
  EXPECT_EQ(s.ordered()[0].x(), -1.0);  // the unique shortest: -1, 1, 3 (length 5)
  EXPECT_EQ(s.ordered()[1].x(), 1.0);
  EXPECT_EQ(s.ordered()[2].x(), 3.0);
  EXPECT_EQ(s.current_index(), 1);  // index in the mission's own list
  EXPECT_NEAR(tour_length({0, 0, 1}, t, {0, 1, 2}), 9.0, 1e-9);
  EXPECT_NEAR(tour_length({0, 0, 1}, t, shortest_order({0, 0, 1}, t)), 5.0, 1e-9);
}

TEST(TargetSequencer, GivenManyTargetsThenHeuristicVisitsEachOnce) {
  std::vector<Eigen::Vector3d> t;
  for (int i = 0; i < 12; ++i) t.emplace_back(std::cos(i * 2.0), std::sin(i * 3.0), 1.0);
  auto order = shortest_order({0, 0, 1}, t);
  std::sort(order.begin(), order.end());
  for (int i = 0; i < 12; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
}

}  // namespace
}  // namespace vlrr::control
