#include "participants/lib/autopilot/autopilot_controller.hpp"

#include <chrono>

namespace vlrr::autopilot {

std::vector<Waypoint> plan_route(const control::Mission& mission, const std::vector<Eigen::Vector3d>& ordered_targets_W,
                                 const Eigen::Vector3d& start_W, const PlannerParams& planner,
                                 double vehicle_radius_m) {
  const std::vector<KeepOutCircle> circles = keep_out_circles(mission.obstacles, vehicle_radius_m, planner.margin_m);
  const VisibilityPlanner vis(planner);
  std::vector<Waypoint> route;
  Eigen::Vector3d from = start_W;
  for (const auto& target : ordered_targets_W) {
    std::vector<Eigen::Vector3d> path =
        vis.plan(from, target, circles, mission.arena, vehicle_radius_m + planner.arena_inset_m);
    if (path.empty()) path = {from, target};  // no detour found: the operator's straight leg
    for (std::size_t i = 1; i < path.size(); ++i) route.push_back({path[i], i + 1 == path.size()});
    from = target;
  }
  return route;
}

AutopilotController::AutopilotController(const AutopilotParams& p, const models::VehicleParams& vp)
    : p_(p), vp_(vp), pilot_(p.pilot, vp), sequencer_(p.sequencer) {
  status_.text = "no mission";
}

void AutopilotController::set_mission(const control::Mission& mission, const models::State& x) {
  mission_ = mission;
  sequencer_.set_mission(mission.targets_W, x.segment<3>(models::kP));
  have_mission_ = true;
  started_ = false;  // the route starts at the first update (its time base)
  status_ = {};
  status_.text = "mission set";
}

models::Input AutopilotController::update(double t_s, const models::State& x) {
  const auto t0 = std::chrono::steady_clock::now();
  t_last_ = t_s;
  if (have_mission_ && !started_ && x.allFinite()) {
    const std::vector<Waypoint> route =
        plan_route(mission_, sequencer_.ordered(), x.segment<3>(models::kP), p_.planner, vp_.radius_m);
    pilot_.follow(route, x, t_s);
    started_ = true;
  } else if (!have_mission_ && pilot_.mode() == Mode::kIdle && x.allFinite()) {
    pilot_.hold(x.segment<3>(models::kP), x);  // no mission yet: hover where it is
  }
  if (x.allFinite()) sequencer_.update(x.segment<3>(models::kP));
  const models::Input u = pilot_.update(t_s, x);
  status_.solve_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  status_.iterations = 1;
  status_.fallback_used = false;
  status_.text = std::string(mode_name(pilot_.mode())) + " wp " + std::to_string(pilot_.waypoint_index() + 1) + "/" +
                 std::to_string(pilot_.waypoints().size()) + " targets " + std::to_string(sequencer_.reached()) + "/" +
                 std::to_string(sequencer_.total());
  return u;
}

std::vector<control::PathPoint> AutopilotController::predicted_path() const {
  return pilot_.reference(t_last_, p_.predicted_path_horizon_s, p_.predicted_path_dt_s);
}

}  // namespace vlrr::autopilot
