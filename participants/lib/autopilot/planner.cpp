#include "participants/lib/autopilot/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace vlrr::autopilot {

std::vector<KeepOutCircle> keep_out_circles(const std::vector<world::Obstacle>& obstacles, double vehicle_radius_m,
                                            double margin_m) {
  std::vector<KeepOutCircle> out;
  out.reserve(obstacles.size());
  for (const auto& o : obstacles)
    out.push_back({Eigen::Vector2d(o.x_m, o.y_m), world::keep_out_radius_m(o, vehicle_radius_m, margin_m)});
  return out;
}

bool segment_clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::vector<KeepOutCircle>& circles,
                   double tol_m) {
  for (const auto& k : circles)
    if (world::segment_point_distance_m(a, b, k.c_W) < k.r_m - tol_m) return false;
  return true;
}

double path_length(const std::vector<Eigen::Vector3d>& path_W) {
  double L = 0;
  for (std::size_t i = 1; i < path_W.size(); ++i) L += (path_W[i] - path_W[i - 1]).norm();
  return L;
}

std::vector<Eigen::Vector3d> VisibilityPlanner::plan(const Eigen::Vector3d& start_W, const Eigen::Vector3d& goal_W,
                                                     const std::vector<KeepOutCircle>& circles_in,
                                                     const world::ArenaBox& arena, double inset_m) const {
  const Eigen::Vector2d s = start_W.head<2>(), g = goal_W.head<2>();
  // An end point inside a circle: shrink that circle to just exclude it.
  std::vector<KeepOutCircle> circles = circles_in;
  for (auto& k : circles) {
    const double d = std::min((s - k.c_W).norm(), (g - k.c_W).norm());
    if (d < k.r_m) k.r_m = std::max(0.0, d - 1e-6);
  }
  std::vector<Eigen::Vector2d> nodes{s, g};
  const int n = p_.polygon_sides;
  const double tol = 1e-9;
  for (const auto& k : circles) {
    if (k.r_m <= 0) continue;
    const double R = (k.r_m + 1e-6) / std::cos(M_PI / n);  // sides tangent just outside the circle
    for (int i = 0; i < n; ++i) {
      const double th = 2.0 * M_PI * i / n;
      const Eigen::Vector2d v = k.c_W + R * Eigen::Vector2d(std::cos(th), std::sin(th));
      if (v.x() < arena.min_W.x() + inset_m || v.x() > arena.max_W.x() - inset_m ||
          v.y() < arena.min_W.y() + inset_m || v.y() > arena.max_W.y() - inset_m)
        continue;
      bool inside = false;
      for (const auto& o : circles)
        if ((v - o.c_W).norm() < o.r_m - tol) inside = true;
      if (!inside) nodes.push_back(v);
    }
  }
  // Dijkstra on the visibility graph (dense: a few dozen nodes).
  const std::size_t N = nodes.size();
  std::vector<double> dist(N, std::numeric_limits<double>::infinity());
  std::vector<int> prev(N, -1);
  std::vector<char> done(N, 0);
  dist[0] = 0;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  open.push({0.0, 0});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (done[i]) continue;
    done[i] = 1;
    if (i == 1) break;
    for (std::size_t j = 0; j < N; ++j) {
      if (done[j] || j == i) continue;
      const double nd = d + (nodes[j] - nodes[i]).norm();
      if (nd >= dist[j]) continue;
      if (!segment_clear(nodes[i], nodes[j], circles, 1e-7)) continue;
      dist[j] = nd;
      prev[j] = static_cast<int>(i);
      open.push({nd, j});
    }
  }
  if (!done[1]) return {};
  std::vector<Eigen::Vector2d> rev;
  for (int i = 1; i != -1; i = prev[static_cast<std::size_t>(i)]) rev.push_back(nodes[static_cast<std::size_t>(i)]);
  std::reverse(rev.begin(), rev.end());
  // Altitude interpolated along the horizontal length.
  double total = 0;
  for (std::size_t i = 1; i < rev.size(); ++i) total += (rev[i] - rev[i - 1]).norm();
  std::vector<Eigen::Vector3d> out;
  double acc = 0;
  for (std::size_t i = 0; i < rev.size(); ++i) {
    if (i > 0) acc += (rev[i] - rev[i - 1]).norm();
    const double f = total > 0 ? acc / total : 1.0;
    out.emplace_back(rev[i].x(), rev[i].y(), start_W.z() + f * (goal_W.z() - start_W.z()));
  }
  out.front() = start_W;
  out.back() = goal_W;
  return out;
}

}  // namespace vlrr::autopilot
