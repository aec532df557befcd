// The off-the-shelf autopilot baseline (issue 8): the mission flown as a PX4 AUTO mission
// with waypoints an operator would plan in a ground station.
//
// set_mission(): targets in the sequencer's order (acceptance radius 0.15 m by default,
//   as the NMPC); for each leg target -> target the visibility planner adds detour
//   waypoints around the keep-out circles (obstacle radius + vehicle radius + margin);
//   the Pilot flies straight jerk-limited legs with PX4's default limits and stops at
//   every waypoint. After the last target it hovers there.
// update(): never throws; motor forces within the vehicle's limits.
// predicted_path(): the reference the cascade will track over the next second.
#pragma once

#include <string>
#include <vector>

#include "models/params.hpp"
#include "participants/lib/cascade/pilot.hpp"
#include "participants/lib/autopilot/planner.hpp"
#include "participants/lib/control/control.hpp"

namespace vlrr::autopilot {

struct AutopilotParams {
  PilotParams pilot;
  PlannerParams planner;
  control::SequencerParams sequencer;
  double predicted_path_horizon_s = 1.0;  // [s]
  double predicted_path_dt_s = 0.05;      // [s]
  template <class V>
  void visit(V& v) {
    v("pilot", pilot);
    v("planner", planner);
    v("sequencer", sequencer);
    v("predicted_path_horizon_s", predicted_path_horizon_s, at_least(0.0));
    v("predicted_path_dt_s", predicted_path_dt_s, greater_than(0.0));
  }
};

class AutopilotController : public control::Controller {
 public:
  AutopilotController(const AutopilotParams& p, const models::VehicleParams& vp);

  std::string name() const override { return "autopilot"; }
  void set_mission(const control::Mission& mission, const models::State& x) override;
  models::Input update(double t_s, const models::State& x) override;
  const control::TargetSequencer& sequencer() const override { return sequencer_; }
  control::ControllerStatus status() const override { return status_; }
  std::vector<control::PathPoint> predicted_path() const override;

  // The planned route (detour points and targets) of the current mission.
  const std::vector<Waypoint>& route() const { return pilot_.waypoints(); }
  const Pilot& pilot() const { return pilot_; }

 private:
  AutopilotParams p_;
  models::VehicleParams vp_;
  Pilot pilot_;
  control::TargetSequencer sequencer_;
  control::ControllerStatus status_;
  bool have_mission_ = false;
  bool started_ = false;
  control::Mission mission_;
  double t_last_ = 0.0;
};

// The route of a mission: detour points and targets, in the sequencer's order, from start_W.
std::vector<Waypoint> plan_route(const control::Mission& mission, const std::vector<Eigen::Vector3d>& ordered_targets_W,
                                 const Eigen::Vector3d& start_W, const PlannerParams& planner,
                                 double vehicle_radius_m);

}  // namespace vlrr::autopilot
