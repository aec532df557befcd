// The fallback following a plan (Pilot::track by the TrackController, from the rules'
// rollout): how far it strays from a time-optimal plan of scenes 1 and 2, and what the
// monitor then certifies. Plans with the trackable settings (a motor floor, 5 rad/s).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "participants/lib/planner/planner.hpp"
#include "participants/lib/safety/plan_certifier.hpp"

namespace vlrr::safety {
namespace {

planner::PlannerParams trackable() {
  planner::PlannerParams pp;
  pp.motor_floor = 0.2;
  pp.rate_max_rps = 5.0;
  pp.thrust_margin = 0.8;
  return pp;
}

struct Planned {
  planner::Problem problem;
  planner::PlanResult result;
};

// One plan per scene for the whole suite (each takes 1-3 s).
const Planned& planned(const std::string& scene) {
  static std::map<std::string, Planned> cache;
  auto it = cache.find(scene);
  if (it == cache.end()) {
    Planned p;
    p.problem = planner::problem_from_scene(load_scene(std::string(VLRR_SOURCE_DIR) + "/scenes/" + scene));
    p.result = planner::plan(p.problem, trackable(), models::VehicleParams{});
    it = cache.emplace(scene, std::move(p)).first;
  }
  return it->second;
}

SafetyParams monitor_of(const planner::Problem& prob, bool follow) {
  SafetyParams sp;
  sp.set_geofence(prob.arena);
  sp.follow_plan = follow;
  return sp;
}

// From every 50 ms of the plan: the planned input held rollout_hold_s, then the fallback
// tracking the plan; the largest distance to the plan's point at the same time.
double follow_stray_m(const planner::Trajectory& t, const SafetyParams& sp) {
  const models::VehicleParams vp;
  Rules rules(sp, vp);
  rules.set_plan(track_plan_of(t, vp));
  double worst = 0.0;
  for (double t0 = 0.0; t0 <= t.duration_s(); t0 += 0.05) {
    std::vector<models::State> traj;
    double cmin = 0;
    rules.check_rollout(t.state_at(t0), t.input_at(t0), &cmin, &traj, t0);
    EXPECT_GE(static_cast<double>(traj.size() - 1) * sp.rollout_dt_s, t.duration_s() - t0 - 1e-6)
        << "the rollout follows the plan to its end";
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const double tk = t0 + static_cast<double>(k) * sp.rollout_dt_s;
      worst = std::max(worst, (traj[k].segment<3>(models::kP) - rules.plan()->at(tk).p_W).norm());
    }
  }
  return worst;
}

class PlanFollow : public ::testing::TestWithParam<std::string> {};

TEST_P(PlanFollow, TrackerReproducesThePlannedInputOnThePlan) {
  const Planned& p = planned(GetParam());
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  const models::VehicleParams vp;
  const auto plan = track_plan_of(p.result.full, vp);
  const autopilot::TrackController tc(autopilot::TrackGains{}, vp);
  // On the plan's 10 ms samples (state and input as the plan gives them there), the
  // feedback has nothing to correct: the output is the planned input.
  for (int k = 0; k * 0.01 < p.result.full.duration_s(); ++k) {
    const double t = k * 0.01;
    const models::Input u = tc.update(p.result.full.state_at(t), plan->at(t));
    EXPECT_LT((u - p.result.full.input_at(t)).cwiseAbs().maxCoeff(), 0.05) << "at " << t << " s";
  }
}

TEST_P(PlanFollow, FallbackFollowsThePlanClosely) {
  const Planned& p = planned(GetParam());
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  const double stray = follow_stray_m(p.result.full, monitor_of(p.problem, true));
  EXPECT_LT(stray, 0.16) << "measured 0.06-0.15 m on scenes 1 and 2";
}

TEST_P(PlanFollow, MonitorCertifiesTheWholePlanWhenItFollows) {
  const Planned& p = planned(GetParam());
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  Rules rules(monitor_of(p.problem, true), models::VehicleParams{});
  rules.set_obstacles(p.problem.obstacles);
  const PathCertification c = certify_trajectory(rules, p.result.full);
  EXPECT_EQ(c.certified, c.samples) << "first refusal at " << c.first_refusal_s << " s: "
                                    << reason_text(c.first_refusal_reasons);
  EXPECT_GT(c.min_rollout_clearance_m, 0.0);
}

TEST_P(PlanFollow, TheStraightBrakeAloneRefusesPartsOfTheSamePlan) {
  const Planned& p = planned(GetParam());
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  Rules rules(monitor_of(p.problem, false), models::VehicleParams{});
  rules.set_obstacles(p.problem.obstacles);
  const PathCertification c = certify_trajectory(rules, p.result.full);
  EXPECT_LT(c.fraction(), 0.99) << "a plan that is not stoppable from every node: the brake cannot take it";
}

INSTANTIATE_TEST_SUITE_P(Scenes, PlanFollow, ::testing::Values("scene1.yaml", "scene2.yaml"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

TEST(PlanFollowRules, PlanTimeNearFindsThePlanAndRefusesOffTube) {
  const Planned& p = planned("scene1.yaml");
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  const models::VehicleParams vp;
  Rules rules(monitor_of(p.problem, true), vp);
  EXPECT_TRUE(std::isnan(rules.plan_time_near(p.result.full.state_at(0.5), 0.4))) << "no plan set";
  rules.set_plan(track_plan_of(p.result.full, vp));
  EXPECT_NEAR(rules.plan_time_near(p.result.full.state_at(0.8), 0.7), 0.8, 0.011);
  EXPECT_NEAR(rules.plan_time_near(p.result.full.state_at(1.2), std::nan("")), 1.2, 0.011);
  models::State off = p.result.full.state_at(0.8);
  off[models::kP] += 0.5;
  EXPECT_TRUE(std::isnan(rules.plan_time_near(off, 0.7))) << "0.5 m off the plan: beyond the 0.3 m tube";
  models::State fast = p.result.full.state_at(0.8);
  fast[models::kV + 1] += 2.0;
  EXPECT_TRUE(std::isnan(rules.plan_time_near(fast, 0.7))) << "2 m/s off the plan's velocity";
  SafetyParams no_follow = monitor_of(p.problem, false);
  Rules off_rules(no_follow, vp);
  off_rules.set_plan(track_plan_of(p.result.full, vp));
  EXPECT_TRUE(std::isnan(off_rules.plan_time_near(p.result.full.state_at(0.8), 0.7))) << "follow_plan off";
}

}  // namespace
}  // namespace vlrr::safety
