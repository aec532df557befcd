// The built-in stabilising controller's flight modes on top of the cascade, shared by the
// autopilot baseline and the safety monitor's fallback.
//
// Modes:
//   kIdle    motors at their minimum (on the ground, or not armed)
//   kHold    "go to point and hover": a position setpoint with zero velocity; the velocity
//            setpoint is jerk-limited from the vehicle's velocity (brake), with the limits
//            given at entry
//   kBrake   "stop, then hover where stopped": the limits' full horizontal deceleration
//            against the velocity (fading as speed / brake_fade_s near the stop), altitude
//            held; once the horizontal speed is below brake_stop_speed_mps, kHold at
//            hold_point_of(the position there) — no pull-back to where the brake began
//   kLand    "descend and land": horizontal position held where the mode was entered,
//            vertical velocity −land_speed; landed (near the floor, slow, for landed_time_s)
//            -> motors cut, mode kLanded
//   kLanded  motors at their minimum
//   kFollow  waypoint following: straight jerk-limited legs, a stop at each waypoint; the
//            next leg starts once the leg's profile has ended and the vehicle is within the
//            acceptance radius of its end
//   kTrack   a timed trajectory (TrackPlan) from a given plan time on, by the
//            TrackController (the planned forces as feed-forward, not the cascade: PX4's
//            attitude loop lags a time-optimal plan's turns by ~0.15 s, which cost 0.9 m);
//            past its end, a hover at its last point (a plan ends at rest), by the same
//            controller
// Inputs : mode commands with the measured state; update(t_s, x) at the control rate.
// Outputs: motor forces [N], always finite and within limits.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "participants/lib/cascade/cascade.hpp"
#include "participants/lib/cascade/params.hpp"
#include "participants/lib/cascade/track.hpp"
#include "participants/lib/cascade/trajectory.hpp"
#include "participants/lib/control/control.hpp"

namespace vlrr::autopilot {

enum class Mode { kIdle, kHold, kLand, kLanded, kFollow, kBrake, kTrack };
const char* mode_name(Mode m);

struct PilotParams {
  CascadeParams cascade;
  TrajectoryParams trajectory;
  LandParams land;
  SmoothingLimits hold_smoothing;  // MPC_ACC_HOR / MPC_ACC_*_MAX / MPC_JERK_AUTO
  double brake_stop_speed_mps = 0.2;  // [m/s] kBrake turns into kHold below this horizontal speed
  double brake_fade_s = 0.15;  // [s] kBrake's deceleration fades as speed / this near the stop (~ the attitude loop's 1/roll_p)
  TrackGains track;  // kTrack's controller
  template <class V>
  void visit(V& v) {
    v("cascade", cascade);
    v("brake_stop_speed_mps", brake_stop_speed_mps, greater_than(0.0));
    v("brake_fade_s", brake_fade_s, greater_than(0.0));
    v("track", track);
    v("trajectory", trajectory);
    v("land", land);
    v("hold_smoothing", hold_smoothing);
  }
};

struct Waypoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // [m]
  bool is_target = false;  // a mission target (else a detour point)
};

class Pilot {
 public:
  Pilot(const PilotParams& p, const models::VehicleParams& vp);

  void idle();
  // Go to p_W and hover there; yaw held at the current heading.
  void hold(const Eigen::Vector3d& p_W, const models::State& x);
  void hold(const Eigen::Vector3d& p_W, const models::State& x, const SmoothingLimits& limits);
  // Brake to a stop at `limits` holding the altitude of hold_point_of(position now), then
  // hold at hold_point_of(the stopping position) (identity if empty).
  using HoldPointFn = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;
  void brake(const models::State& x, const SmoothingLimits& limits, HoldPointFn hold_point_of = {});
  // Descend where the vehicle is and cut the motors on the floor.
  void land(const models::State& x);
  // Fly the waypoints in order from x's position (the first leg starts there).
  void follow(std::vector<Waypoint> waypoints, const models::State& x, double t_s);
  // Track `plan` from plan time plan_t_s, which is now (t_s); an empty plan holds here.
  void track(std::shared_ptr<const TrackPlan> plan, double plan_t_s, const models::State& x, double t_s);
  // kTrack: the plan time being flown at t_s (NaN in other modes).
  double track_time_s(double t_s) const;

  // Motor forces [N] for state x at time t_s (dt from the previous call).
  models::Input update(double t_s, const models::State& x);

  Mode mode() const { return mode_; }
  bool landed() const { return mode_ == Mode::kLanded; }
  const Eigen::Vector3d& hold_point() const { return hold_p_; }
  // Waypoint following: index of the waypoint being flown to, and whether all are done.
  int waypoint_index() const { return wp_index_; }
  bool route_complete() const { return route_done_; }
  const std::vector<Waypoint>& waypoints() const { return route_; }
  // The reference the cascade tracks over [t_s, t_s + horizon_s] (follow: the legs ahead;
  // hold: the hold point; else empty).
  std::vector<control::PathPoint> reference(double t_s, double horizon_s, double dt_s) const;
  const CascadeOutput& last_output() const { return last_; }
  Cascade& cascade() { return cascade_; }
  const PilotParams& params() const { return p_; }

 private:
  void start_leg(double t_s);
  double step_dt(double t_s);

  PilotParams p_;
  models::VehicleParams vp_;
  Cascade cascade_;
  Mode mode_ = Mode::kIdle;
  Eigen::Vector3d hold_p_ = Eigen::Vector3d::Zero();
  HoldPointFn hold_point_of_;
  double brake_acc_mps2_ = 5.0;  // [m/s²] kBrake deceleration (the limits given at entry)
  double yaw_sp_ = 0.0;
  double t_prev_ = 0.0;
  bool have_t_ = false;
  double landed_for_s_ = 0.0;
  // follow
  std::vector<Waypoint> route_;
  int wp_index_ = 0;
  bool route_done_ = false;
  StraightLeg leg_;
  double leg_t0_ = 0.0;
  Eigen::Vector3d leg_from_ = Eigen::Vector3d::Zero();
  // track
  TrackController tracker_;
  std::shared_ptr<const TrackPlan> plan_;
  double plan_offset_s_ = 0.0;  // plan time = t_s + this
  CascadeOutput last_;
};

}  // namespace vlrr::autopilot
