// The safety monitor's rollout rule as the planner's judge: a plan is certified when, at
// every dt_s, the monitor would pass the planned input from the planned state
// (safety::certify_plan). The planner (participants/lib/planner) knows no monitor; this
// joins the two for its callers (vlrr plan --certify, the NMPC's fast preset).
#pragma once

#include <memory>

#include "participants/lib/planner/planner.hpp"
#include "participants/lib/safety/rules.hpp"

namespace vlrr::safety {

// The refused intervals of a certification as the planner's refusals (a keep-out when the
// interval's reasons name KEEP_OUT or PATH_KEEP_OUT, the fence when GEOFENCE; any other
// reason counts as both).
std::vector<planner::Refusal> planner_refusals(const PathCertification& c);

// A planner's trajectory sampled every dt_s and at its end (state_at, input_at), as a
// controller publishes it (ok, planned_s and id left to the caller).
control::PlannedTrajectory sampled_trajectory(const planner::Trajectory& t, double dt_s = 0.01);
// ... and as the fallback tracks it (track_plan_of of the sampled trajectory).
std::shared_ptr<const autopilot::TrackPlan> track_plan_of(const planner::Trajectory& t, const models::VehicleParams& vp,
                                                          double dt_s = 0.01);

// certify_plan of t, the rules' plan set to t itself (when they follow plans).
PathCertification certify_trajectory(const Rules& rules, const planner::Trajectory& t, double dt_s = 0.01);

// A Certifier holding its own copy of the rules. `tracking_margin_m` is added to the
// keep-out margin and taken off the geofence on every side: room for the controller's
// tracking error, so a plan certified here is still certified a few centimetres off it.
planner::Certifier plan_certifier(const SafetyParams& sp, const models::VehicleParams& vp,
                                  const std::vector<world::Obstacle>& obstacles, double tracking_margin_m = 0.0,
                                  double dt_s = 0.01);

}  // namespace vlrr::safety
