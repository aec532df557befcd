// The monitor's state machine: WAITING, PASS, BRAKE with hysteresis, controller death,
// odometry loss, counters. Open loop (the closed loop is in closed_loop_test.cpp).
#include "participants/lib/monitor/monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace vlrr::safety {
namespace {

using models::kP;
using models::kV;

const models::VehicleParams kVp{};

Odometry odom_at(double t, const Eigen::Vector3d& p, double vx = 0.0) {
  Odometry o;
  o.stamp_s = t;
  o.x = models::hover_state(p);
  o.x[kV] = vx;
  return o;
}

MotorCommand cmd_at(double t, std::uint64_t seq, const models::Input& u = models::hover_input(kVp)) {
  MotorCommand c;
  c.stamp_s = t;
  c.seq = seq;
  c.u_N = u;
  return c;
}

// An obstacle 1 m ahead of a vehicle hovering at (0, 0, 1); one safe proposal at t = 0.
TickOutput hover_near_obstacle(SafetyMonitor& m, std::uint64_t& seq) {
  m.set_obstacles({{1.0, 0.0, 0.10, 1.8}});
  m.on_odometry(odom_at(0.0, {0, 0, 1}));
  m.on_proposal(cmd_at(0.0, ++seq));
  return m.tick(0.0);
}

// 10 ms on, at 2 m/s toward the obstacle, a proposal with a 5 N difference between the
// motor pairs: tips over toward the obstacle.
TickOutput tip_toward_obstacle(SafetyMonitor& m, double& t, std::uint64_t& seq) {
  t += 0.01;
  m.on_odometry(odom_at(t, {0, 0, 1}, 2.0));
  m.on_proposal(cmd_at(t, ++seq, models::Input(1.0, 1.0, 3.0, 3.0)));
  return m.tick(t);
}

TEST(Monitor, GivenNoOdometryWhenTickedThenWaitingWithMotorsAtMinimum) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_proposal(cmd_at(0.0, 1));
  const TickOutput out = m.tick(0.0);
  EXPECT_EQ(out.state, MonitorState::kWaiting);
  EXPECT_EQ(out.u_N, models::Input::Constant(kVp.motor_force_min_N));
  EXPECT_TRUE(out.reasons & kOdomStale);
}

TEST(Monitor, GivenAirborneOdometryButNoProposalWhenTickedThenWaitingAndHovering) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_odometry(odom_at(0.0, {0, 0, 1}));
  const TickOutput out = m.tick(0.0);
  EXPECT_EQ(out.state, MonitorState::kWaiting);
  EXPECT_EQ(out.source, "fallback:hold");
  EXPECT_NEAR(out.u_N.sum(), kVp.weight_N(), 0.5);
  // On the floor instead: motors stay at their minimum.
  SafetyMonitor g(SafetyParams{}, kVp);
  g.on_odometry(odom_at(0.0, {0, 0, 0}));
  EXPECT_EQ(g.tick(0.0).u_N, models::Input::Constant(kVp.motor_force_min_N));
}

TEST(Monitor, GivenSafeProposalWhenTickedThenPassedThroughUnchanged) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_odometry(odom_at(1.0, {0, 0, 1}));
  const models::Input u(1.9, 2.0, 1.95, 2.0);
  m.on_proposal(cmd_at(1.0, 1, u));
  const TickOutput out = m.tick(1.0);
  EXPECT_EQ(out.state, MonitorState::kPass);
  EXPECT_TRUE(out.from_proposal);
  EXPECT_EQ(out.u_N, u);
  EXPECT_EQ(out.reasons, 0u);
  EXPECT_EQ(m.counters().approved, 1u);
  m.tick(1.01);  // the same proposal again: not counted twice
  EXPECT_EQ(m.counters().approved, 1u);
  EXPECT_EQ(m.counters().proposals, 1u);
}

TEST(Monitor, GivenVetoWhenProposalsTurnSafeThenFallbackHoldsUntilHysteresisHasPassed) {
  SafetyParams p;
  SafetyMonitor m(p, kVp);
  double t = 0.0;
  std::uint64_t seq = 0;
  ASSERT_EQ(hover_near_obstacle(m, seq).state, MonitorState::kPass);
  TickOutput out = tip_toward_obstacle(m, t, seq);
  EXPECT_EQ(out.state, MonitorState::kBrake);
  EXPECT_FALSE(out.from_proposal);
  EXPECT_TRUE(out.reasons & kKeepOut);
  EXPECT_EQ(m.counters().vetoed, 1u);
  // Safe again (at rest, hover): held for hysteresis_s, then passed.
  double t_safe = -1;
  for (int k = 0; k < 50; ++k) {
    t += 0.01;
    m.on_odometry(odom_at(t, {0, 0, 1}));
    m.on_proposal(cmd_at(t, ++seq));
    out = m.tick(t);
    if (out.from_proposal) {
      t_safe = t;
      break;
    }
    EXPECT_TRUE(out.reasons & kHysteresis);
    EXPECT_EQ(out.state, MonitorState::kBrake);
  }
  ASSERT_GT(t_safe, 0);
  EXPECT_NEAR(t_safe - 0.02, p.hysteresis_s, 0.011);
  EXPECT_EQ(out.state, MonitorState::kPass);
  EXPECT_GT(m.counters().fallback_commands, 20u);
}

// GIVEN a controller that paused (a starved process: its proposals went stale) WHEN it
// answers again, fresh and safe, THEN it passes after late_hysteresis_s, not hysteresis_s;
// and an episode that also had a path reason needs the long one.
TEST(Monitor, GivenVetoForLatenessAloneWhenProposalsFreshAgainThenTheShortHysteresis) {
  SafetyParams p;
  ASSERT_LT(p.late_hysteresis_s + 0.05, p.hysteresis_s);
  auto resume_after = [&](bool also_keep_out) {
    SafetyMonitor m(p, kVp);
    double t = 0.0;
    std::uint64_t seq = 0;
    EXPECT_EQ(hover_near_obstacle(m, seq).state, MonitorState::kPass);
    if (also_keep_out) {
      EXPECT_TRUE(tip_toward_obstacle(m, t, seq).reasons & kKeepOut);
    }
    for (int k = 0; k < 10; ++k) {  // 100 ms without a proposal
      t += 0.01;
      m.on_odometry(odom_at(t, {0, 0, 1}));
      m.tick(t);
    }
    EXPECT_EQ(m.state(), MonitorState::kBrake);
    EXPECT_TRUE(m.status().reasons & kProposalStale);
    const double back = t + 0.01;
    for (int k = 0; k < 60; ++k) {
      t += 0.01;
      m.on_odometry(odom_at(t, {0, 0, 1}));
      m.on_proposal(cmd_at(t, ++seq));
      if (m.tick(t).from_proposal) return t - back;
    }
    return -1.0;
  };
  const double late = resume_after(false), mixed = resume_after(true);
  EXPECT_NEAR(late, p.late_hysteresis_s, 0.011);
  EXPECT_NEAR(mixed, p.hysteresis_s, 0.011);
}

TEST(Monitor, GivenControllerDeadWhenTickedThenBrakeUntilItSpeaksAgain) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_odometry(odom_at(0.0, {0, 0, 1}));
  m.on_proposal(cmd_at(0.0, 1));
  ASSERT_EQ(m.tick(0.0).state, MonitorState::kPass);
  m.controller_dead(0.005);
  m.on_odometry(odom_at(0.01, {0, 0, 1}));
  TickOutput out = m.tick(0.01);  // the proposal itself is still fresh, the controller is not alive
  EXPECT_EQ(out.state, MonitorState::kBrake);
  EXPECT_TRUE(out.reasons & kControllerDead);
  m.on_proposal(cmd_at(0.02, 2));
  m.on_odometry(odom_at(0.02, {0, 0, 1}));
  out = m.tick(0.02);
  EXPECT_FALSE(out.reasons & kControllerDead);
  EXPECT_TRUE(out.reasons & kHysteresis);
}

TEST(Monitor, GivenStaleProposalWhenTickedThenBrakeAndCommandAlwaysGiven) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_odometry(odom_at(0.0, {0, 0, 1}));
  m.on_proposal(cmd_at(0.0, 1));
  m.tick(0.0);
  for (int k = 1; k <= 20; ++k) {
    const double t = 0.01 * k;
    m.on_odometry(odom_at(t, {0, 0, 1}));
    const TickOutput out = m.tick(t);
    EXPECT_TRUE(out.u_N.allFinite());
    if (t > 0.051) {
      EXPECT_EQ(out.state, MonitorState::kBrake);
      EXPECT_TRUE(out.reasons & kProposalStale);
    }
  }
}

TEST(Monitor, GivenOdometryLostWhenTickedThenBrakeThenLandAfterTheLongTimeout) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_odometry(odom_at(0.0, {0, 0, 1}));
  m.on_proposal(cmd_at(0.0, 1));
  m.tick(0.0);
  MonitorState at_0_5 = MonitorState::kWaiting, at_1_1 = MonitorState::kWaiting;
  for (int k = 1; k <= 110; ++k) {
    const double t = 0.01 * k;
    m.on_proposal(cmd_at(t, 1 + static_cast<std::uint64_t>(k)));
    const TickOutput out = m.tick(t);
    if (k == 50) at_0_5 = out.state;
    if (k == 110) at_1_1 = out.state;
    if (t > 0.06 && t < 0.99) {
      EXPECT_TRUE(out.reasons & kOdomStale);
    }
  }
  EXPECT_EQ(at_0_5, MonitorState::kBrake);
  EXPECT_EQ(at_1_1, MonitorState::kLand);
}

// The dead-man (issue 21, off by default): once the operator's heartbeat was heard, missing
// it deadman_timeout_s holds (proposals refused) and deadman_land_after_s more lands.
TEST(Monitor, GivenDeadManOnWhenTheOperatorsHeartbeatStopsThenHoldThenLand) {
  for (const double timeout : {0.0, 0.5}) {
    SCOPED_TRACE(timeout > 0 ? "dead-man on" : "dead-man off");
    SafetyParams p;
    p.deadman_timeout_s = timeout;
    p.deadman_land_after_s = 1.0;
    SafetyMonitor m(p, kVp);
    std::uint64_t seq = 0;
    double t = 0.0;
    TickOutput out;
    auto step = [&](bool beat) {
      t += 0.01;
      if (beat) m.on_operator_heartbeat(t);
      m.on_odometry(odom_at(t, {0, 0, 1}));
      m.on_proposal(cmd_at(t, ++seq));
      out = m.tick(t);
    };
    while (t < 1.0) step(true);
    EXPECT_TRUE(out.from_proposal);
    while (t < 1.0 + 0.45) step(false);  // within the timeout
    EXPECT_TRUE(out.from_proposal);
    while (t < 1.0 + 0.6) step(false);
    if (timeout == 0.0) {
      EXPECT_TRUE(out.from_proposal);
      EXPECT_EQ(m.operator_override(), OperatorOverride::kNone);
      continue;
    }
    EXPECT_FALSE(out.from_proposal);
    EXPECT_TRUE(out.reasons & kOperatorHold);
    EXPECT_EQ(m.operator_override(), OperatorOverride::kHold);
    while (t < 1.0 + 1.45) step(false);
    EXPECT_EQ(m.operator_override(), OperatorOverride::kHold);
    while (t < 1.0 + 1.6) step(false);
    EXPECT_EQ(m.operator_override(), OperatorOverride::kLand);
    EXPECT_EQ(out.state, MonitorState::kLand);
    EXPECT_TRUE(out.reasons & kOperatorLand);
    // A heartbeat back does not undo the landing (only arm on the floor does).
    step(true);
    EXPECT_EQ(m.operator_override(), OperatorOverride::kLand);
  }
}

TEST(Monitor, GivenDeadManOnButNoHeartbeatEverThenItStaysOut) {
  SafetyParams p;
  p.deadman_timeout_s = 0.2;
  SafetyMonitor m(p, kVp);
  std::uint64_t seq = 0;
  TickOutput out;
  for (double t = 0.01; t < 2.0; t += 0.01) {
    m.on_odometry(odom_at(t, {0, 0, 1}));
    m.on_proposal(cmd_at(t, ++seq));
    out = m.tick(t);
  }
  EXPECT_TRUE(out.from_proposal);
  EXPECT_EQ(m.operator_override(), OperatorOverride::kNone);
}

TEST(Monitor, GivenOutOfOrderOdometryWhenReceivedThenTheNewestIsKept) {
  SafetyMonitor m(SafetyParams{}, kVp);
  m.on_odometry(odom_at(1.0, {0, 0, 1}));
  m.on_odometry(odom_at(0.5, {5, 5, 1}));  // late, older
  m.on_proposal(cmd_at(1.0, 1));
  EXPECT_EQ(m.tick(1.0).state, MonitorState::kPass);
}

// A plan along +x, 1.5 m in 2 s rest to rest (x = 1.5 (3s² - 2s³), s = t / 2), at 1 m.
std::shared_ptr<const autopilot::TrackPlan> straight_plan() {
  std::vector<autopilot::TrackPoint> pts;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * 0.01, s = t / 2.0;
    autopilot::TrackPoint q;
    q.t_s = t;
    q.p_W = Eigen::Vector3d(1.5 * (3 * s * s - 2 * s * s * s), 0, 1);
    q.v_W = Eigen::Vector3d(1.5 * (6 * s - 6 * s * s) / 2.0, 0, 0);
    q.a_W = Eigen::Vector3d(1.5 * (6 - 12 * s) / 4.0, 0, 0);
    q.u_N = models::hover_input(kVp);
    pts.push_back(q);
  }
  return std::make_shared<const autopilot::TrackPlan>(std::move(pts));
}

// On the plan at plan time 1 s (x 0.75, 1.125 m/s), a non-finite proposal: vetoed.
TickOutput veto_on_plan(SafetyMonitor& m, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  const auto plan = straight_plan();
  m.set_plan(plan);
  const autopilot::TrackPoint q = plan->at(1.0);
  m.on_odometry(odom_at(0.0, q.p_W + offset, q.v_W.x()));
  m.on_proposal(cmd_at(0.0, 1));
  m.tick(0.0);
  m.on_odometry(odom_at(0.01, plan->at(1.01).p_W + offset, plan->at(1.01).v_W.x()));
  m.on_proposal(cmd_at(0.01, 2, models::Input::Constant(std::nan(""))));
  return m.tick(0.01);
}

TEST(Monitor, GivenAPlanWhenAProposalIsVetoedOnItThenTheFallbackFollowsThePlan) {
  SafetyMonitor m(SafetyParams{}, kVp);
  const TickOutput out = veto_on_plan(m);
  EXPECT_FALSE(out.from_proposal);
  EXPECT_TRUE(out.reasons & kProposalNonFinite);
  EXPECT_EQ(out.source, "fallback:follow");
  EXPECT_NEAR(m.status().plan_t_s, 1.01, 0.011);
  EXPECT_LT(m.status().plan_error_m, 0.01);
}

TEST(Monitor, GivenAPlanWhenOffItsTubeThenTheFallbackBrakesStraight) {
  SafetyMonitor m(SafetyParams{}, kVp);
  const TickOutput out = veto_on_plan(m, Eigen::Vector3d(0, 0.5, 0));
  EXPECT_EQ(out.source, "fallback:brake");
  EXPECT_NEAR(m.status().plan_error_m, 0.5, 0.01);
}

TEST(Monitor, GivenFollowPlanOffThenTheFallbackBrakesStraight) {
  SafetyParams p;
  p.follow_plan = false;
  SafetyMonitor m(p, kVp);
  EXPECT_EQ(veto_on_plan(m).source, "fallback:brake");
  EXPECT_TRUE(std::isnan(m.status().plan_t_s));
}

TEST(Monitor, GivenAPlanWhenTheOperatorHoldsThenTheFallbackBrakesInsteadOfFollowing) {
  SafetyMonitor m(SafetyParams{}, kVp);
  veto_on_plan(m);
  ASSERT_TRUE(m.operator_command(1 /* HOLD */, 0.02).accepted);
  m.on_odometry(odom_at(0.02, straight_plan()->at(1.02).p_W, straight_plan()->at(1.02).v_W.x()));
  m.on_proposal(cmd_at(0.02, 3));
  const TickOutput out = m.tick(0.02);
  EXPECT_TRUE(out.reasons & kOperatorHold);
  EXPECT_EQ(out.source, "fallback:brake");
}

TEST(Monitor, GivenFollowingWhenTheVehicleLeavesTheTubeThenTheFallbackBrakes) {
  SafetyMonitor m(SafetyParams{}, kVp);
  ASSERT_EQ(veto_on_plan(m).source, "fallback:follow");
  m.on_odometry(odom_at(0.02, straight_plan()->at(1.02).p_W + Eigen::Vector3d(0, 0.6, 0), 1.0));
  m.on_proposal(cmd_at(0.02, 3, models::Input::Constant(std::nan(""))));
  EXPECT_EQ(m.tick(0.02).source, "fallback:brake");
}

}  // namespace
}  // namespace vlrr::safety
