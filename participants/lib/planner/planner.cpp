// The time-optimal mission planner (planner.hpp).
#include "participants/lib/planner/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

#include "participants/lib/planner/min_time_nlp.hpp"

namespace vlrr::planner {
namespace {

using detail::LegSetup;
using detail::LegSolution;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Position box of nodes 1..N: the arena shrunk by the vehicle radius and the margin (x, y),
// the minimum altitude (never above the start) to the ceiling less the margin (z). The
// margin gives way to a target inside it: that side of the box moves out to the target,
// never past the arena less the vehicle radius (a target there is still flown, with less
// room; beyond that it is refused).
void position_box(const Problem& p, const PlannerParams& pp, const models::VehicleParams& vp, Eigen::Vector3d& lo,
                  Eigen::Vector3d& hi) {
  const double inset = vp.radius_m + pp.arena_margin_m;
  lo = p.arena.min_W + Eigen::Vector3d(inset, inset, 0.0);
  hi = p.arena.max_W - Eigen::Vector3d(inset, inset, pp.arena_margin_m);
  const Eigen::Vector3d hard_lo = p.arena.min_W + Eigen::Vector3d(vp.radius_m, vp.radius_m, 0.0);
  const Eigen::Vector3d hard_hi = p.arena.max_W - Eigen::Vector3d(vp.radius_m, vp.radius_m, 0.0);
  for (const Eigen::Vector3d& t : p.targets_W) {
    if (!t.allFinite()) continue;
    for (int i = 0; i < 3; ++i) {
      if (t[i] < lo[i]) lo[i] = std::max(t[i], hard_lo[i]);
      if (t[i] > hi[i]) hi[i] = std::min(t[i], hard_hi[i]);
    }
  }
  lo.z() = std::max(lo.z(), std::min(pp.min_altitude_m, p.start(2)));
}

// Straight-line rest-to-rest time of a leg at the level-flight horizontal acceleration.
double level_accel(const PlannerParams& pp, const models::VehicleParams& vp) {
  const double g = vp.gravity_mps2;
  const double f_max = pp.thrust_margin * 4.0 * vp.motor_force_max_N / vp.mass_kg;
  return std::min(g * std::tan(pp.tilt_max_deg * M_PI / 180.0), std::sqrt(std::max(f_max * f_max - g * g, 1e-6)));
}
double rest_to_rest_s(double d, double a) { return 2.0 * std::sqrt(std::max(d, 1e-3) / a); }

LegSetup base_setup(const Problem& p, const std::vector<int>& order, const PlannerParams& pp,
                    const models::VehicleParams& vp) {
  LegSetup s;
  s.M = pp.nodes_per_leg;
  for (int i : order) s.leg_targets.push_back(p.targets_W[static_cast<std::size_t>(i)]);
  s.brake = pp.brake_to_stop;
  s.brake_weight = pp.brake_weight;
  s.smoothing = pp.smoothing;
  s.pass_tolerance_m = pp.pass_tolerance_m;
  for (const auto& o : p.obstacles)
    s.keep_outs.push_back({o.x_m, o.y_m, world::keep_out_radius_m(o, vp.radius_m, pp.keep_out_margin_m)});
  position_box(p, pp, vp, s.box_lo, s.box_hi);
  if (pp.stoppable) {
    const world::BrakeModel brake{pp.stop_accel_mps2, pp.stop_jerk_mps3, pp.stop_reaction_s, pp.stop_turn_s};
    s.stoppable = true;
    s.stop_accel_mps2 = brake.accel_mps2;
    s.stop_lead_s = brake.lead_s();
    const double inset = vp.radius_m + pp.stop_margin_m;
    s.stop_lo = p.arena.min_W.head<2>() + Eigen::Vector2d::Constant(inset);
    s.stop_hi = p.arena.max_W.head<2>() - Eigen::Vector2d::Constant(inset);
  }
  s.max_iter = pp.max_iter;
  s.max_cpu_time_s = pp.max_cpu_time_s;
  s.tol = pp.tol;
  s.ldl = pp.linear_solver == "ldl";
  return s;
}

// A start that cannot stop inside the fence (a replan at speed near it): the first
// leg's stopping points are let out by the start's excess (and what the turn adds), fading
// to none, else no node 1 could satisfy them. Call once s.M is final.
void let_out_start(LegSetup& s, const Problem& p) {
  if (!s.stoppable) return;
  const Eigen::Vector2d v = p.start.segment<2>(models::kV);
  const Eigen::Vector2d stop = p.start.head<2>() + v * (s.stop_lead_s + v.norm() / (2.0 * s.stop_accel_mps2));
  const double excess = std::max({0.0, (s.stop_lo - stop).maxCoeff(), (stop - s.stop_hi).maxCoeff()});
  if (!(excess > 0.0)) return;
  const int fade = std::max(1, s.M);
  if (s.fence_extra_m.size() < static_cast<std::size_t>(fade + 1)) s.fence_extra_m.resize(static_cast<std::size_t>(fade + 1), 0.0);
  // While it turns round its stopping point still moves out, by about speed · lead.
  const double out = excess + v.norm() * s.stop_lead_s + 0.01;
  for (int n = 0; n <= fade; ++n)
    s.fence_extra_m[static_cast<std::size_t>(n)] -= out * (1.0 - static_cast<double>(n) / fade);
}

// The attitude whose body z axis points along f (yaw zero).
Eigen::Vector4d thrust_attitude(const Eigen::Vector3d& f) {
  const double n = f.norm();
  if (!(n > 1e-9)) return {1, 0, 0, 0};
  const Eigen::Vector3d b3 = f / n;
  Eigen::Vector4d q(1.0 + b3.z(), -b3.y(), b3.x(), 0.0);
  if (q.norm() < 1e-9) return {0, 1, 0, 0};  // upside down
  return q.normalized();
}

// Node times of legs T split into M equal intervals each; pass times at the target legs' ends.
void node_times(const std::vector<double>& T, int M, int target_legs, Trajectory& t) {
  t.leg_s = T;
  double time = 0.0;
  t.t_s.push_back(0.0);
  for (std::size_t i = 0; i < T.size(); ++i) {
    for (int k = 0; k < M; ++k) t.t_s.push_back(time + T[i] * (k + 1) / M);
    time += T[i];
    if (static_cast<int>(i) < target_legs) t.pass_t_s.push_back(time);
  }
}

Trajectory full_trajectory(const LegSolution& sol, int M, int target_legs) {
  Trajectory t;
  node_times(sol.T, M, target_legs, t);
  for (const auto& x : sol.x) t.x.push_back(x);
  for (const auto& u : sol.u) t.u.push_back(u);
  return t;
}

// A point-mass solution (M_pm intervals a leg) resampled exactly (p, v under constant a)
// to M intervals a leg, with the attitude of the thrust direction, zero rates and equal
// motor forces of the thrust: the full model's warm start.
Trajectory point_mass_trajectory(const LegSolution& sol, int M_pm, int M, int target_legs,
                                 const models::VehicleParams& vp) {
  Trajectory t;
  node_times(sol.T, M, target_legs, t);
  const Eigen::Vector3d g(0, 0, vp.gravity_mps2);
  const int N = static_cast<int>(t.t_s.size()) - 1;
  for (int n = 0; n <= N; ++n) {
    // The point-mass interval this node falls in, and the time into it.
    const int leg = std::min(n / M, static_cast<int>(sol.T.size()) - 1);
    const double h_pm = sol.T[static_cast<std::size_t>(leg)] / M_pm;
    const double into_leg = (n - leg * M) * sol.T[static_cast<std::size_t>(leg)] / M;
    const int k = std::min(static_cast<int>(into_leg / h_pm), M_pm - 1);
    const std::size_t j = static_cast<std::size_t>(leg * M_pm + k);
    const double tau = into_leg - k * h_pm;
    const Eigen::Vector3d a = sol.u[std::min(j, sol.u.size() - 1)];
    const Eigen::VectorXd& x0 = sol.x[j];
    models::State x = models::hover_state(x0.head<3>() + x0.tail<3>() * tau + 0.5 * a * tau * tau);
    x.segment<3>(models::kV) = x0.tail<3>() + a * tau;
    x.segment<4>(models::kQ) = thrust_attitude(a + g);
    t.x.push_back(x);
    if (n < N) {
      const double each = std::clamp(vp.mass_kg * (a + g).norm() / 4.0, vp.motor_force_min_N, vp.motor_force_max_N);
      t.u.push_back(models::Input::Constant(each));
    }
  }
  return t;
}

}  // namespace

Problem problem_from_scene(const Scene& s) {
  Problem p;
  p.start = models::hover_state(Eigen::Vector3d(s.start[0], s.start[1], s.start[2]));
  for (const auto& t : s.targets) p.targets_W.emplace_back(t.x, t.y, s.flight_altitude_m);
  p.obstacles = s.world_obstacles();
  p.arena = s.arena.box();
  return p;
}

PlannerParams physical_limit_params(PlannerParams base) {
  base.thrust_margin = 1.0;
  base.keep_out_margin_m = 0.0;
  base.arena_margin_m = 0.0;
  base.pass_tolerance_m = 0.15;
  base.brake_to_stop = false;
  // Only the motors bound the vehicle: no tilt or rate limit of a controller (with the 60°
  // tilt and 8 rad/s of the flight settings scene 2 takes 5.8 % longer).
  base.tilt_max_deg = 89.0;
  base.rate_max_rps = 50.0;
  base.yaw_rate_max_rps = 50.0;
  base.motor_floor = 0.0;
  return base;
}

const char* plan_status_text(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kTargetInKeepOut: return "target_in_keep_out";
    case PlanStatus::kTargetOutsideArena: return "target_outside_arena";
    case PlanStatus::kStartInvalid: return "start_invalid";
    case PlanStatus::kNoTargets: return "no_targets";
    case PlanStatus::kNoSolution: return "no_solution";
  }
  return "unknown";
}

models::State Trajectory::state_at(double t) const {
  if (x.empty()) return models::hover_state();
  if (t <= t_s.front()) return x.front();
  if (t >= t_s.back()) return x.back();
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - t_s.begin()) - 1;
  const double span = t_s[k + 1] - t_s[k];
  const double a = span > 0 ? (t - t_s[k]) / span : 0.0;
  return (1.0 - a) * x[k] + a * x[k + 1];
}

models::Input Trajectory::input_at(double t) const {
  if (u.empty()) return models::Input::Zero();
  if (t <= t_s.front()) return u.front();
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  const std::size_t k = std::min(static_cast<std::size_t>(it - t_s.begin()) - 1, u.size() - 1);
  return u[k];
}

PlanResult check_problem(const Problem& p, const PlannerParams& pp, const models::VehicleParams& vp) {
  PlanResult r;
  r.status = PlanStatus::kOk;
  if (!p.start.allFinite()) {
    r.status = PlanStatus::kStartInvalid;
    r.reason = "the start state is not finite";
    return r;
  }
  if (p.targets_W.empty()) {
    r.status = PlanStatus::kNoTargets;
    r.reason = "the mission has no target";
    return r;
  }
  Eigen::Vector3d lo, hi;
  position_box(p, pp, vp, lo, hi);
  const double tol = pp.pass_tolerance_m;
  for (std::size_t i = 0; i < p.targets_W.size(); ++i) {
    const Eigen::Vector3d& t = p.targets_W[i];
    std::ostringstream why;
    const bool outside = (t.array() < lo.array() - tol).any() || (t.array() > hi.array() + tol).any();
    if (!t.allFinite() || outside) {
      why << "target " << i << " at (" << t.x() << ", " << t.y() << ", " << t.z()
          << ") m is outside the arena less the vehicle radius";
      r.status = PlanStatus::kTargetOutsideArena;
    } else {
      for (std::size_t j = 0; j < p.obstacles.size(); ++j) {
        const double R = world::keep_out_radius_m(p.obstacles[j], vp.radius_m, pp.keep_out_margin_m);
        const double d = world::horizontal_distance_m(p.obstacles[j], t);
        if (d + tol < R) {
          why << "target " << i << " is " << d << " m from obstacle " << j << "'s axis, inside its keep-out of " << R
              << " m";
          r.status = PlanStatus::kTargetInKeepOut;
          break;
        }
      }
    }
    if (r.status != PlanStatus::kOk) {
      r.failed_target = static_cast<int>(i);
      r.reason = why.str();
      return r;
    }
  }
  return r;
}

Trajectory plan_point_mass(const Problem& p, const std::vector<int>& order, const PlannerParams& pp,
                           const models::VehicleParams& vp, SolveStats* stats) {
  LegSetup s = base_setup(p, order, pp, vp);
  s.M = pp.point_mass_nodes_per_leg;
  let_out_start(s, p);
  s.ldl = pp.point_mass_linear_solver == "ldl";
  const auto model = detail::point_mass_model(vp, pp.thrust_margin, pp.tilt_max_deg, pp.velocity_max_mps);
  const double a = level_accel(pp, vp);
  // Guess: straight lines at constant speed, rest-to-rest leg times; the brake leg stays put.
  std::vector<Eigen::Vector3d> ends;
  for (const auto& t : s.leg_targets) ends.push_back(t);
  if (s.brake) ends.push_back(ends.back());
  Eigen::Vector3d from = p.start.head<3>();
  s.x0.resize(6);
  s.x0 << p.start.head<3>(), p.start.segment<3>(models::kV);
  for (const auto& to : ends) {
    const double d = (to - from).norm();
    const double T = d > 1e-6 ? std::sqrt(2.0 * d / a) : 0.3;  // accelerating through: near the optimum
    s.T_guess.push_back(T);
    for (int k = 0; k < s.M; ++k) {
      Eigen::VectorXd x(6);
      x << from + (to - from) * (static_cast<double>(k) / s.M), (to - from) / T;
      s.x_guess.push_back(x);
      s.u_guess.push_back(Eigen::Vector3d::Zero());
    }
    from = to;
  }
  Eigen::VectorXd last(6);
  last << from, Eigen::Vector3d::Zero();
  s.x_guess.push_back(last);
  const LegSolution sol = detail::solve_legs(*model, s);
  if (stats) *stats = {sol.solve_ms, sol.iterations, sol.ipopt_status, sol.converged, sol.max_violation};
  if (sol.x.empty()) return {};
  return point_mass_trajectory(sol, s.M, pp.nodes_per_leg, static_cast<int>(order.size()), vp);
}

Trajectory plan_full(const Problem& p, const std::vector<int>& order, const Trajectory& warm, const PlannerParams& pp,
                     const models::VehicleParams& vp, SolveStats* stats, const NodeMargins* margins) {
  LegSetup s = base_setup(p, order, pp, vp);
  if (margins) {
    s.keep_out_extra_m = margins->keep_out_m;
    s.fence_extra_m = margins->fence_m;
  }
  let_out_start(s, p);
  models::VehicleParams vp_floor = vp;  // the motor floor: authority left for a tracker's feedback
  vp_floor.motor_force_min_N = std::max(vp.motor_force_min_N, pp.motor_floor * vp.motor_force_max_N);
  const auto model = detail::quadrotor_model(vp_floor, pp.thrust_margin, pp.tilt_max_deg, pp.rate_max_rps,
                                             pp.yaw_rate_max_rps, pp.velocity_max_mps);
  s.x0 = p.start;
  s.T_guess = warm.leg_s;
  for (const auto& x : warm.x) s.x_guess.push_back(x);
  const double u_hi = vp.motor_force_min_N + pp.thrust_margin * (vp.motor_force_max_N - vp.motor_force_min_N);
  for (const auto& u : warm.u) s.u_guess.push_back(u.cwiseMin(u_hi).cwiseMax(vp.motor_force_min_N));
  const LegSolution sol = detail::solve_legs(*model, s);
  if (stats) *stats = {sol.solve_ms, sol.iterations, sol.ipopt_status, sol.converged, sol.max_violation};
  if (sol.x.empty()) return {};
  return full_trajectory(sol, s.M, static_cast<int>(order.size()));
}

namespace {

// Rounds of certification on r (planned, kOk): judge, widen the margins of the nodes around
// each refusal (by step × round), solve again from the last plan; keeps the last plan that
// converged.
void certify_plan(const Problem& p, const PlannerParams& pp, const models::VehicleParams& vp,
                  const Certifier& certify, PlanResult& r) {
  const std::size_t nodes = r.full.t_s.size();
  NodeMargins m{std::vector<double>(nodes, 0.0), std::vector<double>(nodes, 0.0)};
  r.refusals = certify(r.full);
  const double first_s = r.planned_s;
  for (r.certify_rounds = 0; !r.refusals.empty() && r.certify_rounds < pp.certify_rounds; ++r.certify_rounds) {
    for (const Refusal& f : r.refusals)
      for (std::size_t n = 1; n < nodes; ++n) {
        const double t = r.full.t_s[n];
        if (t < f.from_s - pp.certify_lookback_s || t > f.to_s + pp.certify_lookahead_s) continue;
        // Escalating (step × round): a refusal that moves with the plan still meets a margin
        // that grows each round.
        const double k = r.certify_rounds + 1.0;
        if (f.keep_out) m.keep_out_m[n] += k * pp.certify_keep_out_step_m;
        if (f.fence) m.fence_m[n] += k * pp.certify_fence_step_m;
      }
    SolveStats fs;
    Trajectory next = plan_full(p, r.order, r.full, pp, vp, &fs, &m);
    // Keep the last plan that converged, and give up on rounds that cost more than
    // certify_max_slowdown of the first plan's time (the margins chase a refusal the
    // tightening cannot remove: better flown with the refusal, which the monitor brakes).
    if (next.empty() || !fs.converged || next.pass_t_s.back() > pp.certify_max_slowdown * first_s) break;
    r.full = std::move(next);
    r.full_stats.solve_ms += fs.solve_ms;
    r.full_stats.iterations += fs.iterations;
    r.full_stats.max_violation = fs.max_violation;
    r.planned_s = r.full.pass_t_s.back();
    r.refusals = certify(r.full);
  }
  r.certified = r.refusals.empty();
}

}  // namespace

PlanResult plan(const Problem& p, const PlannerParams& pp, const models::VehicleParams& vp, const Certifier& certify,
                const PointMassReady& on_point_mass) {
  PlanResult r = check_problem(p, pp, vp);
  if (!r.ok()) return r;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> given(p.targets_W.size());
  std::iota(given.begin(), given.end(), 0);
  std::vector<std::vector<int>> candidates{given};
  if (pp.order == "fastest" && given.size() > 1 && given.size() <= 7) {
    // Rank every order by its straight-line rest-to-rest time (cheap), keep the best few.
    const double a = level_accel(pp, vp);
    std::vector<std::pair<double, std::vector<int>>> ranked;
    std::vector<int> perm = given;
    do {
      double t = 0.0;
      Eigen::Vector3d from = p.start.head<3>();
      for (int i : perm) {
        t += rest_to_rest_s((p.targets_W[static_cast<std::size_t>(i)] - from).norm(), a);
        from = p.targets_W[static_cast<std::size_t>(i)];
      }
      ranked.emplace_back(t, perm);
    } while (std::next_permutation(perm.begin(), perm.end()));
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    candidates.clear();
    for (std::size_t i = 0; i < ranked.size() && static_cast<int>(i) < pp.orders_point_mass; ++i)
      candidates.push_back(ranked[i].second);
  }
  // Point masses for every candidate, best first.
  struct Candidate {
    std::vector<int> order;
    Trajectory pm;
    SolveStats stats;
    double pm_s;
  };
  std::vector<Candidate> solved;
  for (const auto& order : candidates) {
    Candidate c{order, {}, {}, 0.0};
    c.pm = plan_point_mass(p, order, pp, vp, &c.stats);
    if (c.pm.empty() || !c.stats.converged) continue;
    c.pm_s = c.pm.pass_t_s.back();
    solved.push_back(std::move(c));
  }
  r.order_ms = ms_since(t0);
  if (solved.empty()) {
    r.status = PlanStatus::kNoSolution;
    r.reason = "no point-mass trajectory through the targets satisfies the constraints";
    return r;
  }
  std::stable_sort(solved.begin(), solved.end(), [](const Candidate& x, const Candidate& y) { return x.pm_s < y.pm_s; });
  if (on_point_mass) {
    PlanResult pm;
    pm.status = PlanStatus::kOk;
    pm.order = solved.front().order;
    pm.point_mass = solved.front().pm;
    pm.point_mass_s = solved.front().pm_s;
    pm.point_mass_stats = solved.front().stats;
    pm.order_ms = r.order_ms;
    on_point_mass(pm);
  }
  bool have = false;
  for (std::size_t i = 0; i < solved.size() && static_cast<int>(i) < pp.orders_full; ++i) {
    SolveStats fs;
    Trajectory full = plan_full(p, solved[i].order, solved[i].pm, pp, vp, &fs);
    if (full.empty() || !fs.converged) {
      if (!have) r.full_stats = fs;
      continue;
    }
    const double t = full.pass_t_s.back();
    if (!have || t < r.planned_s) {
      have = true;
      r.order = solved[i].order;
      r.point_mass = solved[i].pm;
      r.point_mass_s = solved[i].pm_s;
      r.point_mass_stats = solved[i].stats;
      r.full = std::move(full);
      r.full_stats = fs;
      r.planned_s = t;
    }
  }
  if (!have) {
    r.order = solved.front().order;
    r.point_mass = solved.front().pm;
    r.point_mass_s = solved.front().pm_s;
    r.point_mass_stats = solved.front().stats;
    r.status = PlanStatus::kNoSolution;
    r.reason = "the full-model solve did not converge (Ipopt status " + std::to_string(r.full_stats.ipopt_status) + ")";
    return r;
  }
  r.status = PlanStatus::kOk;
  if (certify) certify_plan(p, pp, vp, certify, r);
  return r;
}

double dynamics_residual(const Trajectory& t, const models::VehicleParams& vp) {
  double worst = 0.0;
  for (std::size_t n = 0; n < t.u.size(); ++n) {
    const models::State next = models::rk4_step(vp, t.x[n], t.u[n], t.t_s[n + 1] - t.t_s[n]);
    worst = std::max(worst, (next - t.x[n + 1]).cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace vlrr::planner
