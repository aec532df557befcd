// The monitor's rule (c) per tick, with and without a plan to follow, and certifying a
// whole plan: what following the plan costs the monitor's 100 Hz loop.
//   build/bin/bench-safety
#include <benchmark/benchmark.h>

#include <string>

#include "participants/lib/planner/planner.hpp"
#include "participants/lib/safety/plan_certifier.hpp"

namespace {

using namespace vlrr;

struct Fixture {
  planner::Problem problem;
  planner::PlanResult plan;
  safety::SafetyParams sp;
  Fixture() {
    problem = planner::problem_from_scene(load_scene(std::string(VLRR_SOURCE_DIR) + "/scenes/scene1.yaml"));
    planner::PlannerParams pp;  // the fast preset's plan settings
    pp.motor_floor = 0.2;
    pp.rate_max_rps = 5.0;
    pp.thrust_margin = 0.8;
    plan = planner::plan(problem, pp, models::VehicleParams{});
    sp.set_geofence(problem.arena);
  }
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// One tick's decision from the plan's state at t (brake: no plan set).
void evaluate_at(benchmark::State& s, bool follow, double t) {
  const Fixture& f = fixture();
  const models::VehicleParams vp;
  safety::SafetyParams sp = f.sp;
  sp.follow_plan = follow;
  safety::Rules rules(sp, vp);
  rules.set_obstacles(f.problem.obstacles);
  if (follow) rules.set_plan(safety::track_plan_of(f.plan.full, vp));
  safety::Odometry odom;
  odom.stamp_s = 0.0;
  odom.x = f.plan.full.state_at(t);
  safety::MotorCommand cmd;
  cmd.stamp_s = 0.0;
  cmd.u_N = f.plan.full.input_at(t);
  for (auto _ : s) {
    const safety::Decision d = rules.evaluate(&odom, &cmd, nullptr, cmd.u_N, 0.0, t);
    benchmark::DoNotOptimize(d);
  }
}

void BM_TickBrakeOnly(benchmark::State& s) { evaluate_at(s, false, 0.5); }
void BM_TickFollowFromStart(benchmark::State& s) { evaluate_at(s, true, 0.0); }  // the longest rollout
void BM_TickFollowMidPlan(benchmark::State& s) { evaluate_at(s, true, 1.2); }

void BM_CertifyPlanFollowing(benchmark::State& s) {
  const Fixture& f = fixture();
  safety::Rules rules(f.sp, models::VehicleParams{});
  rules.set_obstacles(f.problem.obstacles);
  for (auto _ : s) benchmark::DoNotOptimize(safety::certify_trajectory(rules, f.plan.full));
}

BENCHMARK(BM_TickBrakeOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TickFollowFromStart)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TickFollowMidPlan)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CertifyPlanFollowing)->Unit(benchmark::kMillisecond);

}  // namespace
