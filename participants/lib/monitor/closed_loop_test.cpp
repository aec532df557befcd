// The monitor in closed loop with the simulator plant (drag, motor lag, noise, floor,
// collisions): a controller that stops, odometry that stops, a controller that steers into
// an obstacle, a vehicle that starts inside a keep-out.
#include <gtest/gtest.h>

#include <deque>

#include <cstdio>
#include <memory>

#include "models/plant.hpp"
#include "participants/lib/autopilot/autopilot_controller.hpp"
#include "participants/lib/autopilot/test_support.hpp"
#include "participants/lib/monitor/monitor.hpp"

namespace vlrr::safety {
namespace {

using models::kP;
using models::kV;
namespace at = autopilot::testing;

const models::VehicleParams kVp{};
constexpr double kDt = 0.01;  // [s] 100 Hz, as the DDS node ticks

// A controller flying straight to a point and hovering there (the built-in hold mode),
// whatever is in the way.
class HoldAtController : public control::Controller {
 public:
  explicit HoldAtController(Eigen::Vector3d goal) : pilot_(autopilot::PilotParams{}, kVp), goal_(std::move(goal)) {}
  std::string name() const override { return "rogue"; }
  void set_mission(const control::Mission& m, const models::State& x) override {
    seq_.set_mission(m.targets_W, x.segment<3>(kP));
    pilot_.hold(goal_, x);
  }
  models::Input update(double t, const models::State& x) override { return pilot_.update(t, x); }
  const control::TargetSequencer& sequencer() const override { return seq_; }
  control::ControllerStatus status() const override { return {}; }

 private:
  autopilot::Pilot pilot_;
  Eigen::Vector3d goal_;
  control::TargetSequencer seq_;
};

struct Loop {
  models::Plant plant{models::PlantParams{}, kVp, 99};
  SafetyMonitor monitor{SafetyParams{}, kVp};
  control::Controller* controller = nullptr;
  double controller_stops_s = 1e9;  // [s] the controller process dies
  double odom_stops_s = 1e9;        // [s] the mocap stream stops
  double t_last_proposal = 0;
  bool dead_reported = false;
  std::uint64_t seq = 0;
  TickOutput last;
  double max_touchdown_speed = 0;  // [m/s] vertical speed on reaching the floor
  bool was_on_floor = false;
  double odom_delay_s = 0.0;  // [s] the monitor sees the state this late (mocap + transport)
  std::deque<std::pair<double, models::State>> odom_queue;
  double max_z = -1e9;

  Loop(const control::Mission& mission, const models::State& x0, control::Controller* c) : controller(c) {
    plant.set_obstacles(mission.obstacles);
    plant.reset(x0);
    monitor.set_mission(mission);
    controller->set_mission(mission, x0);
  }
  void run_until(double t_end) {
    while (plant.time_s() < t_end - 1e-9) {
      const double t = plant.time_s();
      if (t < odom_stops_s) {
        odom_queue.emplace_back(t, plant.state());
        while (odom_queue.size() > 1 && odom_queue[1].first <= t - odom_delay_s + 1e-9) odom_queue.pop_front();
        if (odom_queue.front().first <= t - odom_delay_s + 1e-9)
          monitor.on_odometry({odom_queue.front().first, odom_queue.front().second});
      }
      if (t < controller_stops_s) {
        MotorCommand cmd;
        cmd.stamp_s = t;
        cmd.seq = ++seq;
        cmd.u_N = controller->update(t, plant.state());
        monitor.on_proposal(cmd);
        monitor.on_predicted_path(controller->predicted_path());
        t_last_proposal = t;
      } else if (!dead_reported && t - t_last_proposal > 0.05) {  // the DDS deadline
        monitor.controller_dead(t);
        dead_reported = true;
      }
      last = monitor.tick(t);
      const double vz = plant.state()[kV + 2];
      ASSERT_TRUE(plant.step(last.u_N, kDt));
      if (plant.on_floor() && !was_on_floor) max_touchdown_speed = std::max(max_touchdown_speed, -vz);
      was_on_floor = plant.on_floor();
      max_z = std::max(max_z, plant.state()[kP + 2]);
    }
  }
  Eigen::Vector3d p() const { return plant.state().segment<3>(kP); }
  double speed() const { return plant.state().segment<3>(kV).norm(); }
};

control::Mission scene1() { return at::mission_from_scene(load_scene(at::scene_path("scene1"))); }

TEST(SafetyClosedLoop, GivenAutopilotThroughTheMonitorWhenFlownThenEverythingPassesAndEveryTargetIsReached) {
  const control::Mission m = scene1();
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  Loop loop(m, models::hover_state(Eigen::Vector3d(0, 0, 1)), &ctl);
  while (!ctl.sequencer().complete() && loop.plant.time_s() < 40.0) loop.run_until(loop.plant.time_s() + 0.1);
  EXPECT_TRUE(ctl.sequencer().complete());
  EXPECT_EQ(loop.plant.collisions(), 0);
  EXPECT_EQ(loop.monitor.counters().vetoed, 0u) << loop.monitor.status().reason_text;
  std::printf("[safety] autopilot through the monitor, scene1: %.2f s, %llu proposals, %llu vetoed, min clearance %.3f m\n",
              loop.plant.time_s(), static_cast<unsigned long long>(loop.monitor.counters().proposals),
              static_cast<unsigned long long>(loop.monitor.counters().vetoed), loop.monitor.status().min_clearance_m);
}

TEST(SafetyClosedLoop, GivenControllerStopsMidFlightWhenMonitorTicksThenVehicleBrakesAndHolds) {
  const control::Mission m = scene1();
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  Loop loop(m, models::hover_state(Eigen::Vector3d(0, 0, 1)), &ctl);
  while (loop.speed() < 1.0 && loop.plant.time_s() < 10.0) loop.run_until(loop.plant.time_s() + kDt);
  loop.controller_stops_s = loop.plant.time_s();
  const double v_at_stop = loop.speed();
  const Eigen::Vector3d p_at_stop = loop.p();
  const Eigen::Vector3d v_dir = loop.plant.state().segment<3>(kV).normalized();
  loop.run_until(loop.controller_stops_s + 6.0);
  EXPECT_GT(v_at_stop, 0.99);  // it was flying
  EXPECT_EQ(loop.last.state, MonitorState::kBrake);
  EXPECT_TRUE(loop.last.reasons & (kControllerDead | kProposalStale));
  EXPECT_LT(loop.speed(), 0.1);
  EXPECT_LT((loop.p() - loop.monitor.hold_point()).norm(), 0.15);
  // Held where it stopped: ahead, within the braking distance (world::BrakeModel: the
  // deadline and the turn at speed, the jerk ramp, v²/2a), not pulled back to where the
  // controller stopped.
  const SafetyParams sp;
  const world::BrakeModel brake{sp.brake_acc_mps2, sp.brake_jerk_mps3, sp.proposal_timeout_s};
  const double braking = brake.stop_distance_m(v_at_stop);
  const Eigen::Vector3d ahead = loop.monitor.hold_point() - p_at_stop;
  EXPECT_GT(ahead.dot(v_dir), 0.5 * braking) << ahead.transpose();
  EXPECT_LT(ahead.norm(), braking + 0.1) << ahead.transpose();
  EXPECT_EQ(loop.plant.collisions(), 0);
  std::printf("[safety] controller stopped at %.2f m/s: holds %.3f m from the hold point, speed %.3f m/s\n", v_at_stop,
              (loop.p() - loop.monitor.hold_point()).norm(), loop.speed());
}

// GIVEN the vehicle at 3 m/s and odometry 20 ms late (mocap, filter and DDS, as over the
// real loop) WHEN the controller is gone THEN the emergency fallback brakes and holds: it
// neither oscillates nor climbs away (faster inner-loop gains did, over DDS).
TEST(SafetyClosedLoop, GivenLateOdometryAndFastVehicleWhenControllerGoneThenFallbackBrakesAndHoldsLevel) {
  control::Mission m;
  m.targets_W.emplace_back(1.5, 0.0, 1.0);
  models::State x0 = models::hover_state(Eigen::Vector3d(-1.5, 0.0, 1.0));
  x0[kV + 0] = 3.0;
  HoldAtController ctl(Eigen::Vector3d(1.5, 0.0, 1.0));
  Loop loop(m, x0, &ctl);
  loop.odom_delay_s = 0.02;
  loop.controller_stops_s = 0.1;  // it speaks, then dies: the monitor brakes
  loop.run_until(8.0);
  EXPECT_EQ(loop.last.state, MonitorState::kBrake);
  EXPECT_LT(loop.speed(), 0.15);
  EXPECT_LT(std::abs(loop.p().z() - 1.0), 0.25);
  EXPECT_LT(loop.max_z, 1.6);
  EXPECT_LT(loop.p().x(), 2.5 - kVp.radius_m);
  std::printf("[safety] late odometry, brake from 3 m/s: stopped at x %.2f m, z %.2f m (max %.2f m), speed %.3f m/s\n",
              loop.p().x(), loop.p().z(), loop.max_z, loop.speed());
}

// Without odometry nothing observes the attitude: the plant's thrust noise (σ 0.03 N per
// motor per 10 ms step) random-walks the body rates, so the attitude error grows like t^1.5
// (about 5° after 1 s, 14° after 2 s) whatever the monitor commands. The fallback holds on
// its dead-reckoned estimate for odom_lost_land_s, then descends fast (1 m/s aimed, thrust
// 0.70..0.97 of the weight) to keep the blind time short. These tests fly in an open arena.
struct BlindResult {
  double hold_drift_m = 0;     // [m] horizontal, during the first second without odometry
  double land_drift_m = 0;     // [m] horizontal, loss to touchdown
  double touchdown_mps = 0;    // [m/s]
  double landed_after_s = -1;  // [s] after the loss
};

BlindResult lose_odometry(control::Controller& ctl, const control::Mission& m, const models::State& x0,
                          double lose_at_s, double min_speed_mps = 0.0) {
  Loop loop(m, x0, &ctl);
  while ((loop.plant.time_s() < lose_at_s || loop.speed() < min_speed_mps) && loop.plant.time_s() < 20.0)
    loop.run_until(loop.plant.time_s() + kDt);
  const double t_loss = loop.plant.time_s();
  loop.odom_stops_s = t_loss;
  const Eigen::Vector3d p_loss = loop.p();
  const double v_loss = loop.speed();
  BlindResult r;
  loop.run_until(t_loss + 0.99);
  EXPECT_EQ(loop.last.state, MonitorState::kBrake);  // holding on the dead-reckoned estimate
  EXPECT_TRUE(loop.last.reasons & kOdomStale);
  r.hold_drift_m = (loop.p() - p_loss).head<2>().norm();
  loop.run_until(t_loss + 1.05);
  EXPECT_EQ(loop.last.state, MonitorState::kLand);
  while (loop.last.state != MonitorState::kLanded && loop.plant.time_s() < t_loss + 15.0)
    loop.run_until(loop.plant.time_s() + kDt);
  EXPECT_EQ(loop.last.state, MonitorState::kLanded);
  r.landed_after_s = loop.plant.time_s() - t_loss;
  loop.run_until(loop.plant.time_s() + 0.5);
  EXPECT_TRUE(loop.plant.on_floor());
  EXPECT_EQ(loop.last.u_N, models::Input::Constant(kVp.motor_force_min_N));
  EXPECT_EQ(loop.plant.collisions(), 0);
  r.land_drift_m = (loop.p() - p_loss).head<2>().norm();
  r.touchdown_mps = loop.max_touchdown_speed;
  std::printf("[safety] odometry lost at %.2f m/s, %.2f m high: drift %.3f m after the 1 s hold, landed %.2f s after "
              "the loss %.3f m away, touchdown %.2f m/s\n",
              v_loss, p_loss.z(), r.hold_drift_m, r.landed_after_s, r.land_drift_m, r.touchdown_mps);
  return r;
}

TEST(SafetyClosedLoop, GivenOdometryStopsInHoverWhenMonitorTicksThenHoldThenLand) {
  HoldAtController ctl(Eigen::Vector3d(0.0, 0.0, 1.0));
  const BlindResult r = lose_odometry(ctl, control::Mission{}, models::hover_state(Eigen::Vector3d(0, 0, 1)), 0.5);
  EXPECT_LT(r.hold_drift_m, 0.3);
  EXPECT_LT(r.touchdown_mps, 2.0);
  EXPECT_LT(r.landed_after_s, 4.0);
}

TEST(SafetyClosedLoop, GivenOdometryStopsMidFlightWhenMonitorTicksThenBrakeOnTheEstimateThenLand) {
  control::Mission m;
  m.targets_W = {Eigen::Vector3d(2.0, 2.0, 1.0)};
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  const BlindResult r = lose_odometry(ctl, m, models::hover_state(Eigen::Vector3d(-2, -2, 1)), 0.5, 1.0);
  EXPECT_LT(r.hold_drift_m, 0.8);  // braking distance from flight speed included
  EXPECT_LT(r.touchdown_mps, 2.0);
}

TEST(SafetyClosedLoop, GivenCommandSteeringIntoAnObstacleWhenMonitorTicksThenVetoedAndNoCollision) {
  control::Mission m;
  m.obstacles.push_back({0.0, 0.0, 0.10, 1.8});
  HoldAtController rogue(Eigen::Vector3d(2.0, 0.0, 1.0));  // straight through the obstacle
  Loop loop(m, models::hover_state(Eigen::Vector3d(-2.0, 0.0, 1.0)), &rogue);
  loop.run_until(10.0);
  EXPECT_EQ(loop.plant.collisions(), 0);
  EXPECT_GT(loop.plant.min_clearance_m(), 0.0);
  EXPECT_GT(loop.monitor.counters().vetoed, 0u);
  EXPECT_LT(loop.p().x(), 0.0);  // it never got past
  std::printf("[safety] rogue controller: %llu vetoed of %llu, min clearance %.3f m (keep-out margin 0.05)\n",
              static_cast<unsigned long long>(loop.monitor.counters().vetoed),
              static_cast<unsigned long long>(loop.monitor.counters().proposals), loop.plant.min_clearance_m());
}

TEST(SafetyClosedLoop, GivenVehicleStartingInsideAKeepOutWhenMonitorTicksThenItBrakesAwayAndStaysOut) {
  control::Mission m;
  m.obstacles.push_back({0.0, 0.0, 0.10, 1.8});
  HoldAtController ctl(Eigen::Vector3d(0.39, 0.0, 1.0));  // insists on the point inside
  Loop loop(m, models::hover_state(Eigen::Vector3d(0.39, 0.0, 1.0)), &ctl);  // keep-out radius 0.41
  loop.run_until(0.02);
  EXPECT_EQ(loop.last.state, MonitorState::kBrake);
  EXPECT_TRUE(loop.last.reasons & kKeepOut);
  double best = -1;
  while (loop.plant.time_s() < 6.0) {
    loop.run_until(loop.plant.time_s() + kDt);
    best = std::max(best, loop.monitor.rules().clearance_m(loop.p()));
  }
  EXPECT_GT(best, SafetyParams{}.keep_out_margin_m);  // it got out of the keep-out
  EXPECT_GT(loop.p().x(), 0.3);                        // on its own side
  EXPECT_GT(loop.plant.min_clearance_m(), 0.0);        // never touched the obstacle
  EXPECT_EQ(loop.plant.collisions(), 0);
  std::printf("[safety] started inside the keep-out (clearance 0.03 m): got out to %.3f m, now %.3f m, %llu vetoed\n",
              best, loop.monitor.rules().clearance_m(loop.p()),
              static_cast<unsigned long long>(loop.monitor.counters().vetoed));
}



// ---------------------------------------------------------------------------------------
// The operator's commands (issue 21), in closed loop with the autopilot flying scene 1 at
// speed: kill > land > hold > the mission.

// Flies until the vehicle is at speed (> 1 m/s) and returns the loop.
void fly_to_speed(Loop& loop) {
  while (loop.speed() < 1.0 && loop.plant.time_s() < 10.0) loop.run_until(loop.plant.time_s() + kDt);
  ASSERT_GT(loop.speed(), 0.99);
}

TEST(SafetyClosedLoop, GivenFlightAtSpeedWhenTheOperatorKillsThenMotorsAtMinimumAtOnceAndItFalls) {
  const control::Mission m = scene1();
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  Loop loop(m, models::hover_state(Eigen::Vector3d(0, 0, 1)), &ctl);
  fly_to_speed(loop);
  const double z0 = loop.p().z();
  EXPECT_TRUE(loop.monitor.operator_command(4, loop.plant.time_s()).accepted);
  loop.run_until(loop.plant.time_s() + kDt);  // the very next tick
  EXPECT_EQ(loop.last.state, MonitorState::kLanded);
  EXPECT_TRUE(loop.last.reasons & kOperatorKill);
  EXPECT_FALSE(loop.last.from_proposal);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(loop.last.u_N[i], kVp.motor_force_min_N);
  loop.run_until(loop.plant.time_s() + 0.3);
  EXPECT_LT(loop.p().z(), z0 - 0.2);  // falling: the operator's call
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(loop.last.u_N[i], kVp.motor_force_min_N);
  // Nothing lower overrides a kill; arm is refused until it is on the floor.
  EXPECT_FALSE(loop.monitor.operator_command(3, loop.plant.time_s()).accepted);  // land
  EXPECT_FALSE(loop.monitor.operator_command(1, loop.plant.time_s()).accepted);  // hold
  EXPECT_FALSE(loop.monitor.operator_command(2, loop.plant.time_s()).accepted);  // resume
}

TEST(SafetyClosedLoop, GivenFlightAtSpeedWhenTheOperatorLandsThenItStopsDescendsAndCutsTheMotorsOnTheFloor) {
  const control::Mission m = scene1();
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  Loop loop(m, models::hover_state(Eigen::Vector3d(0, 0, 1)), &ctl);
  fly_to_speed(loop);
  EXPECT_TRUE(loop.monitor.operator_command(3, loop.plant.time_s()).accepted);
  EXPECT_FALSE(loop.monitor.operator_command(1, loop.plant.time_s()).accepted);  // hold < land
  loop.run_until(loop.plant.time_s() + kDt);
  EXPECT_EQ(loop.last.state, MonitorState::kLand);
  EXPECT_TRUE(loop.last.reasons & kOperatorLand);
  EXPECT_EQ(loop.last.source, "fallback:land");
  loop.run_until(loop.plant.time_s() + 8.0);
  EXPECT_EQ(loop.last.state, MonitorState::kLanded);
  EXPECT_TRUE(loop.plant.on_floor());
  EXPECT_LT(loop.max_touchdown_speed, SafetyParams{}.max_touchdown_speed_mps + 0.2);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(loop.last.u_N[i], kVp.motor_force_min_N);
  EXPECT_EQ(loop.plant.collisions(), 0);
  // On the floor: arm makes it ready again (WAITING), and the autopilot can take off.
  EXPECT_TRUE(loop.monitor.operator_command(5, loop.plant.time_s()).accepted);
  EXPECT_EQ(loop.monitor.operator_override(), OperatorOverride::kNone);
  std::printf("[safety] operator land: touchdown at %.2f m/s\n", loop.max_touchdown_speed);
}

TEST(SafetyClosedLoop, GivenFlightAtSpeedWhenTheOperatorHoldsThenItBrakesAndHoversUntilResumeThenFliesOn) {
  const control::Mission m = scene1();
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  Loop loop(m, models::hover_state(Eigen::Vector3d(0, 0, 1)), &ctl);
  fly_to_speed(loop);
  EXPECT_FALSE(loop.monitor.operator_command(2, loop.plant.time_s()).accepted);  // resume: not holding
  EXPECT_FALSE(loop.monitor.operator_command(6, loop.plant.time_s()).accepted);  // disarm: airborne
  EXPECT_TRUE(loop.monitor.operator_command(1, loop.plant.time_s()).accepted);
  const auto vetoed0 = loop.monitor.counters().vetoed;
  loop.run_until(loop.plant.time_s() + 3.0);
  EXPECT_EQ(loop.last.state, MonitorState::kBrake);
  EXPECT_TRUE(loop.last.reasons & kOperatorHold);
  EXPECT_FALSE(loop.last.from_proposal);
  EXPECT_LT(loop.speed(), 0.1);
  EXPECT_LT((loop.p() - loop.monitor.hold_point()).norm(), 0.15);
  EXPECT_GE(loop.monitor.counters().vetoed - vetoed0, 290u);  // every proposal of the 3 s refused
  const double t_resume = loop.plant.time_s();
  EXPECT_TRUE(loop.monitor.operator_command(2, t_resume).accepted);
  double passed_at = -1;
  while (loop.plant.time_s() < t_resume + 1.0) {
    loop.run_until(loop.plant.time_s() + kDt);
    if (loop.last.from_proposal) {
      passed_at = loop.plant.time_s();
      break;
    }
  }
  ASSERT_GT(passed_at, 0.0) << "proposals never passed after resume";
  EXPECT_NEAR(passed_at - t_resume, SafetyParams{}.late_hysteresis_s, 0.03);  // the short hysteresis
  loop.run_until(loop.plant.time_s() + 30.0);
  EXPECT_TRUE(ctl.sequencer().complete());  // the mission goes on to every target
  EXPECT_EQ(loop.plant.collisions(), 0);
}

}  // namespace
}  // namespace vlrr::safety
