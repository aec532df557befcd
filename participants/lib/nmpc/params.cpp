#include "participants/lib/nmpc/params.hpp"

#include <algorithm>

namespace vlrr::nmpc {

void OcpParams::validate(const ConfigPath& at) const {
  if (keep_out_first_node > N) at.child("keep_out_first_node").fail("must be at most N (" + std::to_string(N) + ")");
}

namespace {

NmpcParams paper_preset() {
  NmpcParams p;
  p.preset = "paper";
  p.validate_every = 10;  // CVODE check of every 10th plan in NmpcStatus (~0.5 ms each)
  p.ocp.N = 12;
  p.ocp.dt_s = 0.10;
  p.ocp.q_position = 25.0;
  p.ocp.q_velocity = 5.0;
  p.ocp.q_attitude = 25.0;
  p.ocp.q_rate = 5.0;
  p.ocp.r_input = 0.1;
  p.ocp.terminal_factor = 0.0;
  p.ocp.obstacle_gain = 10.0;
  p.reference.pass_through = false;
  return p;
}

// Tuned on the lockstep flights of scenes 1 and 2 (plant drag, motor lag and noise on,
// seeds 1 to 3, the 8 ms CPU cap of a 100 Hz tick on a 2-core machine): see
// participants/lib/nmpc/lockstep.hpp and the report of issue 4. Compared with the paper:
//  - light velocity, attitude and rate weights (1, 1, 0.3 against 5, 25, 5) and a lighter
//    input weight (0.05): the vehicle tilts hard and does not brake early, so each leg is
//    about twice as fast; a terminal weight (2 Q) keeps the short horizon's end near the
//    target;
//  - N 12 at dt 0.08 s (0.96 s ahead): at about 1.5-2 ms per Ipopt iteration here, N 20
//    at dt 0.05 needed more iterations than the 8 ms cap allows and the capped solves
//    cascaded into fallbacks; N 15 at 0.07 s flew no faster;
//  - point-to-point (pass_through off): the pass-through gate of ReferenceParams moved
//    from node to node tick after tick, so warm solves never settled, and the plans
//    passed the targets outside the 0.15 m acceptance radius (with gate weights 5 to 50
//    and capture radii 0.5 to 1 m, 2 of 16 flights completed, in over 10 s);
//  - MUMPS without the MC64 permutation (ICNTL(6) 0): its analysis runs on every solve
//    and that saves about a fifth of the median solve time, with nearly the same iterates
//    (same mean iteration count and flights here);
//  - Ipopt tol 1e-4 (1e-5 in the paper preset): about 0.3 fewer iterations per solve,
//    the same flights;
//  - tilt 65° and body rates 12 rad/s allowed (the vehicle has thrust-to-weight 3).
NmpcParams default_preset() {
  NmpcParams p;
  p.preset = "default";
  p.validate_every = 10;
  p.ocp.N = 12;
  p.ocp.dt_s = 0.08;
  p.ocp.q_position = 25.0;
  p.ocp.q_velocity = 1.0;
  p.ocp.q_attitude = 1.0;
  p.ocp.q_rate = 0.3;
  p.ocp.r_input = 0.05;
  p.ocp.terminal_factor = 2.0;
  p.ocp.obstacle_gain = 2.0;
  p.ocp.tilt_max_deg = 65.0;
  p.ocp.rate_max_rps = 12.0;
  p.ocp.keep_out_chord_factor = 0.5;
  p.solver.mumps_permuting_scaling = 0;
  p.solver.tol = 1e-4;
  p.reference.pass_through = false;
  return p;
}

// Trajectory tracking: the planner's time-optimal trajectory (thrust margin 0.8 and a motor
// floor of 0.2, keep-out margin 0.15 m beyond the NMPC's 0.12 and the monitor's 0.05, a
// brake leg to rest, certified by the rule of a monitor that follows it) tracked
// in states and inputs; no obstacle penalty (the keep-outs are hard constraints already).
NmpcParams fast_preset() {
  NmpcParams p = default_preset();
  p.preset = "fast";
  p.reference.mode = "trajectory";
  p.ocp.q_position = 50.0;
  p.ocp.q_velocity = 5.0;
  p.ocp.q_attitude = 5.0;
  p.ocp.q_rate = 0.5;
  p.ocp.r_input = 0.05;
  p.ocp.terminal_factor = 2.0;
  p.ocp.obstacle_gain = 0.0;
  p.planner.keep_out_margin_m = 0.20;  // 0.15 beyond the monitor's: perception error (up to 0.1 m in scene 1) and tracking at 7 m/s (0.15 grazed an obstacle over DDS; 0.25 misses a target of scene 2 and replans: 5.4 s)
  // The planned path passes each target within 0.02 m, so a tracking error up to 0.13 m
  // still passes within the 0.15 m acceptance. Over DDS the error at a target's turn is
  // 0.07-0.11 m (drag and motor lag the model lacks): at 0.05 scene 2 missed targets on its
  // first pass in 3 of 12 flights and replanned (a plan that finds no solution at 0.02 is
  // tried again at kRelaxedPassToleranceM). The pass nodes weigh 5x in the NMPC.
  p.planner.pass_tolerance_m = 0.02;
  p.reference.pass_weight = 5.0;
  // A replan in flight starts where the OCP predicts the vehicle 0.6 s on (a replan takes
  // 0.5-2 s on this machine, the horizon is 0.96 s); from the state of the request, the plan
  // started where the vehicle no longer was, and replans followed one another.
  p.reference.replan_lead_s = 0.6;
  // Certified by the monitor's own rule before it is flown, as a monitor that follows the
  // plan judges (safety.follow_plan: its fallback tracks the plan to its end at rest rather
  // than braking straight), so no stopping constraint on every node (stoppable: scene 2
  // flew 4.19 s with it, 2.59 s without). For that tracker to have authority left, the plan
  // keeps a motor floor (20 % of the maximum), a ceiling of 80 % and roll/pitch rates below
  // 5 rad/s: with the motors at 0 and 8 rad/s the tracker strayed 0.9 m from a plan.
  p.planner.stoppable = false;
  p.planner.motor_floor = 0.2;
  p.planner.thrust_margin = 0.8;
  p.planner.rate_max_rps = 5.0;
  p.reference.certify_follow = true;
  p.reference.certify = true;
  // At 6-7 m/s the plant's drag (0.25 N/(m/s) on 0.8 kg) is 2 m/s² the paper's model
  // lacks: over DDS the vehicle ran 0.10 m off its plan at stand 2 of scene 1, and the
  // monitor's fallback recovered from that to 0.2 m off. Planned, tracked and certified with
  // the vehicle's drag (vehicle.drag_coeff_N_per_mps; zero, the default, changes nothing).
  p.model_drag = true;
  // With the drag modelled the plan brakes as the vehicle does, and so uses the room to the
  // fence that the unmodelled drag used to leave: at 0.05 m beyond the vehicle radius, scene
  // 2 drew GEOFENCE vetoes over DDS (the vehicle 0.05 m and 0.2-0.9 m/s off its plan at the
  // corners). 0.10 m (scene 2 planned 2.53 s; 0.12: 3.16 s, 0.15: 4.08 s, for its last
  // target is 0.42 m inside the fence and the brake leg must stop inside).
  p.planner.arena_margin_m = 0.10;
  // 20 RK4 intervals per leg, not 40: the same planned times (scene 1 2.237 s against 2.242,
  // scene 2 2.517 against 2.515) in about two thirds of the solve. Over DDS (16 flights) the
  // first plan is flown 430-840 ms after the MissionPlan instead of 780-1750 ms, scene 1 in
  // 2.68-2.93 s, 0 vetoes. (Before the drag was modelled the coarser plan drew the stand-2
  // near misses in 6 of 8 flights.)
  p.planner.nodes_per_leg = 20;
  // The start: Ipopt tol 1e-4 instead of 1e-6 (the full solve 374 -> 239 ms on scene 1,
  // 446 -> 275 ms on scene 2, the planned times 3 ms longer). (A point-mass warm start of 6
  // intervals per leg instead of 10 halves the point mass's 165 ms, but led random seed 67's
  // full solve to a slower optimum, 2.55 s against 1.96, and its flight to a timeout.)
  p.planner.tol = 1e-4;
  return p;
}

}  // namespace

std::vector<std::string> nmpc_preset_names() { return {"paper", "default", "fast"}; }

NmpcParams realtime_params(NmpcParams p) {
  p.reference.plan_async = true;
  p.solver.max_cpu_time_cold_s = std::min(p.solver.max_cpu_time_cold_s, p.solver.max_cpu_time_s);
  return p;
}

NmpcParams nmpc_preset(const std::string& name) {
  if (name == "paper") return paper_preset();
  if (name == "default") return default_preset();
  if (name == "fast") return fast_preset();
  throw ConfigError("nmpc: unknown preset '" + name + "' (known: paper, default, fast)");
}

namespace {
NmpcParams load_from(const YAML::Node& doc, const std::string& file, const std::string& section) {
  if (!section.empty() && doc.IsDefined() && !doc.IsNull() && !doc.IsMap())
    ConfigPath(file).fail("expected a map at the top level", doc);
  // Constructed, not assigned: a missing key of a const map is an invalid node, and
  // assigning one throws YAML::InvalidNode.
  const YAML::Node node = section.empty() ? doc : (doc.IsMap() ? doc[section] : YAML::Node());
  const ConfigPath at = section.empty() ? ConfigPath(file) : ConfigPath(file).child(section);
  if (!node.IsDefined() || node.IsNull()) return nmpc_preset("default");
  if (!node.IsMap()) at.fail("expected a map", node);
  std::string base = "default";
  if (node["preset"].IsDefined()) {
    const YAML::Node pn = node["preset"];
    if (!pn.IsScalar()) at.child("preset").fail("expected a preset name", pn);
    base = pn.Scalar();
    if (base != "paper" && base != "default" && base != "fast")
      at.child("preset").fail("unknown preset '" + base + "' (paper, default, fast)", pn);
  }
  NmpcParams p = nmpc_preset(base);
  ConfigLoader::read(at, node, p);
  return p;
}
}  // namespace

NmpcParams load_nmpc_params(const std::string& path, const std::string& section) {
  return load_from(load_yaml_file(path), path, section);
}

NmpcParams load_nmpc_params_string(const std::string& yaml_text, const std::string& name, const std::string& section) {
  return load_from(load_yaml_string(yaml_text, name), name, section);
}

}  // namespace vlrr::nmpc
