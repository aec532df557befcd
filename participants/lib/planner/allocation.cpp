#include "participants/lib/planner/allocation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace vlrr::planner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void check(const AllocationProblem& p) {
  const std::size_t v = p.start_to_target_s.size(), n = p.target_to_target_s.size();
  if (v == 0) throw std::invalid_argument("allocation: no vehicle");
  for (std::size_t i = 0; i < v; ++i) {
    if (p.start_to_target_s[i].size() != n)
      throw std::invalid_argument("allocation: start_to_target_s[" + std::to_string(i) + "] has " +
                                  std::to_string(p.start_to_target_s[i].size()) + " entries for " + std::to_string(n) +
                                  " targets");
    for (std::size_t j = 0; j < n; ++j)
      if (!std::isfinite(p.start_to_target_s[i][j]) || p.start_to_target_s[i][j] < 0)
        throw std::invalid_argument("allocation: start_to_target_s[" + std::to_string(i) + "][" + std::to_string(j) +
                                    "] is not a time >= 0");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (p.target_to_target_s[i].size() != n)
      throw std::invalid_argument("allocation: target_to_target_s[" + std::to_string(i) + "] has " +
                                  std::to_string(p.target_to_target_s[i].size()) + " entries for " + std::to_string(n) +
                                  " targets");
    for (std::size_t j = 0; j < n; ++j)
      if (i != j && (!std::isfinite(p.target_to_target_s[i][j]) || p.target_to_target_s[i][j] < 0))
        throw std::invalid_argument("allocation: target_to_target_s[" + std::to_string(i) + "][" + std::to_string(j) +
                                    "] is not a time >= 0");
  }
}

Allocation finish(const AllocationProblem& p, std::vector<std::vector<int>> routes, bool exact) {
  Allocation a;
  a.exact = exact;
  a.routes = std::move(routes);
  for (std::size_t v = 0; v < a.routes.size(); ++v) {
    a.route_s.push_back(route_time_s(p, v, a.routes[v]));
    a.makespan_s = std::max(a.makespan_s, a.route_s.back());
  }
  return a;
}

// Held-Karp per vehicle, then the best split of the targets among the vehicles.
Allocation exact_allocation(const AllocationProblem& p) {
  const std::size_t nv = p.start_to_target_s.size(), n = p.target_to_target_s.size();
  const std::size_t full = std::size_t{1} << n;
  // best[v][S]: vehicle v's fastest route through exactly the targets S; last[v][S]: its end.
  std::vector<std::vector<double>> best(nv, std::vector<double>(full, kInf));
  std::vector<std::vector<int>> best_end(nv, std::vector<int>(full, -1));
  std::vector<std::vector<std::vector<double>>> dp(nv);  // [v][S][j]: ending at j
  std::vector<std::vector<std::vector<int>>> pred(nv);   // [v][S][j]: the target before j (-1: the start)
  for (std::size_t v = 0; v < nv; ++v) {
    dp[v].assign(full, std::vector<double>(n, kInf));
    pred[v].assign(full, std::vector<int>(n, -1));
    best[v][0] = 0;
    for (std::size_t j = 0; j < n; ++j) dp[v][std::size_t{1} << j][j] = p.start_to_target_s[v][j];
    for (std::size_t s = 1; s < full; ++s) {
      for (std::size_t j = 0; j < n; ++j) {
        if (!(s >> j & 1) || dp[v][s][j] == kInf) continue;
        if (dp[v][s][j] < best[v][s]) {
          best[v][s] = dp[v][s][j];
          best_end[v][s] = static_cast<int>(j);
        }
        for (std::size_t k = 0; k < n; ++k) {
          if (s >> k & 1) continue;
          const std::size_t t = s | (std::size_t{1} << k);
          const double d = dp[v][s][j] + p.target_to_target_s[j][k];
          if (d < dp[v][t][k]) {
            dp[v][t][k] = d;
            pred[v][t][k] = static_cast<int>(j);
          }
        }
      }
    }
  }
  // f[v][S]: the least makespan of vehicles 0..v covering S; take[v][S]: vehicle v's share.
  std::vector<std::vector<double>> f(nv, std::vector<double>(full, kInf));
  std::vector<std::vector<std::size_t>> take(nv, std::vector<std::size_t>(full, 0));
  for (std::size_t s = 0; s < full; ++s) {
    f[0][s] = best[0][s];
    take[0][s] = s;
  }
  for (std::size_t v = 1; v < nv; ++v) {
    for (std::size_t s = 0; s < full; ++s) {
      // Every subset t of s for vehicle v (t = 0 included).
      for (std::size_t t = s;; t = (t - 1) & s) {
        const double m = std::max(f[v - 1][s & ~t], best[v][t]);
        if (m < f[v][s]) {
          f[v][s] = m;
          take[v][s] = t;
        }
        if (t == 0) break;
      }
    }
  }
  // Each vehicle's share back to its route, from its last target backwards.
  std::vector<std::vector<int>> routes(nv);
  std::size_t left = full - 1;
  for (std::size_t v = nv; v-- > 0;) {
    std::size_t s = take[v][left];
    left &= ~s;
    std::vector<int> route;
    int j = best_end[v][s];
    while (s != 0 && j >= 0) {
      route.push_back(j);
      const int from = pred[v][s][static_cast<std::size_t>(j)];
      s &= ~(std::size_t{1} << j);
      j = from;
    }
    std::reverse(route.begin(), route.end());
    routes[v] = route;
  }
  return finish(p, std::move(routes), true);
}

double makespan_of(const AllocationProblem& p, const std::vector<std::vector<int>>& routes) {
  double m = 0;
  for (std::size_t v = 0; v < routes.size(); ++v) m = std::max(m, route_time_s(p, v, routes[v]));
  return m;
}

// Cheapest insertion, then single-target moves while the makespan (then the total) falls.
Allocation heuristic_allocation(const AllocationProblem& p) {
  const std::size_t nv = p.start_to_target_s.size(), n = p.target_to_target_s.size();
  std::vector<std::vector<int>> routes(nv);
  for (std::size_t j = 0; j < n; ++j) {
    double best = kInf;
    std::size_t bv = 0, bpos = 0;
    for (std::size_t v = 0; v < nv; ++v)
      for (std::size_t pos = 0; pos <= routes[v].size(); ++pos) {
        std::vector<int> r = routes[v];
        r.insert(r.begin() + static_cast<std::ptrdiff_t>(pos), static_cast<int>(j));
        std::vector<std::vector<int>> trial = routes;
        trial[v] = r;
        const double m = makespan_of(p, trial);
        if (m < best) {
          best = m;
          bv = v;
          bpos = pos;
        }
      }
    routes[bv].insert(routes[bv].begin() + static_cast<std::ptrdiff_t>(bpos), static_cast<int>(j));
  }
  auto score = [&](const std::vector<std::vector<int>>& r) {
    double total = 0;
    for (std::size_t v = 0; v < r.size(); ++v) total += route_time_s(p, v, r[v]);
    return std::make_pair(makespan_of(p, r), total);
  };
  auto current = score(routes);
  for (bool improved = true; improved;) {
    improved = false;
    for (std::size_t a = 0; a < nv && !improved; ++a)
      for (std::size_t i = 0; i < routes[a].size() && !improved; ++i)
        for (std::size_t b = 0; b < nv && !improved; ++b)
          for (std::size_t pos = 0; pos <= routes[b].size() - (a == b ? 1 : 0) && !improved; ++pos) {
            std::vector<std::vector<int>> trial = routes;
            const int t = trial[a][i];
            trial[a].erase(trial[a].begin() + static_cast<std::ptrdiff_t>(i));
            trial[b].insert(trial[b].begin() + static_cast<std::ptrdiff_t>(pos), t);
            const auto s = score(trial);
            if (s.first < current.first - 1e-12 || (s.first <= current.first + 1e-12 && s.second < current.second - 1e-12)) {
              routes = trial;
              current = s;
              improved = true;
            }
          }
  }
  return finish(p, std::move(routes), false);
}

}  // namespace

double route_time_s(const AllocationProblem& problem, std::size_t vehicle, const std::vector<int>& route) {
  if (route.empty()) return 0;
  double t = problem.start_to_target_s.at(vehicle).at(static_cast<std::size_t>(route[0]));
  for (std::size_t k = 1; k < route.size(); ++k)
    t += problem.target_to_target_s.at(static_cast<std::size_t>(route[k - 1])).at(static_cast<std::size_t>(route[k]));
  return t;
}

Allocation allocate_min_makespan(const AllocationProblem& problem, int exact_limit) {
  check(problem);
  const auto n = static_cast<int>(problem.target_to_target_s.size());
  if (n <= std::min(exact_limit, kExactTargets)) return exact_allocation(problem);
  return heuristic_allocation(problem);
}

}  // namespace vlrr::planner
