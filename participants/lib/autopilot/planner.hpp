// The ground-station planner of the autopilot baseline: detour waypoints around the
// keep-out circles, as an operator would place them, from a visibility graph.
//
// Inputs : start and goal [m] (3-D; planning is horizontal, the altitude is interpolated
//          along the path), keep-out circles (centre, radius: obstacle + vehicle + margin)
//          and the arena box the detour points must stay in.
// Method : every keep-out circle is replaced by a regular polygon circumscribing it (its
//          sides are tangent lines of the circle, its vertices the tangents' crossings), so
//          straight legs between vertices never enter a circle. The nodes are start, goal
//          and every polygon vertex inside the arena and outside every circle; an edge joins
//          two nodes whose segment stays outside every circle; Dijkstra gives the shortest
//          polyline. With n sides the length is at most the true shortest (tangent-and-arc)
//          length times 1/cos(π/n) on the arcs, and exactly the straight line when nothing
//          blocks it.
// Outputs: the waypoints start..goal (start included); empty if no path exists.
// Invariants: a start or goal inside a circle shrinks that circle to just exclude it (it
//          cannot be avoided); every returned segment keeps outside every (shrunk) circle.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "participants/lib/base/config.hpp"
#include "participants/lib/control/control.hpp"

namespace vlrr::autopilot {

// The ground-station planner: detour waypoints on circumscribed polygons of the keep-outs.
struct PlannerParams {
  double margin_m = 0.20;   // [m] keep-out = obstacle radius + vehicle radius + this
  int polygon_sides = 8;    // sides of the polygon circumscribing each keep-out circle
  // [m] detour points stay this far (plus the vehicle radius) inside the arena: 0.05 m left
  // the cascade's overshoot no room, and the monitor vetoed scene 2's route 34-57 times
  double arena_inset_m = 0.15;
  template <class V>
  void visit(V& v) {
    v("margin_m", margin_m, at_least(0.0));
    v("polygon_sides", polygon_sides, in_range(4, 64));
    v("arena_inset_m", arena_inset_m, at_least(0.0));
  }
};


struct KeepOutCircle {
  Eigen::Vector2d c_W = Eigen::Vector2d::Zero();  // [m] centre
  double r_m = 0.0;                               // [m] radius
};

// Keep-out circles of a mission: obstacle radius + vehicle radius + margin.
std::vector<KeepOutCircle> keep_out_circles(const std::vector<world::Obstacle>& obstacles, double vehicle_radius_m,
                                            double margin_m);

// True if segment a-b stays outside (or on) every circle, with tolerance tol_m.
bool segment_clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::vector<KeepOutCircle>& circles,
                   double tol_m = 1e-9);
double path_length(const std::vector<Eigen::Vector3d>& path_W);

class VisibilityPlanner {
 public:
  explicit VisibilityPlanner(PlannerParams p = {}) : p_(p) {}
  // Arena box (horizontal part used); detour points stay `inset_m` inside it.
  std::vector<Eigen::Vector3d> plan(const Eigen::Vector3d& start_W, const Eigen::Vector3d& goal_W,
                                    const std::vector<KeepOutCircle>& circles, const world::ArenaBox& arena,
                                    double inset_m) const;
  const PlannerParams& params() const { return p_; }

 private:
  PlannerParams p_;
};

}  // namespace vlrr::autopilot
