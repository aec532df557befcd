#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "participants/lib/cascade/pilot.hpp"
#include "participants/lib/cascade/track.hpp"
#include "models/plant.hpp"

namespace vlrr::autopilot {
namespace {

TrackPoint point(double t, double x, double vx) {
  TrackPoint q;
  q.t_s = t;
  q.p_W = Eigen::Vector3d(x, 0, 1);
  q.v_W = Eigen::Vector3d(vx, 0, 0);
  return q;
}

TEST(TrackPlan, InterpolatesAndRestsAfterItsEnd) {
  const TrackPlan plan({point(0.0, 0.0, 1.0), point(1.0, 1.0, 1.0)});
  ASSERT_FALSE(plan.empty());
  EXPECT_NEAR(plan.at(0.25).p_W.x(), 0.25, 1e-12);
  EXPECT_NEAR(plan.at(-1.0).p_W.x(), 0.0, 1e-12);
  const TrackPoint end = plan.at(2.0);
  EXPECT_NEAR(end.p_W.x(), 1.0, 1e-12);
  EXPECT_EQ(end.v_W.norm(), 0.0) << "after the end: at rest";
  EXPECT_FALSE(end.u_N.allFinite()) << "no planned forces after the end";
}

TEST(TrackPlan, RejectsTimesThatDoNotIncreaseAndNonFinitePoints) {
  EXPECT_TRUE(TrackPlan({point(0.0, 0.0, 0.0), point(0.0, 1.0, 0.0)}).empty());
  TrackPoint bad = point(1.0, 1.0, 0.0);
  bad.p_W.y() = std::nan("");
  EXPECT_TRUE(TrackPlan({point(0.0, 0.0, 0.0), bad}).empty());
}

TEST(TrackPlan, NearestTimeWeighsVelocity) {
  // Out along x and back: x = 0.5 is passed at t 0.5 (v +1) and at t 1.5 (v -1).
  const TrackPlan plan({point(0.0, 0.0, 1.0), point(1.0, 1.0, 0.0), point(2.0, 0.0, -1.0)});
  EXPECT_NEAR(plan.nearest_s(Eigen::Vector3d(0.5, 0, 1), Eigen::Vector3d(-1, 0, 0), 0.0, 2.0, 0.5), 2.0, 1e-9)
      << "points only: the returning sample with v -1 is the nearest";
  EXPECT_NEAR(plan.nearest_s(Eigen::Vector3d(0.0, 0, 1), Eigen::Vector3d(1, 0, 0), 0.0, 2.0, 0.5), 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(TrackPlan().nearest_s(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, 1)));
}

TEST(TrackController, HoldsAPointFromAnOffsetStartWithoutTumbling) {
  const models::VehicleParams vp;
  const TrackController tc(TrackGains{}, vp);
  TrackPoint h;
  h.p_W = Eigen::Vector3d(0, 0, 1);
  h.u_N = models::hover_input(vp);
  models::State x = models::hover_state(Eigen::Vector3d(0.3, -0.2, 0.8));
  x[models::kV] = 1.0;
  double worst_tilt_cos = 1.0;
  for (int k = 0; k < 300; ++k) {
    const models::Input u = tc.update(x, h);
    ASSERT_TRUE(u.allFinite());
    ASSERT_LE(u.maxCoeff(), vp.motor_force_max_N + 1e-9);
    ASSERT_GE(u.minCoeff(), vp.motor_force_min_N - 1e-9);
    x = models::rk4_step(vp, x, u, 0.01);
    models::normalize_quaternion(x);
    const double qx = x[models::kQ + 1], qy = x[models::kQ + 2];
    worst_tilt_cos = std::min(worst_tilt_cos, 1.0 - 2.0 * (qx * qx + qy * qy));
  }
  EXPECT_LT((x.segment<3>(models::kP) - h.p_W).norm(), 0.01);
  EXPECT_LT(x.segment<3>(models::kV).norm(), 0.02);
  EXPECT_GT(worst_tilt_cos, std::cos(45.0 * M_PI / 180.0));
}

// GIVEN a straight leg at 5 m/s flown through a plant with drag WHEN the tracker knows the
// vehicle's drag THEN it holds the reference (the thrust that drag takes is fed forward),
// and without it lags by about D·v/(m·pos_p) (0.1 m here).
TEST(TrackController, GivenTheVehiclesDragWhenTrackingAFastLegThenItDoesNotLag) {
  models::PlantParams pp;
  pp.motor_lag_enabled = false;
  pp.thrust_noise_enabled = false;
  pp.floor_enabled = false;
  const auto lag_after_1s = [&](const models::VehicleParams& model) {
    models::Plant plant(pp, models::VehicleParams{}, 1);
    const TrackController tc(TrackGains{}, model);
    models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
    x[models::kV] = 5.0;
    plant.reset(x);
    double t = 0.0;
    for (; t < 1.0 - 1e-9; t += 0.002) {
      TrackPoint r;  // constant velocity: no acceleration, level
      r.t_s = t;
      r.p_W = Eigen::Vector3d(5.0 * t, 0, 1);
      r.v_W = Eigen::Vector3d(5.0, 0, 0);
      if (!plant.step(tc.update(plant.state(), r), 0.002)) return 1e9;
    }
    return (plant.state().segment<3>(models::kP) - Eigen::Vector3d(5.0 * t, 0, 1)).norm();
  };
  const double with = lag_after_1s(models::identified_on(models::VehicleParams{}, pp));
  const double without = lag_after_1s(models::VehicleParams{});
  EXPECT_LT(with, 0.01);
  EXPECT_GT(without, 0.05) << "the paper's model (no drag): a lag the feedback alone leaves";
}

TEST(PilotTrack, FliesAStraightPlanAndHoversAtItsEnd) {
  const models::VehicleParams vp;
  // 1 m along x in 2 s, a smooth rest-to-rest profile (x = 3s² - 2s³).
  std::vector<TrackPoint> pts;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * 0.01, s = t / 2.0;
    TrackPoint q;
    q.t_s = t;
    q.p_W = Eigen::Vector3d(3 * s * s - 2 * s * s * s, 0, 1);
    q.v_W = Eigen::Vector3d((6 * s - 6 * s * s) / 2.0, 0, 0);
    q.a_W = Eigen::Vector3d((6 - 12 * s) / 4.0, 0, 0);
    pts.push_back(q);
  }
  auto plan = std::make_shared<const TrackPlan>(std::move(pts));
  Pilot pilot(PilotParams{}, vp);
  models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
  pilot.track(plan, 0.0, x, 10.0);
  ASSERT_EQ(pilot.mode(), Mode::kTrack);
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    const double t = 10.0 + k * 0.01;
    EXPECT_NEAR(pilot.track_time_s(t), k * 0.01, 1e-9);
    x = models::rk4_step(vp, x, pilot.update(t, x), 0.01);
    models::normalize_quaternion(x);
    worst = std::max(worst, (x.segment<3>(models::kP) - plan->at((k + 1) * 0.01).p_W).norm());
  }
  EXPECT_LT(worst, 0.03);
  EXPECT_NEAR(x[models::kP], 1.0, 0.01) << "hovering at the plan's end";

  Pilot empty(PilotParams{}, vp);
  empty.track(std::make_shared<const TrackPlan>(), 0.0, x, 0.0);
  EXPECT_EQ(empty.mode(), Mode::kHold) << "an empty plan: hold where it is";
}

}  // namespace
}  // namespace vlrr::autopilot
