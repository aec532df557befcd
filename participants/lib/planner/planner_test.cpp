// The time-optimal planner: the physical limit against the independent solution, the
// trajectory's feasibility, a straight leg against the point-mass bang-bang time, order
// choice, and missions that cannot be flown.
#include <gtest/gtest.h>

#include <cmath>

#include "participants/lib/scene/scene.hpp"
#include "participants/lib/planner/planner.hpp"

namespace vlrr::planner {
namespace {

Problem scene_problem(const std::string& file) {
  return problem_from_scene(load_scene(std::string(VLRR_SOURCE_DIR) + "/scenes/" + file));
}

// Every constraint of the formulation, checked on the returned trajectory.
void expect_feasible(const Problem& p, const PlanResult& r, const PlannerParams& pp, const models::VehicleParams& vp) {
  const Trajectory& t = r.full;
  ASSERT_FALSE(t.empty());
  EXPECT_LT(dynamics_residual(t, vp), 1e-6);
  const double inset = vp.radius_m + pp.arena_margin_m;
  const double u_max = pp.thrust_margin * vp.motor_force_max_N;
  for (std::size_t n = 0; n < t.x.size(); ++n) {
    const Eigen::Vector3d pos = t.x[n].head<3>();
    for (const auto& o : p.obstacles) {
      const double R = world::keep_out_radius_m(o, vp.radius_m, pp.keep_out_margin_m);
      EXPECT_GE(world::horizontal_distance_m(o, pos), R - 1e-6) << "node " << n;
      if (n + 1 < t.x.size()) {  // between nodes: the chord cuts at most a millimetre in
        const Eigen::Vector3d next = t.x[n + 1].head<3>();
        EXPECT_GE(world::segment_point_distance_m(pos.head<2>(), next.head<2>(), Eigen::Vector2d(o.x_m, o.y_m)),
                  R - 2e-3)
            << "segment " << n;
      }
    }
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(pos(k), p.arena.min_W(k) + inset - 1e-6);
      EXPECT_LE(pos(k), p.arena.max_W(k) - inset + 1e-6);
    }
    EXPECT_GE(pos.z(), pp.min_altitude_m - 1e-6);
    EXPECT_LE(std::abs(t.x[n](models::kQ + 1)), std::sin(pp.tilt_max_deg * M_PI / 360.0) + 1e-6);
    EXPECT_LE(std::abs(t.x[n](models::kQ + 2)), std::sin(pp.tilt_max_deg * M_PI / 360.0) + 1e-6);
    if (n < t.u.size()) {
      EXPECT_LE(t.u[n].maxCoeff(), u_max + 1e-6) << "interval " << n;
      EXPECT_GE(t.u[n].minCoeff(), vp.motor_force_min_N - 1e-6) << "interval " << n;
    }
  }
  ASSERT_EQ(t.pass_t_s.size(), p.targets_W.size());
  for (std::size_t i = 0; i < r.order.size(); ++i) {
    const Eigen::Vector3d at = t.state_at(t.pass_t_s[i]).head<3>();
    EXPECT_LE((at - p.targets_W[static_cast<std::size_t>(r.order[i])]).norm(), pp.pass_tolerance_m + 1e-6) << "target " << i;
  }
}

TEST(Planner, GivenThePaperScenes_WhenPlannedAtThePhysicalLimit_ThenWithinFivePercentOfTheIndependentSolution) {
  const models::VehicleParams vp;
  const PlannerParams pp = physical_limit_params();
  // shared/design/TARGETS.md: CasADi + Ipopt, free leg durations, 60 nodes a leg.
  for (const auto& [file, limit] : {std::pair<const char*, double>{"scene1.yaml", 1.68}, {"scene2.yaml", 1.91}}) {
    const Problem p = scene_problem(file);
    const PlanResult r = plan(p, pp, vp);
    ASSERT_TRUE(r.ok()) << file << ": " << r.reason;
    EXPECT_NEAR(r.planned_s, limit, 0.05 * limit) << file;
    EXPECT_DOUBLE_EQ(r.planned_s, r.full.pass_t_s.back());
    expect_feasible(p, r, pp, vp);
  }
}

TEST(Planner, GivenTheFlightSettings_WhenScene1IsPlanned_ThenEveryConstraintHoldsAndItEndsAtRest) {
  const models::VehicleParams vp;
  const PlannerParams pp;  // thrust margin 0.85, keep-out margin 0.1 m, brake leg
  const Problem p = scene_problem("scene1.yaml");
  const PlanResult r = plan(p, pp, vp);
  ASSERT_TRUE(r.ok()) << r.reason;
  expect_feasible(p, r, pp, vp);
  EXPECT_GT(r.full.duration_s(), r.planned_s);  // the brake leg follows the last target
  const models::State end = r.full.x.back();
  EXPECT_LT(end.segment<3>(models::kV).norm(), 1e-6);
  EXPECT_LT(end.segment<3>(models::kW).norm(), 1e-6);
  // Margins cost time: slower than the limit, and the point mass is only a warm start.
  const PlanResult limit = plan(p, physical_limit_params(), vp);
  ASSERT_TRUE(limit.ok());
  EXPECT_GT(r.planned_s, limit.planned_s);
  EXPECT_TRUE(r.point_mass_stats.converged);
  EXPECT_GT(r.point_mass_s, 0.0);
}

TEST(Planner, GivenStoppable_WhenScene1IsPlanned_ThenTheBrakeStopsInsideTheFenceFromEveryNodeAndItCostsTime) {
  const models::VehicleParams vp;
  PlannerParams pp;
  pp.stoppable = true;
  const Problem p = scene_problem("scene1.yaml");
  const PlanResult r = plan(p, pp, vp);
  ASSERT_TRUE(r.ok()) << r.reason;
  expect_feasible(p, r, pp, vp);
  const world::BrakeModel brake{pp.stop_accel_mps2, pp.stop_jerk_mps3, pp.stop_reaction_s, pp.stop_turn_s};
  const double inset = vp.radius_m + pp.stop_margin_m;
  double fastest = 0.0;
  for (const auto& x : r.full.x) {
    const Eigen::Vector2d v = x.segment<2>(models::kV);
    const double s = v.norm();
    fastest = std::max(fastest, s);
    // Straight along the velocity for the bound's distance: inside the fence less the inset.
    const Eigen::Vector2d dir = s > 1e-9 ? Eigen::Vector2d(v / s) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d stop = x.head<2>() + dir * brake.stop_distance_m(s);
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(stop(k), p.arena.min_W(k) + inset - 2e-3);
      EXPECT_LE(stop(k), p.arena.max_W(k) - inset + 2e-3);
    }
  }
  EXPECT_GT(fastest, 2.0);  // it still flies fast where there is room
  PlannerParams free = pp;
  free.stoppable = false;
  const PlanResult unconstrained = plan(p, free, vp);
  ASSERT_TRUE(unconstrained.ok());
  EXPECT_GT(r.planned_s, unconstrained.planned_s);
}

TEST(Planner, GivenOneStraightLevelLeg_ThenTheTimeIsNearThePointMassBangBangTime) {
  const models::VehicleParams vp;
  PlannerParams pp = physical_limit_params();
  pp.tilt_max_deg = 60.0;
  pp.pass_tolerance_m = 0.01;
  Problem p;
  p.start = models::hover_state(Eigen::Vector3d(-2.0, 0.0, 1.0));
  p.targets_W = {Eigen::Vector3d(2.0, 0.0, 1.0)};
  p.arena = world::arena_box({-3, -3, 0}, {3, 3, 3});
  const PlanResult r = plan(p, pp, vp);
  ASSERT_TRUE(r.ok()) << r.reason;
  // Full acceleration from rest, passed at speed: a the horizontal acceleration at 60° tilt
  // holding altitude (thrust 2 g <= 3 g) up to the velocity bound, then at that speed, over
  // the distance less the tolerance.
  const double a = vp.gravity_mps2 * std::tan(M_PI / 3.0), vmax = pp.velocity_max_mps;
  const double d = 4.0 - pp.pass_tolerance_m;
  const double bang_bang = d <= vmax * vmax / (2 * a) ? std::sqrt(2.0 * d / a) : vmax / a + (d - vmax * vmax / (2 * a)) / vmax;
  EXPECT_GT(r.planned_s, bang_bang * 0.99);  // never faster than the point mass
  // ... and slower only by tilting up (rate- and torque-limited): 0.05 s here (8 %).
  EXPECT_LT(r.planned_s, bang_bang * 1.10);
  // 60° is a cone: no node tilts further, whatever its roll, pitch and yaw (per-axis
  // bounds on q_x, q_y would allow 70.5° on a diagonal, yawed into the direction of flight).
  for (const auto& x : r.full.x) {
    const Eigen::Vector4d q = x.segment<4>(models::kQ);
    EXPECT_LE((q(1) * q(1) + q(2) * q(2)) / q.squaredNorm(), 0.25 + 1e-6);
  }
}

TEST(Planner, GivenAZigZagOrder_WhenTheFastestOrderIsAsked_ThenItIsNotSlowerThanTheGivenOne) {
  const models::VehicleParams vp;
  Problem p;
  p.start = models::hover_state(Eigen::Vector3d(0, 0, 1));
  p.targets_W = {Eigen::Vector3d(1.5, 0, 1), Eigen::Vector3d(-1.5, 0.3, 1), Eigen::Vector3d(0.8, 0.2, 1)};
  p.arena = world::arena_box({-2.5, -2.5, 0}, {2.5, 2.5, 3});
  PlannerParams pp;
  pp.brake_to_stop = false;
  const PlanResult given = plan(p, pp, vp);
  pp.order = "fastest";
  pp.orders_full = 2;
  const PlanResult fastest = plan(p, pp, vp);
  ASSERT_TRUE(given.ok() && fastest.ok());
  EXPECT_EQ(given.order, (std::vector<int>{0, 1, 2}));
  EXPECT_NE(fastest.order, given.order);
  EXPECT_LT(fastest.planned_s, given.planned_s);
}

TEST(Planner, GivenMissionsThatCannotBeFlown_ThenTheStatusNamesTheTargetAndTheReason) {
  const models::VehicleParams vp;
  const PlannerParams pp;
  Problem p = scene_problem("scene1.yaml");
  Problem in_keep_out = p;
  in_keep_out.targets_W[1] = Eigen::Vector3d(p.obstacles[0].x_m + 0.1, p.obstacles[0].y_m, 1.0);
  PlanResult r = plan(in_keep_out, pp, vp);
  EXPECT_EQ(r.status, PlanStatus::kTargetInKeepOut);
  EXPECT_EQ(r.failed_target, 1);
  EXPECT_NE(r.reason.find("obstacle 0"), std::string::npos) << r.reason;

  Problem outside = p;
  outside.targets_W[2] = Eigen::Vector3d(2.45, 0.0, 1.0);  // the vehicle's disc would leave the arena
  r = plan(outside, pp, vp);
  EXPECT_EQ(r.status, PlanStatus::kTargetOutsideArena);
  EXPECT_EQ(r.failed_target, 2);
  outside.targets_W[2] = Eigen::Vector3d(std::nan(""), 0.0, 1.0);
  EXPECT_EQ(plan(outside, pp, vp).status, PlanStatus::kTargetOutsideArena);

  Problem none = p;
  none.targets_W.clear();
  EXPECT_EQ(plan(none, pp, vp).status, PlanStatus::kNoTargets);
  Problem bad_start = p;
  bad_start.start(0) = std::nan("");
  EXPECT_EQ(plan(bad_start, pp, vp).status, PlanStatus::kStartInvalid);
  EXPECT_STREQ(plan_status_text(PlanStatus::kTargetInKeepOut), "target_in_keep_out");
}

TEST(Planner, GivenATargetInsideTheArenaMargin_ThenTheMarginGivesWayThereAndItIsFlown) {
  const models::VehicleParams vp;
  PlannerParams pp;
  pp.arena_margin_m = 0.10;
  Problem p;
  p.start = models::hover_state(Eigen::Vector3d(0, 0, 1));
  p.arena = world::arena_box({-2.5, -2.5, 0}, {2.5, 2.5, 3});
  const double x_edge = 2.5 - vp.radius_m;  // the vehicle's disc touches the fence
  p.targets_W = {Eigen::Vector3d(x_edge - 0.03, 0.5, 1.0)};  // 0.07 m inside the margin
  const PlanResult r = plan(p, pp, vp);
  ASSERT_TRUE(r.ok()) << r.reason;
  double x_max = -1e9;
  for (const auto& x : r.full.x) x_max = std::max(x_max, x[0]);
  EXPECT_LE(x_max, x_edge + 1e-6) << "never past the arena less the vehicle radius";
  EXPECT_GT(x_max, 2.5 - vp.radius_m - pp.arena_margin_m) << "into the margin, to the target";
  p.targets_W[0].x() = x_edge + pp.pass_tolerance_m + 0.02;
  EXPECT_EQ(plan(p, pp, vp).status, PlanStatus::kTargetOutsideArena) << "beyond the hard limit (and the tolerance): refused";
}

TEST(Planner, GivenATrajectory_ThenStatesAndInputsAreSampledBetweenNodes) {
  Trajectory t;
  t.t_s = {0.0, 1.0, 2.0};
  t.x = {models::hover_state(Eigen::Vector3d(0, 0, 1)), models::hover_state(Eigen::Vector3d(1, 0, 1)),
         models::hover_state(Eigen::Vector3d(1, 2, 1))};
  t.u = {models::Input::Constant(1.0), models::Input::Constant(2.0)};
  EXPECT_NEAR(t.state_at(0.5)(0), 0.5, 1e-12);
  EXPECT_NEAR(t.state_at(1.5)(1), 1.0, 1e-12);
  EXPECT_NEAR(t.state_at(5.0)(1), 2.0, 1e-12);
  EXPECT_NEAR(t.state_at(-1.0)(0), 0.0, 1e-12);
  EXPECT_EQ(t.input_at(0.5)(0), 1.0);
  EXPECT_EQ(t.input_at(1.5)(0), 2.0);
  EXPECT_EQ(t.input_at(9.0)(0), 2.0);
  EXPECT_DOUBLE_EQ(t.duration_s(), 2.0);
}

// Certification: a judge (here a stand-in that refuses every node closer than 0.08 m to the
// keep-out of scene 1's first obstacle; the real one is the monitor's rollout rule,
// participants/lib/safety/plan_certifier) refuses the plan where it passes close; rounds of
// local tightening move the plan off until the judge passes it, and only there.
TEST(Planner, GivenAJudgeThatRefusesCloseNodes_WhenPlannedWithIt_ThenTheRoundsMoveThePlanUntilItIsCertified) {
  const models::VehicleParams vp;
  PlannerParams pp;
  const Problem p = scene_problem("scene1.yaml");
  const world::Obstacle o = p.obstacles.at(0);
  const double keep = world::keep_out_radius_m(o, vp.radius_m, pp.keep_out_margin_m);
  const auto gap = [&](const models::State& x) { return world::horizontal_distance_m(o, x.head<3>()) - keep; };
  const Certifier judge = [&](const Trajectory& t) {
    std::vector<Refusal> out;
    for (std::size_t n = 0; n < t.x.size(); ++n)
      if (gap(t.x[n]) < 0.08) {
        if (!out.empty() && out.back().to_s >= t.t_s[n - 1] - 1e-9)
          out.back().to_s = t.t_s[n];
        else
          out.push_back({t.t_s[n], t.t_s[n], true, false});
      }
    return out;
  };
  const PlanResult plain = plan(p, pp, vp);
  ASSERT_TRUE(plain.ok());
  ASSERT_FALSE(judge(plain.full).empty());  // the time-optimal plan passes closer than that
  const PlanResult r = plan(p, pp, vp, judge);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_TRUE(r.certified);
  EXPECT_GE(r.certify_rounds, 1);
  EXPECT_TRUE(r.refusals.empty());
  for (const auto& x : r.full.x) EXPECT_GE(gap(x), 0.08 - 1e-6);
  expect_feasible(p, r, pp, vp);
  EXPECT_GT(r.planned_s, plain.planned_s);  // it costs time, a little
  EXPECT_LT(r.planned_s, 1.3 * plain.planned_s);
}

// A replan at speed towards the fence: the start itself cannot stop inside the stopping
// box, so without the let-out of the first nodes no node 1 would exist; with it the plan
// turns away and every later node is stoppable again.
TEST(Planner, GivenStoppableAndAStartThatCannotStopInside_WhenPlanned_ThenItStillPlansAndTheRestIsStoppable) {
  const models::VehicleParams vp;
  PlannerParams pp;
  pp.stoppable = true;
  Problem p = scene_problem("scene1.yaml");
  p.start = models::hover_state(Eigen::Vector3d(-1.6, 1.7, 1.0));
  p.start(models::kV + 1) = 2.0;  // 2 m/s towards the fence at y = 2.5: the bound stops it at 2.27 > 2.19
  p.targets_W = {Eigen::Vector3d(-1.76, 1.5, 1.0)};
  const PlanResult r = plan(p, pp, vp);
  ASSERT_TRUE(r.ok()) << r.reason;
  const world::BrakeModel brake{pp.stop_accel_mps2, pp.stop_jerk_mps3, pp.stop_reaction_s, pp.stop_turn_s};
  const double hi = p.arena.max_W.y() - vp.radius_m - pp.stop_margin_m;
  const std::size_t half = static_cast<std::size_t>(pp.nodes_per_leg);
  for (std::size_t n = half; n < r.full.x.size(); ++n) {
    const Eigen::Vector2d v = r.full.x[n].segment<2>(models::kV);
    const double stop_y = r.full.x[n](1) + (v.norm() > 1e-9 ? v.y() / v.norm() : 0.0) * brake.stop_distance_m(v.norm());
    EXPECT_LE(stop_y, hi + 2e-3) << "node " << n;
  }
}

}  // namespace
}  // namespace vlrr::planner
