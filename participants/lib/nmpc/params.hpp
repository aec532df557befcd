// Parameters of the point-to-point NMPC (no DDS in here).
//
// Inputs : a YAML map (section "nmpc" by convention) whose optional key `preset` names the
//          base (`paper` or `default`, see nmpc_preset()); every other key overrides it.
// Outputs: NmpcParams, every field in SI units (angles in degrees where the key says so).
// Invariants after loading: N >= 2, dt > 0, weights >= 0, limits > 0; unknown keys and
//          values out of range are a ConfigError naming file, key and line.
#pragma once

#include <array>
#include <string>
#include <type_traits>
#include <vector>

#include "participants/lib/base/config.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/planner/planner.hpp"

namespace vlrr::nmpc {

// The optimal control problem: horizon, cost, limits.
struct OcpParams {
  int N = 12;          // shooting intervals
  double dt_s = 0.10;  // [s] interval length (RK4 step of the prediction model)

  // Stage cost ||x_k − x_r||²_Q + ||u_k − u_hover||²_R, k = 0..N−1 (as the paper).
  double q_position = 25.0;  // per axis, [1/m²]
  double q_velocity = 5.0;   // per axis
  double q_attitude = 25.0;  // on each of the 4 quaternion components (x_r: identity)
  double q_rate = 5.0;       // per body axis
  double r_input = 0.1;      // per motor, [1/N²]
  // Terminal cost ||x_N − x_r||²_{factor·Q} (0: none, as the paper's sum stops at N−1).
  double terminal_factor = 0.0;

  // The paper's obstacle penalty, made smooth and finite: gain·exp(−d²/(2σ²)) per node and
  // obstacle, d the horizontal distance to the obstacle's axis.
  double obstacle_gain = 10.0;
  double obstacle_sigma_m = 0.35;  // [m]
  // Hard keep-out per obstacle and node k >= keep_out_first_node:
  // d² >= (obstacle radius + vehicle radius + keep_out_margin_m)².
  bool keep_out = true;
  double keep_out_margin_m = 0.12;  // [m] above the safety monitor's 0.05: tracking error (drag, lag) stays inside it
  // Node 1 (one dt after the measured state) is not constrained by default: its position is
  // fixed by x0 to within about a centimetre (the inputs cannot turn the vehicle in one
  // step), so when drag or motor lag have carried the vehicle a little into the margin band
  // while it skirts an obstacle, a keep-out row on node 1 makes the NLP locally infeasible:
  // the solves stall at the cap with exploding multipliers, tick after tick (scene 1,
  // paper preset: ~20 consecutive fallbacks per obstacle pass). Nodes 2..N keep the hard
  // keep-out; the plant's clearance stays above the monitor's margin (scene 1: 0.10 m).
  int keep_out_first_node = 2;
  // Chord-aware keep-out: d² − (keep_out_chord_factor·dt·|v_xy|)² >= r². Two nodes that each
  // meet it with factor 0.5 keep the straight segment between them (|v|·dt long) outside r
  // too; nodes-only (0) lets a fast plan cut the keep-out between two nodes (the default
  // preset at 6 m/s: 5 cm deep, so the monitor vetoed every plan past obstacle 2).
  double keep_out_chord_factor = 0.0;

  // State bounds on nodes 1..N (node 0 is the measured state).
  double min_altitude_m = 0.25;  // [m] above the floor
  // Below the minimum altitude (on the floor before take-off, or pushed down), the bound on
  // node k is only what a climb at this acceleration from the measured height and vertical
  // velocity reaches by t_k (never above min_altitude_m, never below the floor): node 1 is
  // fixed by x_0 to within a few centimetres, so a flat 0.25 m bound from the floor is
  // infeasible and the vehicle could never take off. 4.9 m/s² (g/2) is what full thrust
  // (3·weight) still gives at 60° tilt.
  double climb_accel_mps2 = 4.9;
  double arena_margin_m = 0.05;  // [m] extra to the vehicle radius inside the arena box (the monitor's fence has none)
  double tilt_max_deg = 60.0;    // [deg] per axis: |q_x|, |q_y| <= sin(tilt/2)
  double rate_max_rps = 8.0;     // [rad/s] roll and pitch rate
  double yaw_rate_max_rps = 3.0; // [rad/s]
  double velocity_max_mps = 10.0;  // [m/s] per axis

  template <class V>
  void visit(V& v) {
    v("N", N, in_range(2, 200));
    v("dt_s", dt_s, in_range(0.005, 1.0));
    v("q_position", q_position, at_least(0.0));
    v("q_velocity", q_velocity, at_least(0.0));
    v("q_attitude", q_attitude, at_least(0.0));
    v("q_rate", q_rate, at_least(0.0));
    v("r_input", r_input, at_least(0.0));
    v("terminal_factor", terminal_factor, at_least(0.0));
    v("obstacle_gain", obstacle_gain, at_least(0.0));
    v("obstacle_sigma_m", obstacle_sigma_m, greater_than(0.0));
    v("keep_out", keep_out);
    v("keep_out_margin_m", keep_out_margin_m, at_least(0.0));
    v("keep_out_first_node", keep_out_first_node, in_range(1, 200));
    v("keep_out_chord_factor", keep_out_chord_factor, in_range(0.0, 2.0));
    v("min_altitude_m", min_altitude_m, at_least(0.0));
    v("climb_accel_mps2", climb_accel_mps2, at_least(0.0));
    v("arena_margin_m", arena_margin_m, at_least(0.0));
    v("tilt_max_deg", tilt_max_deg, in_range(1.0, 89.0));
    v("rate_max_rps", rate_max_rps, greater_than(0.0));
    v("yaw_rate_max_rps", yaw_rate_max_rps, greater_than(0.0));
    v("velocity_max_mps", velocity_max_mps, greater_than(0.0));
  }
  void validate(const ConfigPath& at) const;
};

// How Ipopt is run.
struct SolverParams {
  // exact: the Lagrangian Hessian with rk4_hessian contracted with the dynamics multipliers;
  // gauss_newton: the cost and keep-out Hessians only; limited_memory: Ipopt's L-BFGS.
  std::string hessian = "exact";
  // bounds: x_0 fixed by equal bounds (Ipopt removes it); equality: x_0 − x_meas = 0 rows.
  std::string initial_state = "bounds";
  int max_iter = 30;               // iteration cap per solve
  // [s] time cap per solve, checked after every Ipopt iteration (intermediate_callback).
  // Ipopt 3.11's own max_cpu_time counts from the first OptimizeTNLP of the application, so
  // it cannot cap ReOptimizeTNLP solves. 4 ms (was 8, the 100 Hz period minus margin): the
  // solves that reach it are the ones after a target switch, and with continue_capped
  // their iterate carries on over the next ticks (the capped plan is flown when feasible);
  // scene-1 lockstep p99 10.7 -> 4.5 ms (paper), fallbacks not more (with
  // OcpParams::keep_out_first_node 2; with node 1 constrained the 4 ms cap doubled them).
  double max_cpu_time_s = 0.004;
  std::string time_cap_clock = "cpu";  // cpu: this thread's CPU time; wall: steady clock
  // A cold solve (the first of a mission, or after reset) is not capped by the control
  // period: the vehicle hovers on its last command meanwhile.
  int max_iter_cold = 300;
  double max_cpu_time_cold_s = 0.5;
  double tol = 1e-5;               // Ipopt tol
  double acceptable_tol = 1e-3;    // Ipopt acceptable_tol
  // Ipopt acceptable_iter: stop at the first iterate within the acceptable tolerances
  // (Ipopt's 15 never triggers in a warm solve of a few iterations). Without it a warm solve
  // that has converged at mu_init_warm spends one more iteration only to lower mu below tol
  // (the plan moves by ~1e-4); scene-1 lockstep: 31 % fewer iterations in all (paper), the
  // same fallbacks and flights. The violation bound keeps "acceptable" plans as feasible as
  // usable_violation wants (Ipopt's default 1e-2 would not).
  int acceptable_iter = 1;
  double acceptable_constr_viol_tol = 1e-4;  // [model units] Ipopt acceptable_constr_viol_tol
  double constr_viol_tol = 1e-5;   // Ipopt constr_viol_tol
  double mu_init_cold = 0.1;       // barrier parameter of the first (cold) solve
  double mu_init_warm = 1e-4;      // barrier parameter of warm-started solves
  double warm_start_bound_push = 1e-6;
  double warm_start_mult_bound_push = 1e-6;
  // Ipopt warm_start_same_structure on ReOptimizeTNLP (keeps the NLP's and MUMPS's set-up).
  bool same_structure = true;
  bool warm_start_duals = true;    // warm start the multipliers too (else primal only)
  // A capped (iteration/CPU) solve is still used when its dynamics and keep-out violation
  // is below this; otherwise the shifted previous plan is.
  double usable_violation = 1e-3;
  // A capped solve that is not usable still seeds the next solve's warm start (its iterate
  // and multipliers, shifted in time), while the previous accepted plan is flown; off: the
  // next solve starts again from the last accepted solution.
  bool continue_capped = true;
  // After this many unusable solves in a row the next solve starts cold (hover at the
  // measured state, max_iter_cold): a warm start stuck in an infeasible basin (an iterate
  // from before the vehicle fell, was pushed, or the mission changed) is not kept for ever.
  // 25 ticks (0.25 s at 100 Hz) is above the longest run of capped solves after a target
  // switch in the scene lockstep flights. 0: never.
  int cold_after_failures = 25;
  int mumps_mem_percent = 5;
  int mumps_permuting_scaling = 7;  // MUMPS ICNTL(6) (Ipopt default 7)
  int mumps_pivot_order = 7;        // MUMPS ICNTL(7) (Ipopt default 7)
  int mumps_scaling = 77;           // MUMPS ICNTL(8) (Ipopt default 77)
  std::string nlp_scaling = "gradient-based";  // Ipopt nlp_scaling_method
  // ldl: the in-house sparse LDLᵀ of kkt_ldl.hpp (through Ipopt's MA27 interface, which
  // keeps its analysis across warm solves); mumps: Ipopt's MUMPS (mumps_* below).
  std::string linear_solver = "ldl";
  double ldl_pivtol = 1e-8;       // threshold of the LDLᵀ pivot test (Ipopt ma27_pivtol)

  template <class V>
  void visit(V& v) {
    v("hessian", hessian, one_of({"exact", "gauss_newton", "limited_memory"}));
    v("initial_state", initial_state, one_of({"bounds", "equality"}));
    v("max_iter", max_iter, in_range(1, 10000));
    v("max_cpu_time_s", max_cpu_time_s, greater_than(0.0));
    v("time_cap_clock", time_cap_clock, one_of({"cpu", "wall"}));
    v("max_iter_cold", max_iter_cold, in_range(1, 10000));
    v("max_cpu_time_cold_s", max_cpu_time_cold_s, greater_than(0.0));
    v("tol", tol, greater_than(0.0));
    v("acceptable_tol", acceptable_tol, greater_than(0.0));
    v("acceptable_iter", acceptable_iter, in_range(0, 1000));
    v("acceptable_constr_viol_tol", acceptable_constr_viol_tol, greater_than(0.0));
    v("constr_viol_tol", constr_viol_tol, greater_than(0.0));
    v("mu_init_cold", mu_init_cold, greater_than(0.0));
    v("mu_init_warm", mu_init_warm, greater_than(0.0));
    v("warm_start_bound_push", warm_start_bound_push, greater_than(0.0));
    v("warm_start_mult_bound_push", warm_start_mult_bound_push, greater_than(0.0));
    v("same_structure", same_structure);
    v("warm_start_duals", warm_start_duals);
    v("usable_violation", usable_violation, greater_than(0.0));
    v("continue_capped", continue_capped);
    v("cold_after_failures", cold_after_failures, in_range(0, 100000));
    v("mumps_mem_percent", mumps_mem_percent, in_range(1, 1000));
    v("mumps_permuting_scaling", mumps_permuting_scaling, in_range(0, 7));
    v("mumps_pivot_order", mumps_pivot_order, in_range(0, 7));
    v("mumps_scaling", mumps_scaling, in_range(-2, 77));
    v("nlp_scaling", nlp_scaling, one_of({"none", "gradient-based", "user-scaling", "equilibration-based"}));
    v("linear_solver", linear_solver, one_of({"ldl", "mumps"}));
    v("ldl_pivtol", ldl_pivtol, in_range(1e-16, 0.5));
  }
};

// How the controller picks the per-node reference.
struct ReferenceParams {
  // target: the per-node reference is the current target (the paper's point-to-point
  // scheme, pass_through below); trajectory: the planner's time-optimal trajectory through
  // every target (participants/lib/planner), tracked in time, states and inputs.
  std::string mode = "target";
  // trajectory: replan from the measured state through the targets not yet reached when
  // the vehicle is this far off the reference, or the trajectory ended with targets left.
  double replan_distance_m = 0.5;
  // trajectory: re-time the reference to the point of the trajectory closest to the vehicle
  // (never backwards, at most 50 ms ahead of the clock); off: indexed by the clock alone.
  bool retime = true;
  // trajectory: plan until the safety monitor's rollout rule (participants/lib/safety, with
  // its default settings and the mission's arena as the geofence) certifies the plan at
  // every 10 ms (planner certify_* rounds); a plan it still refuses is flown all the same.
  bool certify = false;
  // certify as a monitor that follows the plan judges (SafetyParams::follow_plan): its
  // fallback tracks the plan to its end instead of braking straight. True only if the
  // monitor flying the vehicle gets the plan (/vlrr/nmpc/trajectory) and follows it.
  bool certify_follow = false;
  // trajectory: plan on a worker thread and keep flying (the last trajectory, or a hover
  // where the plan was asked for) until it is ready: what a real-time node must do (the
  // DDS node sets it; a lockstep flight plans synchronously, so it is deterministic).
  bool plan_async = false;
  int plan_nice = 10;  // the worker's nice value above the control loop's (0: the same)
  // plan_async, replanning while flying (faster than 0.5 m/s): plan from where the vehicle
  // will be this long from now, the OCP's own prediction (at most its horizon), and fly the
  // new plan from then. From the state of the request instead, a plan ready a second later
  // starts where the vehicle no longer is, and the next replan follows (0: from the request).
  double replan_lead_s = 0.0;
  // plan_async: fly the planner's point mass (its warm start, ready in a few hundred ms) as
  // soon as it is solved, and swap the full model's plan in when that is ready, re-timed to
  // the point closest to the vehicle (replanned from where it is when that is farther than
  // replan_distance_m). Off (the default): hover until the full plan is ready. Measured over
  // DDS on scene 1 (fast preset): on, 8.2 and 27.7 s with 136 and 661 vetoes (the point mass
  // turns without rate limits, which the monitor's brake cannot certify, and the control
  // loop shares the cores with the full model's solve); off, 7.7 and 7.9 s with none.
  // Again at stop 29 (fast preset, over DDS): 2 of 4 flights stuck 60 s with 590-1472
  // vetoes, and in one the vehicle left the arena by 1.7 m: the point mass turns at 8.7 m/s
  // where the vehicle cannot, it falls off the monitor's tube, and the straight brake needs
  // 3.2 m from that speed. Do not fly it without a point mass the full model can track.
  bool point_mass_first = false;
  // Fly through intermediate targets: once the previous plan passes within capture_radius_m
  // of the current target (closest node k*), nodes after k* reference the next target,
  // node k* gets gate_weight × the position weight, and the velocity weight of nodes up to
  // k* is scaled by through_velocity_scale. Off: every node references the current target
  // (the paper's point-to-point scheme). Both presets leave it off (see default_preset()
  // in params.cpp for what it did in the lockstep flights).
  bool pass_through = false;
  double capture_radius_m = 0.5;         // [m]
  double gate_weight = 5.0;              // multiplier of q_position at the gate node
  double through_velocity_scale = 0.0;   // multiplier of q_velocity before the gate
  // Velocity weight scale while flying toward the last target (1: as q_velocity).
  double final_velocity_scale = 1.0;
  // trajectory: multiplier of q_position at the node nearest each of the plan's target passes
  // in the horizon (1: none). The planned path passes a target within pass_tolerance_m, but
  // the tracking error is largest there, at the turns (drag and motor lag the model lacks).
  double pass_weight = 1.0;

  template <class V>
  void visit(V& v) {
    v("mode", mode, one_of({"target", "trajectory"}));
    v("replan_distance_m", replan_distance_m, greater_than(0.0));
    v("retime", retime);
    v("certify", certify);
    v("certify_follow", certify_follow);
    v("plan_async", plan_async);
    v("plan_nice", plan_nice, in_range(0, 19));
    v("replan_lead_s", replan_lead_s, in_range(0.0, 5.0));
    v("point_mass_first", point_mass_first);
    v("pass_through", pass_through);
    v("capture_radius_m", capture_radius_m, greater_than(0.0));
    v("gate_weight", gate_weight, at_least(0.0));
    v("through_velocity_scale", through_velocity_scale, at_least(0.0));
    v("final_velocity_scale", final_velocity_scale, at_least(0.0));
    v("pass_weight", pass_weight, at_least(1.0));
  }
};

struct NmpcParams;
NmpcParams nmpc_preset(const std::string& name);

struct NmpcParams {
  std::string preset = "default";  // the base the other keys override (informational once loaded)
  OcpParams ocp;
  SolverParams solver;
  ReferenceParams reference;
  control::SequencerParams sequencer;
  planner::PlannerParams planner;  // reference.mode trajectory
  // CVODE check of the plan every k-th solve (0: never); warn above the bound.
  int validate_every = 0;
  double validation_warn_m = 0.05;  // [m]
  // Whether the OCP, the planner and the plan's certifier model the vehicle's drag
  // (vehicle.drag_coeff_N_per_mps); false: the paper's model, without drag.
  bool model_drag = false;

  template <class V>
  void visit(V& v) {
    v("preset", preset, one_of({"paper", "default", "fast"}));
    // Loading: the named preset is the base the keys that follow override.
    if constexpr (std::is_same_v<V, ConfigLoader>) *this = nmpc_preset(preset);
    v("ocp", ocp);
    v("solver", solver);
    v("reference", reference);
    v("sequencer", sequencer);
    v("planner", planner);
    v("validate_every", validate_every, in_range(0, 1e6));
    v("validation_warn_m", validation_warn_m, greater_than(0.0));
    v("model_drag", model_drag);
  }
};

// The named presets: "paper" (the author's public CasADi settings: N 12, dt 0.1 s,
// Q 25/5/25/5, R 0.1, penalty gain 10) and "default" (tuned for the fastest safe flights).
// Throws ConfigError for another name.
NmpcParams nmpc_preset(const std::string& name);
// The settings of a controller in a real loop (the DDS node), from those of a lockstep flight:
// it plans on a worker (reference.plan_async) and a cold solve (the first, or after
// cold_after_failures unusable ones) is capped as a warm one. A lockstep flight can afford
// max_cpu_time_cold_s (0.5 s); a real loop cannot: over DDS such solves stalled the proposals
// 0.2-0.3 s, the monitor flew the vehicle meanwhile, and it was off its plan when the
// controller came back. A capped cold solve seeds the next (solver.continue_capped), so it
// converges over a few ticks instead.
NmpcParams realtime_params(NmpcParams p);
std::vector<std::string> nmpc_preset_names();

// Loads `section` of a YAML file: `preset` (default "default") then overrides.
NmpcParams load_nmpc_params(const std::string& path, const std::string& section = "nmpc");
NmpcParams load_nmpc_params_string(const std::string& yaml_text, const std::string& name,
                                   const std::string& section = "nmpc");

}  // namespace vlrr::nmpc
