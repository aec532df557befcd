#include "models/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlrr::world {

double horizontal_distance_m(const Obstacle& o, const Eigen::Vector3d& p_W) {
  return std::hypot(p_W.x() - o.x_m, p_W.y() - o.y_m);
}

double clearance_m(const Obstacle& o, const Eigen::Vector3d& p_W, double vehicle_radius_m) {
  const double horizontal = horizontal_distance_m(o, p_W) - keep_out_radius_m(o, vehicle_radius_m, 0.0);
  return p_W.z() < o.height_m ? horizontal : std::max(horizontal, p_W.z() - o.height_m);
}

double clearance_m(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& p_W, double vehicle_radius_m) {
  double best = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : obstacles) best = std::min(best, clearance_m(o, p_W, vehicle_radius_m));
  return best;
}

double segment_point_distance_m(const Eigen::Vector2d& a_W, const Eigen::Vector2d& b_W, const Eigen::Vector2d& c_W) {
  const Eigen::Vector2d ab = b_W - a_W;
  const double L2 = ab.squaredNorm();
  const double t = L2 > 0 ? std::clamp((c_W - a_W).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a_W + t * ab - c_W).norm();
}

bool segment_in_keep_out(const Obstacle& o, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W,
                         double vehicle_radius_m, double margin_m) {
  if (std::min(a_W.z(), b_W.z()) >= o.height_m + margin_m) return false;  // wholly above the top (+ margin)
  const double d = segment_point_distance_m(a_W.head<2>(), b_W.head<2>(), Eigen::Vector2d(o.x_m, o.y_m));
  return d < keep_out_radius_m(o, vehicle_radius_m, margin_m);
}

bool in_contact(const Obstacle& o, const Eigen::Vector3d& p_W, double vehicle_radius_m) {
  return horizontal_distance_m(o, p_W) < keep_out_radius_m(o, vehicle_radius_m, 0.0) && p_W.z() < o.height_m;
}

}  // namespace vlrr::world
