// The minimum-makespan allocation of targets to vehicles: the exact search against brute force
// over every split and order, the heuristic never better than the exact one and close to it,
// simple geometry where the answer is known, and bad tables refused with the entry named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <set>

#include "participants/lib/planner/allocation.hpp"

namespace vlrr::planner {
namespace {

struct P2 {
  double x, y;
};

// Straight-line times at 1 m/s between points in the plane.
AllocationProblem planar(const std::vector<P2>& starts, const std::vector<P2>& targets) {
  AllocationProblem p;
  auto d = [](P2 a, P2 b) { return std::hypot(a.x - b.x, a.y - b.y); };
  for (const auto& s : starts) {
    p.start_to_target_s.emplace_back();
    for (const auto& t : targets) p.start_to_target_s.back().push_back(d(s, t));
  }
  for (const auto& a : targets) {
    p.target_to_target_s.emplace_back();
    for (const auto& b : targets) p.target_to_target_s.back().push_back(d(a, b));
  }
  return p;
}

AllocationProblem random_problem(std::mt19937& rng, int vehicles, int targets) {
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<P2> s, t;
  for (int i = 0; i < vehicles; ++i) s.push_back({u(rng), u(rng)});
  for (int i = 0; i < targets; ++i) t.push_back({u(rng), u(rng)});
  return planar(s, t);
}

// Every assignment of targets to vehicles and every order within each route.
double brute_force_makespan(const AllocationProblem& p) {
  const std::size_t nv = p.start_to_target_s.size(), n = p.target_to_target_s.size();
  std::vector<std::size_t> owner(n, 0);
  double best = std::numeric_limits<double>::infinity();
  std::function<void(std::size_t)> assign = [&](std::size_t j) {
    if (j == n) {
      double m = 0;
      for (std::size_t v = 0; v < nv; ++v) {
        std::vector<int> mine;
        for (std::size_t k = 0; k < n; ++k)
          if (owner[k] == v) mine.push_back(static_cast<int>(k));
        double r = mine.empty() ? 0 : std::numeric_limits<double>::infinity();
        do r = std::min(r, route_time_s(p, v, mine));
        while (std::next_permutation(mine.begin(), mine.end()));
        m = std::max(m, r);
      }
      best = std::min(best, m);
      return;
    }
    for (std::size_t v = 0; v < nv; ++v) {
      owner[j] = v;
      assign(j + 1);
    }
  };
  assign(0);
  return best;
}

void expect_valid(const AllocationProblem& p, const Allocation& a) {
  const std::size_t n = p.target_to_target_s.size();
  ASSERT_EQ(a.routes.size(), p.start_to_target_s.size());
  std::multiset<int> seen;
  double m = 0;
  for (std::size_t v = 0; v < a.routes.size(); ++v) {
    for (int t : a.routes[v]) seen.insert(t);
    EXPECT_NEAR(a.route_s[v], route_time_s(p, v, a.routes[v]), 1e-9);
    m = std::max(m, a.route_s[v]);
  }
  EXPECT_EQ(seen.size(), n);
  for (std::size_t j = 0; j < n; ++j) EXPECT_EQ(seen.count(static_cast<int>(j)), 1u) << "target " << j;
  EXPECT_NEAR(a.makespan_s, m, 1e-9);
}

// GIVEN random tables of 1-3 vehicles and 1-6 targets THEN the exact search's makespan is the
// brute force's, and its routes cover every target once.
TEST(Allocation, GivenSmallRandomTablesThenExactEqualsBruteForce) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const int nv = 1 + trial % 3, n = 1 + trial % 6;
    const AllocationProblem p = random_problem(rng, nv, n);
    const Allocation a = allocate_min_makespan(p);
    EXPECT_TRUE(a.exact);
    expect_valid(p, a);
    EXPECT_NEAR(a.makespan_s, brute_force_makespan(p), 1e-9) << nv << " vehicles, " << n << " targets";
  }
}

// GIVEN two vehicles at opposite ends of a line of targets THEN each takes its own half (the
// makespan is half of what one vehicle would need), and a third, far-away vehicle gets none.
TEST(Allocation, GivenVehiclesAtBothEndsOfALineThenEachTakesItsHalf) {
  std::vector<P2> targets;
  for (int i = 1; i <= 6; ++i) targets.push_back({static_cast<double>(i), 0});
  const Allocation one = allocate_min_makespan(planar({{0, 0}}, targets));
  EXPECT_NEAR(one.makespan_s, 6.0, 1e-9);
  const AllocationProblem p = planar({{0, 0}, {7, 0}, {0, 100}}, targets);
  const Allocation two = allocate_min_makespan(p);
  expect_valid(p, two);
  EXPECT_NEAR(two.makespan_s, 3.0, 1e-9);
  EXPECT_EQ(two.routes[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(two.routes[1], (std::vector<int>{5, 4, 3}));
  EXPECT_TRUE(two.routes[2].empty());
  EXPECT_EQ(two.route_s[2], 0.0);
}

// GIVEN random tables of 2-4 vehicles and 7-10 targets THEN the heuristic (forced) is never
// below the exact minimum, and on average within 15 % of it.
TEST(Allocation, GivenRandomTablesThenTheHeuristicIsNeverBelowTheExactAndClose) {
  std::mt19937 rng(11);
  double ratio_sum = 0;
  int trials = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int nv = 2 + trial % 3, n = 7 + trial % 4;
    const AllocationProblem p = random_problem(rng, nv, n);
    const Allocation exact = allocate_min_makespan(p);
    const Allocation heur = allocate_min_makespan(p, 0);
    ASSERT_TRUE(exact.exact);
    ASSERT_FALSE(heur.exact);
    expect_valid(p, heur);
    EXPECT_GE(heur.makespan_s, exact.makespan_s - 1e-9);
    ratio_sum += heur.makespan_s / exact.makespan_s;
    ++trials;
  }
  EXPECT_LT(ratio_sum / trials, 1.15);
}

// GIVEN more targets than the exact limit THEN the heuristic answers, covering every target.
TEST(Allocation, GivenMoreTargetsThanTheExactLimitThenTheHeuristicAnswers) {
  std::mt19937 rng(3);
  const AllocationProblem p = random_problem(rng, 4, kExactTargets + 8);
  const Allocation a = allocate_min_makespan(p);
  EXPECT_FALSE(a.exact);
  expect_valid(p, a);
}

// GIVEN bad tables THEN std::invalid_argument naming the entry.
TEST(Allocation, GivenBadTablesThenRefusedNamingTheEntry) {
  AllocationProblem none;
  EXPECT_THROW(allocate_min_makespan(none), std::invalid_argument);
  AllocationProblem p = planar({{0, 0}}, {{1, 0}, {2, 0}});
  p.start_to_target_s[0].pop_back();
  try {
    allocate_min_makespan(p);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("start_to_target_s[0] has 1 entries for 2 targets"), std::string::npos) << e.what();
  }
  p = planar({{0, 0}}, {{1, 0}, {2, 0}});
  p.target_to_target_s[1][0] = std::nan("");
  try {
    allocate_min_makespan(p);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target_to_target_s[1][0]"), std::string::npos) << e.what();
  }
  const Allocation empty = allocate_min_makespan(planar({{0, 0}, {1, 1}}, {}));
  EXPECT_EQ(empty.makespan_s, 0.0);
  EXPECT_TRUE(empty.exact);
}

}  // namespace
}  // namespace vlrr::planner
