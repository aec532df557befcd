// The time-optimal mission planner (no DDS in here): the minimum-time trajectory of the
// full quadrotor model through a mission's targets, warm-started from a point-mass solution.
//
// Inputs : a Problem (start state, targets in world metres, obstacles, arena box), the
//          vehicle (models/params.hpp) and PlannerParams (margins, limits, order).
// Outputs: a PlanResult: the order flown, the point-mass and full-model trajectories
//          (states at nodes, inputs held between them), the time at which the last target is
//          passed (`planned_s`, at speed: no stop is required there), the solve times, and a
//          status naming the target and the reason when the mission cannot be flown.
// Formulation (multiple shooting, per-leg free times, as the physical-limit OCP of
//   shared/design/TARGETS.md): leg i (start or target i−1 to target i) has `nodes_per_leg`
//   RK4 intervals of length T_i / nodes_per_leg, T_i a variable;
//   min  Σ T_i + brake_weight·T_brake + smoothing·Σ ||Δu||²/u_scale²
//   s.t. x_{n+1} = rk4(x_n, u_n, T_leg(n)/M),  x_0 = start,
//        ||p(end of leg i) − target_i||² <= pass_tolerance_m²,
//        horizontal distance to every obstacle's axis >= world::keep_out_radius_m(o,
//          vehicle radius, keep_out_margin_m) on every node (obstacles are treated as
//          infinitely tall: conservative above a mast's top),
//        the arena box shrunk by the vehicle radius + arena_margin_m, z >= min_altitude_m,
//        the tilt cone q_x² + q_y² <= sin²(tilt/2) (no per-axis bound besides: it would
//        be active with the cone along an axis, a degenerate pair), body rates, |v| per axis,
//        motor forces in [max(min, motor_floor·max), thrust_margin·max];
//   optionally (stoppable) p_xy + v_xy·(lead + |v_xy|/(2a)) inside the arena less the vehicle
//   radius and stop_margin_m on every node (the monitor's brake, world::BrakeModel);
//   optionally (brake_to_stop) a last leg after the last target ending at rest, level, inside
//   the same constraints: the trajectory then always ends in a state the vehicle can hold.
//   The point-mass problem is the same with p'' = a, ||a + g e_z|| <= thrust_margin·4·u_max/m
//   and the thrust inside the tilt cone; it is a lower bound of the full model's time.
// Order: "given", or "fastest": every order (up to 7 targets) ranked by a straight-line
//   rest-to-rest estimate, the best `orders_point_mass` solved as point masses, the best
//   `orders_full` of those with the full model.
// Certified (plan() with a Certifier, e.g. the safety monitor's rollout rule): the plan is
//   judged, and the nodes around every refused interval get a larger keep-out (when the
//   refusal names a keep-out) or a larger fence inset of their stopping point (or of their
//   position, when not stoppable), then the full model is solved again from the last plan;
//   at most certify_rounds times. The result says whether the last plan was certified.
#pragma once

#include <functional>

#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "models/world/world.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/scene/scene.hpp"

namespace vlrr::planner {

struct PlannerParams {
  int nodes_per_leg = 40;          // RK4 intervals per leg (the brake leg too)
  int point_mass_nodes_per_leg = 10;  // intervals per leg of the point-mass solve (exact
                                      // discretisation; resampled to nodes_per_leg)
  double thrust_margin = 0.85;     // [-] motor forces <= this · motor_force_max_N (1: the physical limit)
  // [-] full model: motor forces >= this · motor_force_max_N (0: the vehicle's minimum). A
  // floor (and a ceiling below 1) leaves torque both ways for a tracker's feedback: a
  // time-optimal plan with motors at 0 has none to correct a roll error with.
  double motor_floor = 0.0;
  double keep_out_margin_m = 0.10; // [m] beyond obstacle radius + vehicle radius
  double arena_margin_m = 0.05;    // [m] beyond the vehicle radius inside the arena box
  double pass_tolerance_m = 0.10;  // [m] a target is passed within this (inside the acceptance radius)
  double tilt_max_deg = 60.0;      // [deg] tilt cone of the full model (the point mass's thrust cone too)
  double rate_max_rps = 8.0;       // [rad/s] roll and pitch rate
  double yaw_rate_max_rps = 3.0;   // [rad/s]
  double velocity_max_mps = 10.0;  // [m/s] per axis
  double min_altitude_m = 0.25;    // [m] (a start below it lowers the bound to the start's height)
  bool brake_to_stop = true;       // append a leg that ends at rest after the last target
  // Stoppable: on every node the monitor's brake (world::BrakeModel) stops the vehicle
  // inside the arena less the vehicle radius and stop_margin_m, per horizontal axis:
  // p + v·(lead + |v|/(2a)) in the box. So a nominal plan never asks the monitor for a
  // brake it cannot make (GEOFENCE vetoes).
  bool stoppable = false;
  double stop_accel_mps2 = world::BrakeModel{}.accel_mps2;  // [m/s²]
  double stop_jerk_mps3 = world::BrakeModel{}.jerk_mps3;    // [m/s³]
  double stop_reaction_s = world::BrakeModel{}.reaction_s;  // [s]
  double stop_turn_s = world::BrakeModel{}.turn_s;          // [s]
  double stop_margin_m = 0.05;                              // [m]
  // Certification (plan() with a Certifier): rounds of local tightening, and by how much
  // round k (1, 2, ...) widens, k × step, the keep-out / the fence inset of the nodes from
  // lookback before to lookahead after a refused interval (the judge's brake lasts ~0.3 s).
  int certify_rounds = 4;
  double certify_keep_out_step_m = 0.03;  // [m]
  double certify_fence_step_m = 0.05;     // [m]
  double certify_lookback_s = 0.05;       // [s]
  double certify_lookahead_s = 0.30;      // [s]
  double certify_max_slowdown = 1.25;     // [-] a round's plan slower than this × the first ends the rounds
  // [m] the judge's keep-outs and fence tightened by this (room for tracking error; 0: the
  // plan's own keep-out and stop margins, beyond the monitor's, are that room)
  double certify_tracking_margin_m = 0.0;
  double brake_weight = 0.1;       // [-] weight of the brake leg's time in the cost
  double smoothing = 1e-3;         // [s] weight of Σ ||u_{n+1} − u_n||² / u_scale² (regularises bang-bang arcs)
  std::string order = "given";     // "given" or "fastest"
  int orders_point_mass = 6;       // "fastest": orders solved as point masses
  int orders_full = 1;             // "fastest": of those, orders solved with the full model
  int max_iter = 1000;             // Ipopt iterations per solve
  double max_cpu_time_s = 20.0;    // [s] Ipopt CPU time per solve
  double tol = 1e-6;               // Ipopt tol
  // KKT solvers: the in-house dense-assembled LDLᵀ (participants/lib/ldl) is 1.5-4x faster
  // on the point mass's few hundred rows; MUMPS 3-6x faster on the full model's thousands.
  std::string point_mass_linear_solver = "ldl";  // ldl or mumps
  std::string linear_solver = "mumps";           // the full model's: ldl or mumps

  template <class V>
  void visit(V& v) {
    v("nodes_per_leg", nodes_per_leg, in_range(4, 400));
    v("point_mass_nodes_per_leg", point_mass_nodes_per_leg, in_range(2, 400));
    v("thrust_margin", thrust_margin, in_range(0.3, 1.0));
    v("motor_floor", motor_floor, in_range(0.0, 0.5));
    v("keep_out_margin_m", keep_out_margin_m, at_least(0.0));
    v("arena_margin_m", arena_margin_m, at_least(0.0));
    v("pass_tolerance_m", pass_tolerance_m, greater_than(0.0));
    v("tilt_max_deg", tilt_max_deg, in_range(1.0, 89.0));
    v("rate_max_rps", rate_max_rps, greater_than(0.0));
    v("yaw_rate_max_rps", yaw_rate_max_rps, greater_than(0.0));
    v("velocity_max_mps", velocity_max_mps, greater_than(0.0));
    v("min_altitude_m", min_altitude_m, at_least(0.0));
    v("brake_to_stop", brake_to_stop);
    v("stoppable", stoppable);
    v("stop_accel_mps2", stop_accel_mps2, greater_than(0.0));
    v("stop_jerk_mps3", stop_jerk_mps3, greater_than(0.0));
    v("stop_reaction_s", stop_reaction_s, at_least(0.0));
    v("stop_turn_s", stop_turn_s, at_least(0.0));
    v("stop_margin_m", stop_margin_m, at_least(0.0));
    v("certify_rounds", certify_rounds, in_range(0, 20));
    v("certify_keep_out_step_m", certify_keep_out_step_m, at_least(0.0));
    v("certify_fence_step_m", certify_fence_step_m, at_least(0.0));
    v("certify_lookback_s", certify_lookback_s, at_least(0.0));
    v("certify_lookahead_s", certify_lookahead_s, at_least(0.0));
    v("certify_max_slowdown", certify_max_slowdown, at_least(1.0));
    v("certify_tracking_margin_m", certify_tracking_margin_m, at_least(0.0));
    v("brake_weight", brake_weight, at_least(0.0));
    v("smoothing", smoothing, at_least(0.0));
    v("order", order, one_of({"given", "fastest"}));
    v("orders_point_mass", orders_point_mass, in_range(1, 5040));
    v("orders_full", orders_full, in_range(1, 5040));
    v("max_iter", max_iter, in_range(1, 100000));
    v("max_cpu_time_s", max_cpu_time_s, greater_than(0.0));
    v("tol", tol, greater_than(0.0));
    v("point_mass_linear_solver", point_mass_linear_solver, one_of({"ldl", "mumps"}));
    v("linear_solver", linear_solver, one_of({"ldl", "mumps"}));
  }
};

// The physical limit's settings (shared/design/TARGETS.md): full thrust, keep-out = obstacle
// + vehicle radius, 0.15 m acceptance, no arena margin, no brake leg, and no tilt or rate
// limit (89°, 50 rad/s: only the motor forces bound the vehicle, as in the independent
// CasADi solution the figures come from).
PlannerParams physical_limit_params(PlannerParams base = {});

struct Problem {
  models::State start = models::hover_state();
  std::vector<Eigen::Vector3d> targets_W;  // [m] world
  std::vector<world::Obstacle> obstacles;
  world::ArenaBox arena;
};

// The scene's mission as the planner sees it: hover at the scene's start, the targets at
// the flight altitude in the scene's order, the true obstacles, the arena.
Problem problem_from_scene(const Scene& scene);

// A planned trajectory: states at t_s[n] (n = 0..N), inputs u[n] held over [t_s[n], t_s[n+1]).
// Point-mass trajectories carry the attitude of their thrust direction, zero rates, and
// equal motor forces of their thrust (what a full-model warm start needs).
struct Trajectory {
  std::vector<double> t_s;
  std::vector<models::State> x;
  std::vector<models::Input> u;
  std::vector<double> leg_s;     // [s] leg durations (targets' legs, then the brake leg if any)
  std::vector<double> pass_t_s;  // [s] when each target (in flown order) is passed
  double duration_s() const { return t_s.empty() ? 0.0 : t_s.back(); }
  bool empty() const { return x.empty(); }
  // State at time t (linear between nodes, held after the end) and input in force at t.
  models::State state_at(double t) const;
  models::Input input_at(double t) const;
};

enum class PlanStatus { kOk, kTargetInKeepOut, kTargetOutsideArena, kStartInvalid, kNoTargets, kNoSolution };
const char* plan_status_text(PlanStatus s);

struct SolveStats {
  double solve_ms = 0.0;  // [ms] wall clock
  int iterations = 0;
  int ipopt_status = 0;
  bool converged = false;
  double max_violation = 0.0;  // largest constraint violation at the returned point
};

// What a judge of plans (the caller's: the planner depends on none) refuses: a plan-time
// interval, and whether for a keep-out, for the fence, or both.
struct Refusal {
  double from_s = 0.0, to_s = 0.0;  // [s]
  bool keep_out = false;
  bool fence = false;
};
using Certifier = std::function<std::vector<Refusal>(const Trajectory&)>;

struct PlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  std::string reason;      // empty when kOk
  int failed_target = -1;  // index in the Problem's targets, when the status names one
  std::vector<int> order;  // Problem target indices in flown order
  double point_mass_s = 0.0;  // [s] point-mass time to the last target
  double planned_s = 0.0;     // [s] full-model time to the last target (at speed)
  SolveStats point_mass_stats, full_stats;
  double order_ms = 0.0;      // [ms] ranking the orders, point-mass solves included
  Trajectory point_mass, full;
  // With a Certifier: whether the judge passed the returned plan, the rounds of tightening
  // it took, and what the judge still refuses (empty when certified).
  bool certified = false;
  int certify_rounds = 0;
  std::vector<Refusal> refusals;
  bool ok() const { return status == PlanStatus::kOk; }
};


// Checks what no solver can fix: targets inside a keep-out or outside the arena, a
// non-finite start. kOk and an empty reason when none.
PlanResult check_problem(const Problem& p, const PlannerParams& pp, const models::VehicleParams& vp);

// The point-mass minimum-time trajectory in the given order (indices into p.targets_W).
Trajectory plan_point_mass(const Problem& p, const std::vector<int>& order, const PlannerParams& pp,
                           const models::VehicleParams& vp, SolveStats* stats = nullptr);
// The full-model minimum-time trajectory in the order, warm-started from `warm` (a
// point-mass or earlier full trajectory with the same legs and nodes_per_leg).
// Per-node extra keep-out radius and fence inset ([m], nodes 0..N) may be given.
struct NodeMargins {
  std::vector<double> keep_out_m, fence_m;
};
Trajectory plan_full(const Problem& p, const std::vector<int>& order, const Trajectory& warm,
                     const PlannerParams& pp, const models::VehicleParams& vp, SolveStats* stats = nullptr,
                     const NodeMargins* margins = nullptr);

// Everything: check, order, point mass, full model, and with a certifier the rounds of
// certification. Never throws for a bad mission (the status says why); throws
// std::runtime_error if Ipopt cannot start. on_point_mass, if given, is called (on the
// calling thread) as soon as the best order's point mass is solved, before the full model:
// a PlanResult with status kOk, the order, point_mass, point_mass_s, point_mass_stats and
// order_ms, and `full` empty (a caller can fly the point mass while the full model solves).
using PointMassReady = std::function<void(const PlanResult&)>;
PlanResult plan(const Problem& p, const PlannerParams& pp, const models::VehicleParams& vp,
                const Certifier& certify = {}, const PointMassReady& on_point_mass = {});

// The largest |rk4(x_n, u_n, t_{n+1} − t_n) − x_{n+1}| over the trajectory (the dynamics residual).
double dynamics_residual(const Trajectory& t, const models::VehicleParams& vp);

}  // namespace vlrr::planner
