#include "participants/lib/nmpc/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#endif

#include "participants/lib/base/process.hpp"
#include "participants/lib/safety/plan_certifier.hpp"

namespace vlrr::nmpc {

using models::kP;
// A trajectory is flown at least this long before it is replanned (no replan per tick).
constexpr double kMinReplanIntervalS = 0.5;
// A plan that found no solution is asked for again after this, from where the vehicle is.
constexpr double kRetryNoSolutionS = 1.0;
// replan_lead_s applies above this speed (a hovering vehicle's plan is flown when ready).
constexpr double kLeadMinSpeedMps = 0.5;
constexpr double kLeadMaxAgeS = 0.05;         // [s] the OCP's prediction at most this old
constexpr double kLeadMaxStartErrorM = 0.2;   // [m] ... and starting this near the vehicle
// A plan with no solution is tried once more with targets passed within this [m].
constexpr double kRelaxedPassToleranceM = 0.10;
// A trajectory counts as over this long after its end by the clock, even when re-timing
// holds its time back (a vehicle hovering beside the end of the brake leg).
constexpr double kEndGraceS = 0.5;

// The plan; when the solver finds none, once more with the targets' tolerance widened to
// relaxed_pass_tolerance_m (a tight tolerance makes some missions unsolvable in time).
static planner::PlanResult plan_with_fallback(const planner::Problem& p, const planner::PlannerParams& pp,
                                              const models::VehicleParams& vp, const planner::Certifier& judge,
                                              const planner::PointMassReady& on_point_mass = {}) {
  planner::PlanResult r = planner::plan(p, pp, vp, judge, on_point_mass);
  if (r.status != planner::PlanStatus::kNoSolution || pp.pass_tolerance_m >= kRelaxedPassToleranceM) return r;
  planner::PlannerParams relaxed = pp;
  relaxed.pass_tolerance_m = kRelaxedPassToleranceM;
  planner::PlanResult second = planner::plan(p, relaxed, vp, judge, on_point_mass);
  return second.ok() ? second : r;
}

// The vehicle as the controller models it: without drag unless model_drag.
static models::VehicleParams modelled(models::VehicleParams vp, bool model_drag) {
  if (!model_drag) vp.drag_coeff_N_per_mps = {0.0, 0.0, 0.0};
  return vp;
}

NmpcController::NmpcController(const NmpcParams& params, const models::VehicleParams& vehicle)
    : params_(params),
      vehicle_(modelled(vehicle, params.model_drag)),
      solver_(std::make_unique<OcpSolver>(params_.ocp, params_.solver, vehicle_)),
      sequencer_(params_.sequencer) {
  ref_ = Reference::hover_at(hold_W_, params_.ocp.N);
  if (params_.validate_every > 0) cvode_ = std::make_unique<models::QuadrotorCvode>(vehicle_);
  path_.reserve(static_cast<std::size_t>(params_.ocp.N + 1));
  status_.text = "no mission";
}

NmpcController::~NmpcController() = default;

void NmpcController::set_mission(const control::Mission& mission, const models::State& x) {
  const Eigen::Vector3d p = x.segment<3>(kP);
  hold_W_ = p.allFinite() ? p : Eigen::Vector3d(0, 0, 1);
  sequencer_.set_mission(mission.targets_W, hold_W_);
  OcpWorld world;
  world.obstacles = mission.obstacles;
  world.arena.min_W = mission.arena.min_W;
  world.arena.max_W = mission.arena.max_W;
  solver_->set_world(world);
  status_ = control::ControllerStatus{};
  status_.text = "mission set";
  mission_ = mission;
  planned_ = planner::PlanResult{};
  shared_plan_.reset();
  hold_only_ = false;
  replans_ = 0;
  plan_why_ = "mission";
  ++plan_generation_;  // a plan still in flight is for the old mission
  interim_ = false;
  plan_pending_ = params_.reference.mode == "trajectory";
}

bool NmpcController::plan_trajectory(double t_s, const models::State& x_now) {
  if (plan_future_.valid()) return false;  // one plan in flight at a time
  // Replanning in flight (plan_async): from the OCP's prediction replan_lead_s ahead.
  double lead = 0.0;
  models::State x = x_now;
  const Plan& ocp_plan = solver_->plan();
  // Only a fresh prediction that starts near the vehicle (an unusable solve leaves an older one).
  if (params_.reference.plan_async && params_.reference.replan_lead_s > 0 &&
      x_now.segment<3>(models::kV).norm() > kLeadMinSpeedMps && ocp_plan.valid() &&
      ocp_plan.x.size() == ocp_plan.u.size() + 1 &&
      t_s - ocp_plan.t0_s <= kLeadMaxAgeS &&
      (ocp_plan.x.front().segment<3>(kP) - x_now.segment<3>(kP)).norm() <= kLeadMaxStartErrorM) {
    lead = std::min(params_.reference.replan_lead_s, ocp_plan.end_s() - t_s);
    const models::State ahead = ocp_plan.state_at(t_s + lead);
    if (lead > 0 && ahead.allFinite())
      x = ahead;
    else
      lead = 0.0;
  }
  planner::Problem p;
  p.start = x;
  const auto& ordered = sequencer_.ordered();
  for (int i = sequencer_.reached(); i < sequencer_.total(); ++i) p.targets_W.push_back(ordered[static_cast<std::size_t>(i)]);
  p.obstacles = mission_.obstacles;
  p.arena = mission_.arena;
  planner::PlannerParams pp = params_.planner;
  pp.order = "given";  // the sequencer's order
  planner::Certifier judge;
  if (params_.reference.certify) {
    safety::SafetyParams sp;  // the monitor's defaults, the mission's arena as its geofence
    sp.follow_plan = params_.reference.certify_follow;
    sp.set_geofence(mission_.arena);
    judge = safety::plan_certifier(sp, vehicle_, mission_.obstacles, pp.certify_tracking_margin_m);
  }
  if (!params_.reference.plan_async) {
    const auto w0 = std::chrono::steady_clock::now();
    planner::PlanResult r = plan_with_fallback(p, pp, vehicle_, judge);
    plan_latency_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    use_plan(std::move(r), t_s, x);
    return true;
  }
  // Everything by value: the worker shares nothing with the control loop. It runs at a
  // lower priority (nice + plan_nice) so the control loop's solves take the cores first.
  auto point_mass = std::make_shared<std::promise<planner::PlanResult>>();
  point_mass_future_ = params_.reference.point_mass_first ? point_mass->get_future() : std::future<planner::PlanResult>{};
  plan_future_ = std::async(std::launch::async, [p, pp, vp = vehicle_, judge, nice = params_.reference.plan_nice,
                                                 point_mass] {
    lower_thread_priority(nice);
    bool told = false;  // the relaxed second try would tell again
    return plan_with_fallback(p, pp, vp, judge, [&](const planner::PlanResult& pm) {
      if (!told) point_mass->set_value(pm);
      told = true;
    });
  });
  plan_t_req_s_ = t_s + lead;
  plan_lead_s_ = lead;
  plan_x_req_ = x;
  plan_future_generation_ = plan_generation_;
  return true;
}

bool NmpcController::adopt_plan(double t_s, const models::State& x) {
  const auto ready = [](const std::future<planner::PlanResult>& f) {
    return f.valid() && f.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  };
  if (!ready(plan_future_)) {
    // The point mass first, flown from where the plan was asked for (a hover until then).
    if (!ready(point_mass_future_) || plan_future_generation_ != plan_generation_) return false;
    planner::PlanResult pm;
    try {
      pm = point_mass_future_.get();
    } catch (const std::future_error&) {  // the worker ended before a point mass (a bad mission)
      return false;
    }
    pm.full = pm.point_mass;
    plan_latency_s_ = t_s - plan_t_req_s_ + plan_lead_s_;
    use_plan(std::move(pm), plan_t_req_s_, plan_x_req_);
    interim_ = !hold_only_;
    return true;
  }
  // Planned from a predicted state: flown from the time it predicted (the old plan until then).
  if (t_s < plan_t_req_s_ && plan_future_generation_ == plan_generation_) return false;
  point_mass_future_ = {};
  planner::PlanResult r;
  try {
    r = plan_future_.get();
  } catch (const std::exception& e) {  // Ipopt could not start: say so, and hold
    r = planner::PlanResult{};
    r.status = planner::PlanStatus::kNoSolution;
    r.reason = std::string("the planner failed: ") + e.what();
  }
  if (plan_future_generation_ != plan_generation_) {  // for an earlier mission: ask again
    plan_pending_ = true;
    interim_ = false;
    return false;
  }
  const bool interim = interim_;
  interim_ = false;
  plan_latency_s_ = t_s - plan_t_req_s_ + plan_lead_s_;
  if (interim && r.ok()) {
    if (swap_in_full(r, x)) return true;
    // The vehicle is too far from the full plan: plan again from here, flying the point
    // mass (then the new one) meanwhile.
    ++replans_;
    plan_why_ = "replan: the vehicle too far from the full plan";
    interim_ = plan_trajectory(t_s, x);
    return false;
  }
  // A mission that cannot be flown holds where the vehicle is, if it was already flying.
  use_plan(std::move(r), interim ? t_s : plan_t_req_s_, interim ? x : plan_x_req_);
  return true;
}

bool NmpcController::swap_in_full(planner::PlanResult& result, const models::State& x) {
  // Both trajectories start where the plan was asked for and pass the same targets; the
  // full one is a little slower. Its point closest to the vehicle, near the point mass's
  // time, is where the reference continues.
  const planner::Trajectory& full = result.full;
  double best = std::numeric_limits<double>::infinity(), tau = 0.0;
  for (double c = 0.0; c <= full.duration_s(); c += 0.0025) {
    const double d = (full.state_at(c).segment<3>(kP) - x.segment<3>(kP)).squaredNorm();
    if (d < best) best = d, tau = c;
  }
  if (std::sqrt(best) > params_.reference.replan_distance_m) return false;
  const double t0 = traj_t0_s_, last = last_t_s_;
  planned_ = std::move(result);
  traj_t0_s_ = t0;
  tau_s_ = tau;
  last_t_s_ = last;
  hold_only_ = false;
  share_plan();
  return true;
}

void NmpcController::share_plan() {
  auto t = std::make_shared<control::PlannedTrajectory>();
  if (planned_.ok()) *t = safety::sampled_trajectory(planned_.full);
  t->id = ++plan_ids_;
  t->ok = planned_.ok() && !t->t_s.empty();
  if (!planned_.ok())
    t->status = std::string(planner::plan_status_text(planned_.status)) + ": " + planned_.reason;
  t->planned_s = planned_.planned_s;
  t->latency_s = plan_latency_s_;
  t->why = plan_why_;
  shared_plan_ = std::move(t);
}

void NmpcController::use_plan(planner::PlanResult result, double t_req_s, const models::State& x_req) {
  planned_ = std::move(result);
  traj_t0_s_ = t_req_s;
  tau_s_ = 0.0;
  last_t_s_ = t_req_s;
  hold_only_ = !planned_.ok();
  share_plan();
  if (hold_only_) {
    hold_W_ = x_req.segment<3>(kP);
    hold_text_ = std::string("mission cannot be flown: ") + planner::plan_status_text(planned_.status) + ": " +
                 planned_.reason + "; holding";
  }
}

void NmpcController::hold_reference() {
  // In place (the vectors keep their capacity): this runs every tick while holding.
  const std::size_t n = static_cast<std::size_t>(params_.ocp.N + 1);
  ref_.x.clear();
  ref_.u.clear();
  ref_.p_W.assign(n, hold_W_);
  ref_.position_scale.assign(n, 1.0);
  ref_.velocity_scale.assign(n, 1.0);
}

void NmpcController::trajectory_reference(double t_s, const models::State& x) {
  const int N = params_.ocp.N;
  const double dt = params_.ocp.dt_s;
  auto& R = ref_;
  const planner::Trajectory& tr = planned_.full;
  if (hold_only_ || tr.empty()) {
    // No solution from where it was (e.g. a replan at speed): asked again from here, at
    // most every kRetryNoSolutionS, while targets are left.
    if (hold_only_ && planned_.status == planner::PlanStatus::kNoSolution && !sequencer_.complete() &&
        t_s - traj_t0_s_ >= kRetryNoSolutionS) {
      plan_why_ = "retry: no solution from where it was";
      if (plan_trajectory(t_s, x)) ++replans_;
    }
    hold_reference();
    return;
  }
  // Off the reference by more than the replan distance, or the trajectory over with
  // targets left: plan again from here through the targets not reached.
  // Re-timing: the trajectory's time advances with the clock, but to the point closest to
  // the vehicle (never backwards, at most 50 ms ahead of the clock), so a vehicle that lags
  // (motor lag, drag) is not pulled along a reference running away from it.
  const double nominal = tau_s_ + (t_s - last_t_s_);
  double tau = nominal;
  if (params_.reference.retime) {
    double best = std::numeric_limits<double>::infinity();
    for (double c = tau_s_; c <= nominal + 0.05; c += 0.0025) {
      const double d = (tr.state_at(c).segment<3>(kP) - x.segment<3>(kP)).squaredNorm();
      if (d < best) best = d, tau = c;
    }
  }
  tau_s_ = tau;
  last_t_s_ = t_s;
  const double t_rel = tau_s_;
  const double off = (tr.state_at(t_rel).segment<3>(kP) - x.segment<3>(kP)).norm();
  // (Re-timed, t_rel stops at the trajectory's end while the vehicle hovers there: the end
  // counts as over; and so does the clock kEndGraceS past the end, for re-timing may hold
  // t_rel short of it where the brake leg barely moves: a vehicle that had missed a target
  // hovered there, off no reference, for 20 s.)
  const bool over = t_rel >= tr.duration_s() - 1e-3 || t_s - traj_t0_s_ >= tr.duration_s() + kEndGraceS;
  if (!sequencer_.complete() && (off > params_.reference.replan_distance_m || over) &&
      t_s - traj_t0_s_ >= kMinReplanIntervalS && !plan_future_.valid()) {
    ++replans_;
    plan_why_ = off > params_.reference.replan_distance_m
                    ? "replan: " + std::to_string(static_cast<int>(std::lround(off * 100))) + " cm off the reference"
                    : "replan: the trajectory ended with " + std::to_string(sequencer_.total() - sequencer_.reached()) +
                          " target(s) left";
    plan_trajectory(t_s, x);  // async: the current trajectory is flown until the new one is ready
    if (hold_only_ || planned_.full.empty()) {
      hold_reference();
      return;
    }
  }
  const planner::Trajectory& t = planned_.full;
  R.x.resize(static_cast<std::size_t>(N + 1));
  R.u.resize(static_cast<std::size_t>(N));
  R.p_W.resize(static_cast<std::size_t>(N + 1));
  R.position_scale.assign(static_cast<std::size_t>(N + 1), 1.0);
  R.velocity_scale.assign(static_cast<std::size_t>(N + 1), 1.0);
  for (int k = 0; k <= N; ++k) {
    const double tk = tau_s_ + k * dt;
    models::State xr = t.state_at(tk);
    models::normalize_quaternion(xr);
    R.x[static_cast<std::size_t>(k)] = xr;
    R.p_W[static_cast<std::size_t>(k)] = xr.segment<3>(kP);
    if (k < N) R.u[static_cast<std::size_t>(k)] = t.input_at(tk);
  }
  if (params_.reference.pass_weight > 1.0)
    for (const double pass : planned_.full.pass_t_s) {
      const double k = (pass - tau_s_) / dt;
      if (k < 0.5 || k > N + 0.5) continue;
      R.position_scale[static_cast<std::size_t>(std::lround(k))] = params_.reference.pass_weight;
    }
}

void NmpcController::build_reference(double t_s, const models::State& x) {
  if (params_.reference.mode == "trajectory") {
    if (params_.reference.plan_async) adopt_plan(t_s, x);
    if (plan_pending_ && plan_trajectory(t_s, x)) plan_pending_ = false;
    trajectory_reference(t_s, x);
    return;
  }
  const int N = params_.ocp.N;
  const Eigen::Vector3d* cur = sequencer_.current();
  const Eigen::Vector3d target = cur ? *cur : hold_W_;
  const Eigen::Vector3d* nxt = sequencer_.complete() ? nullptr : sequencer_.next();
  const ReferenceParams& rp = params_.reference;
  auto& R = ref_;
  const bool through = rp.pass_through && nxt != nullptr;
  const double vel_here = !rp.pass_through ? 1.0 : (through ? rp.through_velocity_scale : rp.final_velocity_scale);
  for (int k = 0; k <= N; ++k) {
    R.p_W[static_cast<std::size_t>(k)] = target;
    R.position_scale[static_cast<std::size_t>(k)] = 1.0;
    R.velocity_scale[static_cast<std::size_t>(k)] = vel_here;
  }
  if (!through) return;
  // Gate: the previous plan's node closest to the current target (time-shifted to now).
  const Plan& plan = solver_->plan();
  if (!plan.valid()) return;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < plan.x.size(); ++k) {
    const double d = (plan.x[k].segment<3>(kP) - target).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  (void)x;
  if (best < 0 || best_d > rp.capture_radius_m) return;
  const double shift = (t_s - plan.t0_s) / plan.dt_s;
  const int gate = std::clamp(static_cast<int>(std::lround(best - shift)), 1, N);
  const bool next_is_last = sequencer_.reached() + 2 >= sequencer_.total();
  const double vel_after = next_is_last ? rp.final_velocity_scale : rp.through_velocity_scale;
  R.position_scale[static_cast<std::size_t>(gate)] = rp.gate_weight;
  for (int k = gate + 1; k <= N; ++k) {
    R.p_W[static_cast<std::size_t>(k)] = *nxt;
    R.velocity_scale[static_cast<std::size_t>(k)] = vel_after;
  }
}

models::Input NmpcController::safety_net(const models::Input& u) {
  models::Input out = u;
  bool clamped = false;
  const double lo = vehicle_.motor_force_min_N, hi = vehicle_.motor_force_max_N;
  for (int i = 0; i < models::kNu; ++i) {
    if (!std::isfinite(out[i])) {
      out[i] = vehicle_.hover_force_N();
      clamped = true;
    } else if (out[i] < lo - 1e-6 || out[i] > hi + 1e-6) {
      clamped = true;
    }
    out[i] = std::clamp(out[i], lo, hi);
  }
  if (clamped) {
    ++clamps_;
    status_.text += "; clamped";
  }
  return out;
}

models::Input NmpcController::fallback(double t_s, const std::string& why) {
  ++fallbacks_;
  status_.fallback_used = true;
  const Plan& plan = solver_->plan();
  const bool have = plan.valid() && t_s - plan.t0_s < plan.dt_s * static_cast<double>(plan.u.size());
  status_.text = "fallback: " + why + (have ? " (shifted previous plan)" : " (no plan: hover thrust)");
  return have ? solver_->plan_input_at(t_s) : models::hover_input(vehicle_);
}

void NmpcController::update_path() {
  const Plan& plan = solver_->plan();
  path_.clear();
  for (std::size_t k = 0; k < plan.x.size(); ++k) {
    control::PathPoint pt;
    pt.t_s = plan.t0_s + static_cast<double>(k) * plan.dt_s;
    pt.p_W = plan.x[k].segment<3>(kP);
    pt.q_WB = plan.x[k].segment<4>(models::kQ);
    path_.push_back(pt);
  }
}

models::Input NmpcController::update(double t_s, const models::State& x) {
  status_.fallback_used = false;
  if (!x.allFinite() || !std::isfinite(t_s)) {
    status_.solve_time_ms = 0.0;
    status_.iterations = 0;
    return safety_net(fallback(t_s, "non-finite state"));
  }
  sequencer_.update(x.segment<3>(kP));
  models::State x0 = x;
  models::normalize_quaternion(x0);
  models::Input u;
  try {
    build_reference(t_s, x0);
    last_ = solver_->solve(t_s, x0, ref_);
    ++solves_;
    status_.solve_time_ms = last_.solve_ms;
    status_.iterations = last_.iterations;
    status_.solver_status = last_.ipopt_status;
    status_.cost = last_.cost;
    if (last_.usable) {
      u = solver_->plan().u.front();
      status_.text = hold_only_ ? hold_text_ + "; " + last_.text : last_.text;
      if (params_.reference.mode == "trajectory" && planned_.full.empty() && !hold_only_)
        status_.text = "planning the trajectory (hovering); " + status_.text;
      else if (interim_)
        status_.text = "flying the point mass (full model planning); " + status_.text;
      if (params_.validate_every > 0 && cvode_ && solves_ % params_.validate_every == 0) {
        status_.validation_error_m = validate_plan_cvode(*cvode_, x0, solver_->plan());
        if (!(status_.validation_error_m <= params_.validation_warn_m)) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "; CVODE deviation %.3f m above %.3f m", status_.validation_error_m,
                        params_.validation_warn_m);
          status_.text += buf;
        }
      }
    } else {
      char buf[64];
      std::snprintf(buf, sizeof buf, " (violation %.2g)", last_.max_violation);
      u = fallback(t_s, last_.text + buf);
    }
  } catch (const std::exception& e) {
    u = fallback(t_s, std::string("exception: ") + e.what());
  } catch (...) {
    u = fallback(t_s, "unknown exception");
  }
  update_path();
  return safety_net(u);
}

}  // namespace vlrr::nmpc
