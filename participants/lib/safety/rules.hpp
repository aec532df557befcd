// The safety monitor's rules: pure functions of the latest odometry, the proposal, the
// controller's predicted path, the obstacles and the geofence. No DDS, no clock: the
// time `now_s` is passed in.
//
// A proposal is approved only if (reason bits as vlrr_msgs/SafetyStatus):
//   (a) odometry is fresh (age <= odom_timeout_s) and finite, with a unit-ish quaternion
//       [ODOM_STALE, ODOM_NONFINITE];
//   (b) the proposal is fresh and finite and every motor force within the motor limits
//       [PROPOSAL_STALE, PROPOSAL_NONFINITE, FORCE_LIMIT];
//   (c) the model (models::rk4_step, with the vehicle's modelled drag when its
//       drag_coeff_N_per_mps is set) started from the odometry (brought forward to now with
//       the command in force), holding the proposal for rollout_hold_s and then flown by the
//       fallback (brake to a hover) up to rollout_horizon_s, stays outside
//       every keep-out cylinder — horizontal distance >= obstacle radius + vehicle radius +
//       margin whenever below the top + margin; checked on every segment between RK4 steps,
//       not only at the steps — and inside the geofence [KEEP_OUT, GEOFENCE]; and the
//       predicted path, when given, too [PATH_KEEP_OUT, GEOFENCE].
//       With a plan (set_plan: the trajectory the controller flies, ending at rest) and the
//       vehicle within the follow tube of it, the fallback of the rollout tracks the plan
//       from there to its end instead (Pilot::track), and a rollout that fails so is tried
//       with the straight brake too: either one passing passes. The monitor's fallback on a
//       veto takes the one that passes (follow first).
// Clearance (reported, as the plant measures it): horizontal gap minus both radii below a
// cylinder's top, max(that, height above the top) above it; +inf without obstacles.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <limits>
#include <string>
#include <vector>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "participants/lib/cascade/pilot.hpp"
#include "participants/lib/cascade/track.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/safety/params.hpp"

namespace vlrr::safety {

// Reason codes: the values of vlrr_msgs/SafetyStatus REASON_*.
enum Reason : std::uint32_t {
  kOdomStale = 1,
  kOdomNonFinite = 2,
  kProposalStale = 4,
  kProposalNonFinite = 8,
  kForceLimit = 16,
  kKeepOut = 32,
  kGeofence = 64,
  kPathKeepOut = 128,
  kControllerDead = 256,
  kHysteresis = 512,
  kOperatorHold = 1024,
  kOperatorLand = 2048,
  kOperatorKill = 4096,
};
// The reasons that say an input came late, not that a path is unsafe.
constexpr std::uint32_t kLateReasons = kOdomStale | kProposalStale | kControllerDead;
// "ODOM_STALE|KEEP_OUT", or "" for none.
std::string reason_text(std::uint32_t reasons);

struct Odometry {
  double stamp_s = std::numeric_limits<double>::quiet_NaN();  // [s] monitor clock
  models::State x = models::hover_state();
};

struct MotorCommand {
  double stamp_s = std::numeric_limits<double>::quiet_NaN();  // [s] monitor clock
  std::uint64_t seq = 0;
  models::Input u_N = models::Input::Zero();  // [N]
};

struct Decision {
  std::uint32_t reasons = 0;
  double clearance_m = std::numeric_limits<double>::infinity();  // [m] at the rollout's start
  double rollout_min_clearance_m = std::numeric_limits<double>::infinity();  // [m] over the rollout
  // [s] the plan time the rollout followed the plan from; NaN: no plan, off its tube, or
  // the plan's rollout failed and the straight brake passed
  double plan_t_s = std::numeric_limits<double>::quiet_NaN();
  bool approved() const { return reasons == 0; }
};

class Rules {
 public:
  Rules(const SafetyParams& p, const models::VehicleParams& vp);
  void set_obstacles(std::vector<world::Obstacle> obstacles) { obstacles_ = std::move(obstacles); }
  const std::vector<world::Obstacle>& obstacles() const { return obstacles_; }
  // The plan the fallback may follow (null or empty: none). Shared, never modified.
  void set_plan(std::shared_ptr<const autopilot::TrackPlan> plan) { plan_ = std::move(plan); }
  const std::shared_ptr<const autopilot::TrackPlan>& plan() const { return plan_; }
  // The plan time nearest to x (within [hint − 0.25 s, hint + 1.5 s] first, the whole plan
  // if that is off the tube or hint is NaN), or NaN: no plan, follow_plan off, or x off the
  // tube (follow_tube_m, follow_tube_mps) there.
  double plan_time_near(const models::State& x, double hint_s) const;
  // Where x is against the plan: the nearest plan time (as plan_time_near, but also off
  // the tube; NaN without a plan or with follow_plan off) and the position and velocity
  // errors to the plan there.
  struct PlanFix {
    double t_s = std::numeric_limits<double>::quiet_NaN();
    double dp_m = std::numeric_limits<double>::quiet_NaN();
    double dv_mps = std::numeric_limits<double>::quiet_NaN();
    bool on_tube = false;
  };
  PlanFix plan_fix(const models::State& x, double hint_s) const;

  double clearance_m(const Eigen::Vector3d& p_W) const;
  // True if p_W is inside a keep-out (clearance < margin).
  bool in_keep_out(const Eigen::Vector3d& p_W) const;
  // True if segment a-b passes through a keep-out.
  bool segment_in_keep_out(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) const;
  // True if the vehicle at p_W (moving with vertical speed vz) is inside the geofence.
  bool in_geofence(const Eigen::Vector3d& p_W, double vz_mps) const;

  std::uint32_t check_odometry(const Odometry* odom, double now_s) const;
  std::uint32_t check_proposal(const MotorCommand* cmd, double now_s) const;
  // Rollout of x holding u for rollout_hold_s, then (rollout_recovery) the fallback braking
  // to a hover at safe_point(): KEEP_OUT / GEOFENCE / PROPOSAL_NONFINITE; min clearance out.
  // With follow_from_s finite (x's plan time) and a plan, the fallback tracks the plan
  // from follow_from_s + rollout_hold_s instead, up to the plan's end + follow_tail_s.
  std::uint32_t check_rollout(const models::State& x, const models::Input& u, double* min_clearance_m,
                              std::vector<models::State>* trajectory = nullptr,
                              double follow_from_s = std::numeric_limits<double>::quiet_NaN()) const;
  // The rollout with either fallback: following the plan from plan_t_s (when finite and a
  // plan is set), else or if that fails the straight brake; 0 if either passes (followed:
  // whether following did), else the reasons of the first tried.
  std::uint32_t check_fallbacks(const models::State& x, const models::Input& u, double plan_t_s,
                                double* min_clearance_m, bool* followed = nullptr) const;
  std::uint32_t check_path(const std::vector<control::PathPoint>& path) const;
  // The odometry brought forward to now_s holding u_applied (the command the vehicle flies).
  models::State propagate(const Odometry& odom, const models::Input& u_applied, double now_s) const;

  // Every rule; `path` may be null or empty; u_applied is the command in force now;
  // plan_hint_s the plan time of the last decision (NaN: none, search the whole plan).
  Decision evaluate(const Odometry* odom, const MotorCommand* proposal, const std::vector<control::PathPoint>* path,
                    const models::Input& u_applied, double now_s,
                    double plan_hint_s = std::numeric_limits<double>::quiet_NaN()) const;

  // A hover point near p_W outside every keep-out (pushed radially out to keep-out +
  // safe_point_margin) and inside the geofence (inset by vehicle radius + geofence_inset).
  Eigen::Vector3d safe_point(const Eigen::Vector3d& p_W) const;

  // The fallback's braking limits (brake_acc_mps2, brake_jerk_mps3 on the hold smoothing).
  autopilot::SmoothingLimits brake_limits() const;
  // safe_point as the fallback brake's hold point (captures this: lives no longer than the Rules).
  autopilot::Pilot::HoldPointFn hold_point_fn() const;

  const SafetyParams& params() const { return p_; }
  const models::VehicleParams& vehicle() const { return vp_; }

 private:
  SafetyParams p_;
  models::VehicleParams vp_;
  std::vector<world::Obstacle> obstacles_;
  std::shared_ptr<const autopilot::TrackPlan> plan_;
};

// A planned flight as the monitor would judge it: every dt_s from 0 to duration_s, the
// planned state and the planned input there go through the rollout rule (c) exactly as a
// proposal from that state would (check_rollout: hold, then the fallback's brake; with the
// rules' plan set to this very flight, following it from that sample's time, or braking). A plan
// the monitor certifies everywhere can be flown without a veto when it is tracked well.
struct PathCertification {
  int samples = 0;
  int certified = 0;
  double first_refusal_s = -1.0;  // [s] plan time of the first refused sample; < 0: none
  std::uint32_t first_refusal_reasons = 0;
  std::map<std::string, int> refusals;  // reason text -> refused samples
  std::vector<std::pair<double, double>> refused_s;  // [s] plan-time intervals of refused samples (first, last)
  std::vector<std::uint32_t> refused_reasons;         // every reason refused in each interval
  double min_rollout_clearance_m = std::numeric_limits<double>::infinity();  // [m]
  double fraction() const { return samples > 0 ? static_cast<double>(certified) / samples : 0.0; }
};
using PlanSample = std::function<std::pair<models::State, models::Input>(double t_s)>;
PathCertification certify_plan(const Rules& rules, const PlanSample& at, double duration_s, double dt_s = 0.01);

// A controller's planned trajectory as the fallback tracks it: at each sample the planned
// position, velocity, acceleration (the model's, from the planned input), heading,
// attitude, body rates and forces. Empty if the trajectory is (not ok, too short, times
// not increasing, non-finite).
std::shared_ptr<const autopilot::TrackPlan> track_plan_of(const control::PlannedTrajectory& t,
                                                          const models::VehicleParams& vp);

// State finite, quaternion norm within 10% of 1.
bool state_valid(const models::State& x);

}  // namespace vlrr::safety
