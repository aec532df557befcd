// Each rule of the safety monitor alone.
#include "participants/lib/safety/rules.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "models/plant.hpp"

namespace vlrr::safety {
namespace {

using models::kP;
using models::kV;

const models::VehicleParams kVp{};
constexpr double kNow = 10.0;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Fixture {
  SafetyParams p;
  Rules rules{p, kVp};
  Odometry odom;
  MotorCommand cmd;
  Fixture() {
    rules.set_obstacles({{1.0, 0.0, 0.10, 1.8}});
    odom.stamp_s = kNow;
    odom.x = models::hover_state(Eigen::Vector3d(-0.5, 0.0, 1.0));
    cmd.stamp_s = kNow;
    cmd.u_N = models::hover_input(kVp);
  }
  Decision eval(const std::vector<control::PathPoint>* path = nullptr) const {
    return rules.evaluate(&odom, &cmd, path, models::hover_input(kVp), kNow);
  }
};

TEST(Rules, GivenFreshHoverAwayFromObstaclesWhenEvaluatedThenApproved) {
  Fixture f;
  const Decision d = f.eval();
  EXPECT_TRUE(d.approved()) << reason_text(d.reasons);
  EXPECT_NEAR(d.clearance_m, 1.5 - 0.10 - 0.26, 1e-9);
}

TEST(Rules, GivenOdometryOlderThanTimeoutWhenEvaluatedThenOdomStaleOnly) {
  Fixture f;
  f.odom.stamp_s = kNow - 0.051;
  EXPECT_EQ(f.eval().reasons, kOdomStale);
  f.odom.stamp_s = kNow - 0.049;
  EXPECT_EQ(f.eval().reasons, 0u);
  EXPECT_EQ(f.rules.evaluate(nullptr, &f.cmd, nullptr, f.cmd.u_N, kNow).reasons, kOdomStale);
}

TEST(Rules, GivenNonFiniteOdometryWhenEvaluatedThenOdomNonFinite) {
  Fixture f;
  f.odom.x[kV + 1] = kNaN;
  EXPECT_EQ(f.eval().reasons, kOdomNonFinite);
  Fixture g;
  g.odom.x.segment<4>(models::kQ) = Eigen::Vector4d(2, 0, 0, 0);  // not a rotation
  EXPECT_EQ(g.eval().reasons, kOdomNonFinite);
  Fixture h;
  h.odom.stamp_s = kNaN;
  EXPECT_EQ(h.eval().reasons, kOdomStale);
}

TEST(Rules, GivenStaleProposalWhenEvaluatedThenProposalStaleOnly) {
  Fixture f;
  f.cmd.stamp_s = kNow - 0.06;
  EXPECT_EQ(f.eval().reasons, kProposalStale);
  EXPECT_EQ(f.rules.evaluate(&f.odom, nullptr, nullptr, f.cmd.u_N, kNow).reasons, kProposalStale);
}

TEST(Rules, GivenNonFiniteProposalWhenEvaluatedThenProposalNonFinite) {
  Fixture f;
  f.cmd.u_N[2] = kNaN;
  EXPECT_EQ(f.eval().reasons, kProposalNonFinite);
  f.cmd.u_N[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.eval().reasons, kProposalNonFinite);
}

TEST(Rules, GivenForceOutOfRangeWhenEvaluatedThenForceLimit) {
  Fixture f;
  f.cmd.u_N[0] = kVp.motor_force_max_N + 0.01;
  EXPECT_TRUE(f.eval().reasons & kForceLimit);
  Fixture g;
  g.cmd.u_N[3] = -0.01;
  EXPECT_TRUE(g.eval().reasons & kForceLimit);
  Fixture h;
  h.cmd.u_N = models::Input::Constant(kVp.motor_force_max_N);  // at the limit: fine (climbs)
  EXPECT_FALSE(h.eval().reasons & kForceLimit);
}

TEST(Rules, GivenVehicleFlyingAtAnObstacleWhenEvaluatedThenKeepOut) {
  Fixture f;
  // 1.0 m to the centre, 0.59 m to the keep-out: at 4 m/s the 0.05 s hold and the
  // emergency brake (12 m/s²) need about 0.2 + 0.67 m.
  f.odom.x[kV + 0] = 4.0;
  f.odom.x[kP + 0] = 0.0;
  const Decision d = f.eval();
  EXPECT_EQ(d.reasons, kKeepOut);
  EXPECT_LT(d.rollout_min_clearance_m, 0.05);
  f.odom.x[kV + 0] = 0.0;  // the same place at rest: fine
  EXPECT_TRUE(f.eval().approved());
}

TEST(Rules, GivenVehicleAboveTheTopWhenEvaluatedThenNoKeepOut) {
  Fixture f;
  f.odom.x = models::hover_state(Eigen::Vector3d(1.0, 0.0, 2.2));  // right over the mast
  EXPECT_TRUE(f.eval().approved());
  f.odom.x[kP + 2] = 1.82;  // within the margin above the top
  EXPECT_TRUE(f.eval().reasons & kKeepOut);
}

TEST(Rules, GivenVehicleInsideAKeepOutWhenEvaluatedThenKeepOut) {
  Fixture f;
  f.odom.x = models::hover_state(Eigen::Vector3d(1.3, 0.0, 1.0));
  EXPECT_TRUE(f.eval().reasons & kKeepOut);
  EXPECT_LT(f.eval().clearance_m, 0.0);
}

TEST(Rules, GivenSegmentCrossingTheKeepOutBetweenSamplesWhenCheckedThenDetected) {
  Fixture f;
  // Both ends far outside, the segment right through the obstacle.
  EXPECT_FALSE(f.rules.in_keep_out(Eigen::Vector3d(0.0, 0.0, 1.0)));
  EXPECT_FALSE(f.rules.in_keep_out(Eigen::Vector3d(2.0, 0.0, 1.0)));
  EXPECT_TRUE(f.rules.segment_in_keep_out(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(2.0, 0.0, 1.0)));
  EXPECT_FALSE(f.rules.segment_in_keep_out(Eigen::Vector3d(0.0, 1.0, 1.0), Eigen::Vector3d(2.0, 1.0, 1.0)));
}

TEST(Rules, GivenVehicleFlyingAtTheWallWhenEvaluatedThenGeofence) {
  Fixture f;
  f.rules.set_obstacles({});
  f.odom.x = models::hover_state(Eigen::Vector3d(1.8, 0.0, 1.0));
  // 0.44 m from the fence with the vehicle's radius: at 3 m/s the 0.1 s hold and the
  // brake at 5 m/s² need about 1.2 m; at 0.5 m/s about 0.1 m.
  f.odom.x[kV + 0] = 3.0;
  EXPECT_EQ(f.eval().reasons, kGeofence);
  f.odom.x[kV + 0] = 0.5;
  EXPECT_TRUE(f.eval().approved());
  // Upwards through the ceiling.
  Fixture g;
  g.odom.x = models::hover_state(Eigen::Vector3d(0, 0, 2.9));
  g.cmd.u_N = models::Input::Constant(kVp.motor_force_max_N);
  EXPECT_TRUE(g.eval().reasons & kGeofence);
}

TEST(Rules, GivenDescentToTheFloorWhenEvaluatedThenOnlyAFastTouchdownIsRefused) {
  Fixture f;
  f.odom.x = models::hover_state(Eigen::Vector3d(-1, 0, 0.3));
  f.odom.x[kV + 2] = -0.8;
  f.cmd.u_N = models::hover_input(kVp);  // keeps descending at 0.8 m/s: below the floor gently
  EXPECT_TRUE(f.eval().approved()) << reason_text(f.eval().reasons);
  f.odom.x[kV + 2] = -2.0;
  EXPECT_EQ(f.eval().reasons, kGeofence);
}

TEST(Rules, GivenPredictedPathThroughAKeepOutWhenEvaluatedThenPathKeepOut) {
  Fixture f;
  std::vector<control::PathPoint> path(3);
  path[0].p_W = Eigen::Vector3d(-0.5, 0, 1);
  path[1].p_W = Eigen::Vector3d(0.5, 0, 1);
  path[2].p_W = Eigen::Vector3d(1.5, 0, 1);  // past the obstacle at x = 1
  EXPECT_EQ(f.eval(&path).reasons, kPathKeepOut);
  path[2].p_W = Eigen::Vector3d(0.5, 1.0, 1);
  EXPECT_TRUE(f.eval(&path).approved());
  path[2].p_W = Eigen::Vector3d(0.5, 3.0, 1);  // out of the arena
  EXPECT_EQ(f.eval(&path).reasons, kGeofence);
}

// GIVEN a vehicle at 5 m/s WHEN the monitor rolls out its brake THEN with the vehicle's
// drag modelled the rollout ends where the plant (same drag; no motor lag or noise) flown
// by the same fallback ends; with the paper's model (no drag) it stops later than the plant.
TEST(Rules, GivenTheVehiclesDragWhenTheBrakeIsRolledOutThenItEndsWhereThePlantDoes) {
  models::PlantParams pp;
  pp.motor_lag_enabled = false;
  pp.thrust_noise_enabled = false;
  SafetyParams p;
  p.arena.min_m = {-20.0, -20.0, 0.0};
  p.arena.max_m = {20.0, 20.0, 5.0};
  models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1));
  x0[kV] = 5.0;
  const auto ends = [&](const models::VehicleParams& model) {
    const Rules rules(p, model);
    std::vector<models::State> traj;
    double cmin = 0;
    EXPECT_EQ(rules.check_rollout(x0, models::hover_input(model), &cmin, &traj), 0u);
    // The same fallback (hold, then the brake) flying the plant.
    models::Plant plant(pp, kVp, 1);
    plant.reset(x0);
    autopilot::Pilot pilot(p.fallback, model);
    const double dt = p.rollout_dt_s;
    for (std::size_t k = 0; k + 1 < traj.size(); ++k) {
      const double t = static_cast<double>(k) * dt;
      models::Input u = models::hover_input(model);
      if (t >= p.rollout_hold_s - 1e-9) {
        if (k == static_cast<std::size_t>(std::lround(p.rollout_hold_s / dt)))
          pilot.brake(plant.state(), rules.brake_limits(), rules.hold_point_fn());
        u = pilot.update(t, plant.state());
      }
      EXPECT_TRUE(plant.step(u, dt));
    }
    return std::make_pair(traj.back()[kP], plant.state()[kP]);
  };
  const auto [rolled_d, flown_d] = ends(models::identified_on(kVp, pp));
  EXPECT_NEAR(rolled_d, flown_d, 0.02) << "the rollout predicts the plant";
  const auto [rolled_0, flown_0] = ends(kVp);
  EXPECT_GT(rolled_0 - flown_0, 0.05) << "without drag it predicts a longer stop than the plant makes";
}

TEST(Rules, GivenPositionInOrNearAKeepOutWhenSafePointAskedThenPushedOutAndInsideTheFence) {
  Fixture f;
  const Eigen::Vector3d s = f.rules.safe_point(Eigen::Vector3d(1.2, 0.0, 1.0));
  EXPECT_NEAR((s.head<2>() - Eigen::Vector2d(1.0, 0.0)).norm(), 0.10 + 0.26 + 0.05 + 0.15, 1e-9);
  EXPECT_GT(s.x(), 1.0);  // radially out, on its own side
  const Eigen::Vector3d c = f.rules.safe_point(Eigen::Vector3d(1.0, 0.0, 1.0));  // dead centre
  EXPECT_FALSE(f.rules.in_keep_out(c));
  const Eigen::Vector3d w = f.rules.safe_point(Eigen::Vector3d(-2.6, 0.0, 3.5));
  EXPECT_LE(w.x(), 0.0);
  EXPECT_GE(w.x(), -2.5 + 0.26 + 0.1 - 1e-12);
  EXPECT_LE(w.z(), 3.0);
  const Eigen::Vector3d far = f.rules.safe_point(Eigen::Vector3d(-1.0, 0.5, 1.0));
  EXPECT_EQ(far, Eigen::Vector3d(-1.0, 0.5, 1.0));  // already safe: unchanged
}

TEST(Rules, GivenReasonBitsWhenSpelledThenNamesJoined) {
  EXPECT_EQ(reason_text(0), "");
  EXPECT_EQ(reason_text(kOdomStale | kKeepOut), "ODOM_STALE|KEEP_OUT");
  EXPECT_EQ(reason_text(kHysteresis), "HYSTERESIS");
}

}  // namespace
}  // namespace vlrr::safety

namespace vlrr::safety {
namespace {

TEST(SafetyParamsConfig, GivenYamlWhenLoadedThenNestedFallbackReadAndBadValuesRefused) {
  const SafetyParams p = load_config<SafetyParams>(
      load_yaml_string("odom_timeout_s: 0.1\nfallback: {cascade: {tilt_max_deg: 30}}\n", "t.yaml"), "t.yaml");
  EXPECT_DOUBLE_EQ(p.odom_timeout_s, 0.1);
  EXPECT_DOUBLE_EQ(p.fallback.cascade.tilt_max_deg, 30.0);
  EXPECT_DOUBLE_EQ(p.rollout_horizon_s, 1.0);
  EXPECT_TRUE(p.rollout_recovery);
  EXPECT_THROW(load_config<SafetyParams>(load_yaml_string("odom_lost_land_s: 0.01\n", "t.yaml"), "t.yaml"), ConfigError);
  EXPECT_THROW(load_config<SafetyParams>(load_yaml_string("blind_thrust_max_frac: 1.0\n", "t.yaml"), "t.yaml"),
               ConfigError);
  EXPECT_THROW(load_config<SafetyParams>(load_yaml_string("no_such_key: 1\n", "t.yaml"), "t.yaml"), ConfigError);
}

// The geofence is the one arena key the controllers read too (models::ArenaParams); the
// monitor's old geofence_min_m/max_m keys are refused by name.
TEST(SafetyParamsConfig, GivenArenaKeyWhenLoadedThenGeofenceIsItsBoxAndOldKeysOrInvertedAxesAreNamed) {
  const SafetyParams p = load_config<SafetyParams>(
      load_yaml_string("arena: {min_m: [-1.5, -2.0, 0.0], max_m: [1.5, 2.0, 2.5]}\n", "t.yaml"), "t.yaml");
  EXPECT_EQ(p.arena.box().min_W, Eigen::Vector3d(-1.5, -2.0, 0.0));
  EXPECT_EQ(p.arena.box().max_W, Eigen::Vector3d(1.5, 2.0, 2.5));
  const Rules rules(p, kVp);
  EXPECT_TRUE(rules.in_geofence(Eigen::Vector3d(0.0, 1.5, 1.0), 0.0));
  EXPECT_FALSE(rules.in_geofence(Eigen::Vector3d(1.4, 0.0, 1.0), 0.0));  // the disc (0.26 m) crosses x = 1.5
  EXPECT_FALSE(rules.in_geofence(Eigen::Vector3d(0.0, 0.0, 2.6), 0.0));  // above the top
  const auto error_of = [](const std::string& text) {
    try {
      load_config<SafetyParams>(load_yaml_string(text, "t.yaml"), "t.yaml", "safety");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string inverted = error_of("safety: {arena: {min_m: [1, -1, 0], max_m: [-1, 1, 2]}}\n");
  EXPECT_NE(inverted.find("safety.arena.min_m: must be below max_m"), std::string::npos) << inverted;
  const std::string old = error_of("safety: {geofence_min_m: [-2, -2, 0]}\n");
  EXPECT_NE(old.find("safety.geofence_min_m: unknown key"), std::string::npos) << old;
}

// A planned flight, judged sample by sample: a coast at constant velocity (hover thrust
// tilted to nothing: the velocity stays) along y = 0 from x = -2 at 1 m/s, for 3 s, in
// the fixture's world (an obstacle at x = 1, the fence at x = 2.5).
PlanSample coast(double vx) {
  return [vx](double t) {
    models::State x = models::hover_state(Eigen::Vector3d(-2.0 + vx * t, 0.0, 1.0));
    x[kV] = vx;
    return std::make_pair(x, models::hover_input(kVp));
  };
}

TEST(CertifyPlan, GivenAPlanThatStopsShortOfEverythingWhenCertifiedThenEverySamplePasses) {
  Fixture f;
  f.rules.set_obstacles({});
  const PathCertification c = certify_plan(f.rules, coast(0.5), 2.0, 0.1);  // ends at x = -1
  EXPECT_EQ(c.samples, 21);
  EXPECT_EQ(c.certified, 21);
  EXPECT_DOUBLE_EQ(c.fraction(), 1.0);
  EXPECT_LT(c.first_refusal_s, 0.0);
  EXPECT_TRUE(c.refused_s.empty());
}

TEST(CertifyPlan, GivenAPlanThroughAnObstacleWhenCertifiedThenTheRefusalsNameKeepOutInOneInterval) {
  Fixture f;
  const PathCertification c = certify_plan(f.rules, coast(1.0), 3.0, 0.05);  // x from -2 to 1: into the obstacle
  EXPECT_GT(c.certified, 0);  // the start is far from it
  EXPECT_LT(c.certified, c.samples);
  ASSERT_GE(c.first_refusal_s, 0.0);
  EXPECT_TRUE(c.first_refusal_reasons & kKeepOut) << reason_text(c.first_refusal_reasons);
  // Refused from the first refusal to the end, as one interval, and never before the
  // brake's reach (keep-out edge at x = 1 - 0.41; 1 m/s stops within ~0.2 m).
  ASSERT_EQ(c.refused_s.size(), 1u);
  EXPECT_DOUBLE_EQ(c.refused_s[0].first, c.first_refusal_s);
  EXPECT_DOUBLE_EQ(c.refused_s[0].second, 3.0);
  EXPECT_GT(-2.0 + c.first_refusal_s, 1.0 - 0.41 - 0.5);
  EXPECT_LT(c.min_rollout_clearance_m, f.p.keep_out_margin_m);
}

}  // namespace
}  // namespace vlrr::safety
