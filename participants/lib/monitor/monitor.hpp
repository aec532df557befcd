// The safety monitor: the gate between the controller and the motors. Pure (no DDS); the
// clock is injected as now_s arguments, so simulation, replay and hardware share it.
//
// Inputs : on_odometry() (state + stamp), on_proposal() (motor forces + stamp),
//          on_predicted_path(), set_obstacles(), controller_dead() (from DDS deadline /
//          liveliness), tick(now) at the output rate (100 Hz) and whenever an input arrives.
// Output : tick() ALWAYS returns a command: the proposal when every rule passes (Rules),
//          otherwise the built-in controller's fallback.
// States (vlrr_msgs/SafetyStatus STATE_*):
//   WAITING  no odometry, or no proposal yet: motors at their minimum on the floor (or with
//            no odometry ever); airborne with odometry: hover where it is.
//   PASS     proposals approved as they come.
//   BRAKE    a veto: brake to a stop, then hover at a safe point (where it stopped, pushed
//            out of any keep-out it is in or near, clamped into the geofence). Proposals pass again
//            only after they have been safe for hysteresis_s (reason HYSTERESIS meanwhile);
//            late_hysteresis_s if every veto of the episode was for lateness alone
//            (PROPOSAL_STALE, ODOM_STALE, CONTROLLER_DEAD: a starved process, not a path).
//   LAND     odometry stale for odom_lost_land_s: descend and land (latched: finished even if
//            odometry comes back, then closed-loop on it).
//   LANDED   on the floor, motors at their minimum (latched until reset()).
// The operator (operator_command(), vlrr_msgs/OperatorCommand) overrides all of this with a
// fixed priority, kill > land > hold > the mission:
//   KILL     motors at their minimum at once, at any height (state LANDED, OPERATOR_KILL),
//            until ARM on the floor. DISARM is a kill that is accepted on the floor only.
//   LAND     descend and land as LAND does (closed loop, or blind without odometry), then
//            LANDED with the motors at their minimum (OPERATOR_LAND), until ARM.
//   HOLD     brake and hover at the safe point where it stops (state BRAKE, OPERATOR_HOLD,
//            every proposal refused) until RESUME; then proposals pass after the short
//            late_hysteresis_s, as after a late answer. A lower command never overrides a
//            higher one (a hold during a landing is refused), and the monitor's own
//            landing (odometry lost) still comes first.
//   Dead-man (off unless deadman_timeout_s > 0): once a heartbeat was heard, missing it
//   deadman_timeout_s holds, and deadman_land_after_s longer lands, as those commands.
// Without odometry: the monitor dead-reckons the last good odometry through the model with
//   the very commands it sends (it knows them exactly). For the first odom_lost_land_s it
//   holds the safe point on that estimate (the estimate is good for ~1 s). Then it lands
//   "blind": attitude levelled on the estimate (the last attitude and rates integrated with
//   our own torques), the last known horizontal velocity braked (tilt <= blind_tilt_max_deg),
//   collective thrust bounded to [blind_thrust_min_frac, blind_thrust_max_frac] of the weight,
//   so whatever the estimate's error the vehicle keeps descending and can never climb away;
//   the motors are cut only once the estimate is on the floor AND the last known height
//   divided by blind_min_descent_speed_mps has passed (the real vehicle, slowed by drag the
//   model lacks, may be higher than the estimate).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "participants/lib/cascade/cascade.hpp"
#include "participants/lib/cascade/pilot.hpp"
#include "participants/lib/safety/rules.hpp"

namespace vlrr::safety {

enum class MonitorState : std::uint8_t { kWaiting = 0, kPass = 1, kBrake = 2, kLand = 3, kLanded = 4 };
const char* state_name(MonitorState s);

// vlrr_msgs/OperatorCommand_Constants.
enum class OperatorCommand : std::uint8_t { kHold = 1, kResume = 2, kLand = 3, kKill = 4, kArm = 5, kDisarm = 6 };
const char* operator_command_name(OperatorCommand c);
// What the operator's commands leave in force.
enum class OperatorOverride : std::uint8_t { kNone = 0, kHold = 1, kLand = 2, kKill = 3 };
struct OperatorVerdict {
  bool accepted = false;
  std::string text;  // "kill: motors cut", "hold: refused, landing (land > hold)", ...
};

struct Counters {
  std::uint64_t proposals = 0;          // proposals received
  std::uint64_t approved = 0;           // proposals passed through
  std::uint64_t vetoed = 0;             // proposals refused
  std::uint64_t fallback_commands = 0;  // ticks answered by the built-in controller
};

struct TickOutput {
  models::Input u_N = models::Input::Zero();  // [N] the command for the motors
  bool from_proposal = false;
  MonitorState state = MonitorState::kWaiting;
  std::uint32_t reasons = 0;  // of this tick's decision
  std::string source;         // "proposal", "fallback:hold", "fallback:brake", "fallback:land", "fallback:blind-land", "off"
};

struct MonitorStatus {
  MonitorState state = MonitorState::kWaiting;
  std::uint32_t reasons = 0;
  std::string reason_text;
  double min_clearance_m = std::numeric_limits<double>::infinity();  // [m] smallest seen
  double clearance_m = std::numeric_limits<double>::infinity();      // [m] now
  Counters counters;
  double odom_age_ms = std::numeric_limits<double>::infinity();
  double proposal_age_ms = std::numeric_limits<double>::infinity();
  // Against the plan being followed (Rules::plan_fix of the estimate; NaN: none).
  double plan_t_s = std::numeric_limits<double>::quiet_NaN();
  double plan_error_m = std::numeric_limits<double>::quiet_NaN();
  double plan_error_mps = std::numeric_limits<double>::quiet_NaN();
};

class SafetyMonitor {
 public:
  SafetyMonitor(const SafetyParams& p, const models::VehicleParams& vp);
  // The fallback's brake holds a function of rules_ (Rules::hold_point_fn): not copyable.
  SafetyMonitor(const SafetyMonitor&) = delete;
  SafetyMonitor& operator=(const SafetyMonitor&) = delete;

  void set_obstacles(std::vector<world::Obstacle> obstacles);
  void set_mission(const control::Mission& mission) { set_obstacles(mission.obstacles); }
  // Older stamps than the latest are ignored (out of order).
  void on_odometry(const Odometry& odom);
  void on_proposal(const MotorCommand& cmd);
  void on_predicted_path(std::vector<control::PathPoint> path) { path_ = std::move(path); }
  // The plan the controller flies (null: none). With SafetyParams::follow_plan, the rollout
  // and the fallback of a veto follow it while the vehicle is on its tube (Rules::set_plan).
  void set_plan(std::shared_ptr<const autopilot::TrackPlan> plan) {
    rules_.set_plan(std::move(plan));
    plan_t_s_ = std::numeric_limits<double>::quiet_NaN();
  }
  // The controller stopped (deadline missed / liveliness lost); cleared by its next proposal.
  void controller_dead(double now_s);
  // The operator's command (in force from the next tick); refused when a higher one is in
  // force or the vehicle is airborne for ARM and DISARM. Unknown codes are refused.
  OperatorVerdict operator_command(std::uint8_t command, double now_s);
  OperatorOverride operator_override() const { return op_; }
  // The operator's heartbeat (dead-man, SafetyParams::deadman_timeout_s), at its arrival.
  void on_operator_heartbeat(double now_s) { heartbeat_s_ = now_s; }

  TickOutput tick(double now_s);
  MonitorStatus status() const { return status_; }
  MonitorState state() const { return state_; }
  const Counters& counters() const { return status_.counters; }
  const Rules& rules() const { return rules_; }
  // The state the last tick judged from (odometry propagated to its time, or dead-reckoned).
  const models::State& estimate() const { return x_est_; }
  // The fallback's hold point (BRAKE / WAITING hold).
  const Eigen::Vector3d& hold_point() const { return fallback_.hold_point(); }
  // Back to WAITING (after LANDED, for a new flight).
  void reset();

 private:
  void update_estimate(double now_s);
  bool airborne(const models::State& x) const;
  // brake: the fallback brakes (else holds where it is); may_follow: a veto's fallback,
  // which follows the plan instead when it can (not the operator's hold).
  models::Input fallback_hold(double now_s, bool brake, TickOutput& out, bool may_follow = false);
  models::Input blind_land(double now_s, TickOutput& out);
  void enter(MonitorState s, double now_s);

  SafetyParams p_;
  models::VehicleParams vp_;
  Rules rules_;
  autopilot::Pilot fallback_;
  autopilot::Cascade blind_cascade_;
  MonitorState state_ = MonitorState::kWaiting;
  MonitorStatus status_;
  std::optional<Odometry> odom_;
  std::optional<MotorCommand> proposal_;
  std::vector<control::PathPoint> path_;
  bool dead_ = false;
  double dead_since_s_ = 0.0;
  std::uint64_t counted_seq_ = 0;
  double counted_stamp_ = 0.0;
  bool counted_any_ = false;
  std::optional<double> safe_since_s_;
  // dead-reckoned estimate
  models::State x_est_ = models::hover_state();
  double t_est_ = 0.0;
  double est_from_stamp_ = -std::numeric_limits<double>::infinity();
  bool have_est_ = false;
  models::Input u_applied_ = models::Input::Zero();
  // blind landing
  bool blind_ = false;
  double blind_start_s_ = 0.0;
  double blind_start_height_m_ = 0.0;
  double blind_t_prev_ = 0.0;
  OperatorOverride op_ = OperatorOverride::kNone;
  std::optional<double> heartbeat_s_;  // the operator's last heartbeat (dead-man)
  double plan_t_s_ = std::numeric_limits<double>::quiet_NaN();  // [s] plan time of the last followed rollout
  bool holding_ = false;  // the fallback pilot is in hold for the current episode
  std::uint32_t episode_reasons_ = 0;  // every reason vetoed in the current BRAKE episode
};

}  // namespace vlrr::safety
