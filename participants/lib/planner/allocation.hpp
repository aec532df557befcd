// Who flies where (issue 22, part 2): the targets of a mission shared among vehicles so that
// the mission ends soonest, the minimum makespan (the last vehicle's last target), on a table
// of leg times: each vehicle's start to each target, and target to target (the planner's
// times, or a point mass's for ranking). Every target is visited by exactly one vehicle, in
// the order its route gives; a vehicle may get none.
//
// Exact up to kExactTargets targets: per vehicle, the best route over every subset of targets
// (Held-Karp, O(2^n n^2)), then the best split of the targets among the vehicles (a dynamic
// programme over subsets, O(V 3^n)): at 12 targets and 8 vehicles about 5 M steps. Beyond it
// (or with exact_limit lower) a heuristic takes over: cheapest insertion of each target into
// the route that ends soonest after it, then moves of single targets between and within routes
// while the makespan falls; `exact` says which one answered.
//
// Bad input (no vehicle, a table of the wrong shape, a negative or non-finite time) is a
// std::invalid_argument naming the entry.
#pragma once

#include <cstddef>
#include <vector>

namespace vlrr::planner {

constexpr int kExactTargets = 12;

struct AllocationProblem {
  std::vector<std::vector<double>> start_to_target_s;   // [vehicle][target]
  std::vector<std::vector<double>> target_to_target_s;  // [target][target]; the diagonal is unused
};

struct Allocation {
  std::vector<std::vector<int>> routes;  // per vehicle: the targets in visiting order
  std::vector<double> route_s;           // per vehicle: its route's time (0 without targets)
  double makespan_s = 0;                 // the longest route
  bool exact = false;                    // the proven minimum (false: the heuristic's)
};

Allocation allocate_min_makespan(const AllocationProblem& problem, int exact_limit = kExactTargets);

// The time of one vehicle's route on the table.
double route_time_s(const AllocationProblem& problem, std::size_t vehicle, const std::vector<int>& route);

}  // namespace vlrr::planner
