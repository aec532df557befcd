// vlrr-safety-monitor as a process over DDS: it passes safe proposals through, vetoes a
// proposal whose rollout enters an obstacle's keep-out (fallback in charge, reasons in
// SafetyStatus), and when the controller falls silent it keeps commanding the vehicle.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"
#include "vlrr_msgs/msg/MissionPlanPubSubTypes.h"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/OperatorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/SafetyStatusPubSubTypes.h"
#include "vlrr_msgs/msg/TrajectoryPubSubTypes.h"

namespace vlrr {
namespace {

using testing::Process;
namespace C = vlrr_msgs::msg::SafetyStatus_Constants;

struct Rig {
  SystemClock clock;
  dds::Participant part;
  dds::Writer<nav_msgs::msg::dds_::Odometry_>& odom;
  dds::Writer<vlrr_msgs::msg::dds_::MotorCommand_>& proposed;
  dds::Writer<vlrr_msgs::msg::dds_::MissionPlan_>& plan;
  std::mutex m;
  std::vector<vlrr_msgs::msg::dds_::MotorCommand_> approved;
  std::vector<int64_t> approved_at_ns;
  vlrr_msgs::msg::dds_::SafetyStatus_ status;
  bool have_status = false;
  // What the feeder thread sends at 100 Hz.
  std::mutex feed_m;
  models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
  bool propose = true;
  std::atomic<bool> stop{false};
  std::thread feeder;

  Rig()
      : part("test_safety_node", testing::local_qos_options()),
        odom(part.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom())),
        proposed(part.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_proposed())),
        plan(part.writer<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(topics::mission_plan())) {
    part.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
        topics::control_approved(), [this](const vlrr_msgs::msg::dds_::MotorCommand_& c, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> l(m);
          approved.push_back(c);
          approved_at_ns.push_back(clock.now_ns());
        });
    part.reader<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(
        topics::safety_status(), [this](const vlrr_msgs::msg::dds_::SafetyStatus_& s, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> l(m);
          status = s;
          have_status = true;
        });
    feeder = std::thread([this] {
      const models::VehicleParams vp;
      uint64_t seq = 0;
      while (!stop) {
        models::State xs;
        bool p;
        {
          std::lock_guard<std::mutex> l(feed_m);
          xs = x;
          p = propose;
        }
        const int64_t now = clock.now_ns();
        odom.write(convert::to_odometry(xs, now));
        if (p) proposed.write(convert::to_motor_command(models::hover_input(vp), now, seq++, "test"));
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
  ~Rig() {
    stop = true;
    feeder.join();
  }
  void send_plan_with_obstacle_at(double x_m, double y_m) {
    vlrr_msgs::msg::dds_::MissionPlan_ p;
    p.request_id("test");
    p.status(vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK);
    p.flight_altitude_m(1.0);
    vlrr_msgs::msg::dds_::PlanPoint_ t;
    t.position().x(0.0);
    t.position().y(1.0);
    t.position().z(1.0);
    p.targets().push_back(t);
    vlrr_msgs::msg::dds_::PlanPoint_ o;
    o.position().x(x_m);
    o.position().y(y_m);
    o.radius_m(0.10);
    o.height_m(1.8);
    p.obstacles().push_back(o);
    plan.write(p);
  }
  std::string last_source() {
    std::lock_guard<std::mutex> l(m);
    return approved.empty() ? "" : approved.back().source();
  }
  vlrr_msgs::msg::dds_::SafetyStatus_ last_status() {
    std::lock_guard<std::mutex> l(m);
    return status;
  }
  std::size_t count() {
    std::lock_guard<std::mutex> l(m);
    return approved.size();
  }
};

// GIVEN a hovering vehicle and hover proposals far from any obstacle THEN the monitor
// passes them through (source "test") and reports PASS.
// WHEN the vehicle then moves fast toward an obstacle holding the same command THEN the
// proposals are vetoed: the approved commands come from the fallback and SafetyStatus
// says BRAKE with KEEP_OUT and counts the vetoes.
TEST(SafetyNode, GivenSafeThenPassesWhenHeadingIntoKeepOutThenVetoesWithFallback) {
  Process mon({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain",
               std::to_string(testing::test_domain())});
  Rig rig;
  rig.send_plan_with_obstacle_at(1.0, 0.0);
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 20.0)) << mon.err();
  ASSERT_TRUE(testing::eventually([&] { return rig.last_status().state() == C::STATE_PASS; }, 5.0));
  {
    std::lock_guard<std::mutex> l(rig.feed_m);
    // 0.39 m from the keep-out edge at 4 m/s: the 0.05 s hold and the emergency brake
    // (12 m/s²) need about 0.87 m.
    rig.x = models::hover_state(Eigen::Vector3d(0.2, 0.0, 1.0));
    rig.x.segment<3>(models::kV) = Eigen::Vector3d(4.0, 0.0, 0.0);
  }
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source().rfind("fallback", 0) == 0; }, 5.0)) << rig.last_source();
  ASSERT_TRUE(testing::eventually([&] { return rig.last_status().state() == C::STATE_BRAKE; }, 5.0));
  // The status comes at 10 Hz and on state changes: wait for one that counted the vetoes.
  EXPECT_TRUE(testing::eventually([&] { return rig.last_status().vetoed() > 0 && rig.last_status().fallback_commands() > 0; }, 5.0));
  const auto st = rig.last_status();
  EXPECT_TRUE(st.reasons() & (C::REASON_KEEP_OUT | C::REASON_PATH_KEEP_OUT | C::REASON_HYSTERESIS)) << st.reason_text();
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(5.0));
  EXPECT_EQ(mon.exit_code(), 0) << mon.err();
}

// GIVEN the monitor passing proposals WHEN the controller stops proposing THEN approved
// commands keep coming at the output rate (from the fallback) — the vehicle is never
// left without a command — and the status names the reason.
TEST(SafetyNode, GivenControllerSilentThenFallbackKeepsCommanding) {
  Process mon({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain",
               std::to_string(testing::test_domain())});
  Rig rig;
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 20.0)) << mon.err();
  {
    std::lock_guard<std::mutex> l(rig.feed_m);
    rig.propose = false;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::size_t before = rig.count();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const std::size_t after = rig.count();
  // 100 Hz nominal; at least half of it on a loaded machine.
  EXPECT_GE(after - before, 50u);
  EXPECT_EQ(rig.last_source().rfind("fallback", 0), 0u) << rig.last_source();
  const auto st = rig.last_status();
  EXPECT_NE(st.state(), C::STATE_PASS);
  EXPECT_TRUE(st.reasons() & (C::REASON_PROPOSAL_STALE | C::REASON_CONTROLLER_DEAD)) << st.reason_text();
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(5.0));
}

// A controller's trajectory from the hover at (0, 0, 1): 1.5 m along +x in 2 s, rest to
// rest. `break_at` >= 0 makes that point's time go backwards (malformed).
vlrr_msgs::msg::dds_::Trajectory_ straight_trajectory(int break_at = -1) {
  const models::VehicleParams vp;
  control::PlannedTrajectory t;
  t.id = 1;
  t.planned_s = 2.0;
  for (int k = 0; k <= 200; ++k) {
    const double tk = k * 0.01, s = tk / 2.0;
    models::State x = models::hover_state(Eigen::Vector3d(1.5 * (3 * s * s - 2 * s * s * s), 0, 1));
    x[models::kV] = 1.5 * (6 * s - 6 * s * s) / 2.0;
    t.t_s.push_back(k == break_at ? 0.0 : tk);
    t.x.push_back(x);
    t.u.push_back(models::hover_input(vp));
  }
  return convert::to_trajectory(t, 0, "test");
}

// GIVEN the controller's trajectory on /vlrr/nmpc/trajectory WHEN the controller falls
// silent on it THEN the fallback follows the trajectory ("fallback:follow"); a malformed
// trajectory replaces it and is refused: the fallback brakes straight, and the monitor
// goes on.
TEST(SafetyNode, GivenATrajectoryWhenTheControllerFallsSilentThenTheFallbackFollowsIt) {
  Process mon({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain",
               std::to_string(testing::test_domain())});
  Rig rig;
  auto& traj = rig.part.writer<vlrr_msgs::msg::dds_::Trajectory_PubSubType>(topics::nmpc_trajectory());
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 20.0)) << mon.err();
  traj.write(straight_trajectory());
  ASSERT_TRUE(testing::eventually([&] { return mon.err().find("trajectory 1 of plan 'test'") != std::string::npos; },
                                  5.0))
      << mon.err();
  {
    std::lock_guard<std::mutex> l(rig.feed_m);
    rig.propose = false;
  }
  EXPECT_TRUE(testing::eventually([&] { return rig.last_source() == "fallback:follow"; }, 5.0)) << rig.last_source();

  {
    std::lock_guard<std::mutex> l(rig.feed_m);
    rig.propose = true;
  }
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 5.0)) << rig.last_source();
  traj.write(straight_trajectory(50));
  ASSERT_TRUE(testing::eventually([&] { return mon.err().find("refused: point 50") != std::string::npos; }, 5.0))
      << mon.err();
  {
    std::lock_guard<std::mutex> l(rig.feed_m);
    rig.propose = false;
  }
  EXPECT_TRUE(testing::eventually([&] { return rig.last_source() == "fallback:brake" || rig.last_source() == "fallback:hold"; }, 5.0))
      << rig.last_source();
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(5.0));
  EXPECT_EQ(mon.exit_code(), 0) << mon.err();
}

// GIVEN the monitor passing a hovering vehicle's proposals WHEN the operator runs
// `vlrr mission hold` THEN the proposals are refused (fallback, OPERATOR_HOLD); `resume`
// lets them pass again; `kill` cuts the motors (minimum force, LANDED, OPERATOR_KILL) and a
// later `hold` is refused by the monitor (kill > hold). Every command exits 0 once
// acknowledged.
TEST(SafetyNode, GivenOperatorCommandsThenHoldRefusesResumePassesAndKillCutsTheMotors) {
  const std::string domain = std::to_string(testing::test_domain());
  Process mon({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain", domain});
  Rig rig;
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 20.0)) << mon.err();
  auto op = [&](const char* what) {
    Process p({"vlrr", "mission", what, "--qos", testing::local_qos(), "--domain", domain, "--wait", "10"});
    EXPECT_TRUE(p.wait(30.0)) << what;
    EXPECT_EQ(p.exit_code(), 0) << what << ": " << p.err();
    return p.out();
  };
  op("hold");
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source().rfind("fallback", 0) == 0; }, 5.0)) << rig.last_source();
  ASSERT_TRUE(testing::eventually([&] { return (rig.last_status().reasons() & C::REASON_OPERATOR_HOLD) != 0; }, 5.0))
      << rig.last_status().reason_text();
  EXPECT_EQ(rig.last_status().state(), C::STATE_BRAKE);
  op("resume");
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 5.0)) << rig.last_source();
  op("kill");
  const models::VehicleParams vp;
  ASSERT_TRUE(testing::eventually([&] { return rig.last_status().state() == C::STATE_LANDED; }, 5.0));
  EXPECT_TRUE(rig.last_status().reasons() & C::REASON_OPERATOR_KILL) << rig.last_status().reason_text();
  {
    std::lock_guard<std::mutex> l(rig.m);
    ASSERT_FALSE(rig.approved.empty());
    for (double f : rig.approved.back().force_newton()) EXPECT_DOUBLE_EQ(f, vp.motor_force_min_N);
  }
  op("hold");  // acknowledged by DDS, refused by the monitor
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(rig.last_status().state(), C::STATE_LANDED);
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(5.0));
  EXPECT_NE(mon.err().find("hold: refused, killed (kill > hold)"), std::string::npos) << mon.err();
}

// GIVEN the dead-man on (0.3 s) and the operator's heartbeat heard WHEN it stops THEN the
// monitor holds (OPERATOR_HOLD, the fallback in charge) and then lands.
TEST(SafetyNode, GivenDeadManOnWhenTheHeartbeatStopsThenHoldThenLand) {
  const std::string cfg = "/tmp/vlrr_test_" + std::to_string(getpid()) + "_deadman.yaml";
  { std::ofstream(cfg) << "safety:\n  deadman_timeout_s: 0.3\n  deadman_land_after_s: 1.0\n"; }
  Process mon({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain", std::to_string(testing::test_domain()),
               "--config", cfg});
  Rig rig;
  auto& hb = rig.part.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_heartbeat());
  std::atomic<bool> beating{true};
  std::thread beater([&] {
    while (beating) {
      vlrr_msgs::msg::dds_::OperatorCommand_ c;
      c.command(vlrr_msgs::msg::OperatorCommand_Constants::HEARTBEAT);
      hb.write(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 20.0)) << mon.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(rig.last_source(), "test");  // heartbeats keep it flying the proposals
  beating = false;
  beater.join();
  ASSERT_TRUE(testing::eventually([&] { return (rig.last_status().reasons() & C::REASON_OPERATOR_HOLD) != 0; }, 5.0))
      << rig.last_status().reason_text();
  EXPECT_EQ(rig.last_source().rfind("fallback", 0), 0u) << rig.last_source();
  EXPECT_TRUE(testing::eventually([&] { return (rig.last_status().reasons() & C::REASON_OPERATOR_LAND) != 0; }, 5.0))
      << rig.last_status().reason_text();
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(5.0));
  EXPECT_NE(mon.err().find("dead-man on"), std::string::npos) << mon.err();
  EXPECT_NE(mon.err().find("operator override: none -> hold"), std::string::npos) << mon.err();
  std::remove(cfg.c_str());
}

// GIVEN a config with an unknown key THEN the monitor refuses to start: exit code 2 and
// the key named.
// GIVEN node.trace_csv WHEN the monitor passes proposals and then vetoes THEN the file has a
// row per tick: the proposals passed (source "test") and the veto (BRAKE, its reason, the
// fallback), with the estimate's position; an unwritable path stops the node naming the key.
TEST(SafetyNode, GivenTraceCsvThenEveryTickDecisionIsWritten) {
  const std::string base = "/tmp/vlrr_test_" + std::to_string(getpid()) + "_safety_trace";
  { std::ofstream(base + ".yaml") << "node:\n  trace_csv: " << base << ".csv\n"; }
  {
    Process mon({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain",
                 std::to_string(testing::test_domain()), "--config", base + ".yaml"});
    Rig rig;
    rig.send_plan_with_obstacle_at(1.0, 0.0);
    ASSERT_TRUE(testing::eventually([&] { return rig.last_source() == "test"; }, 20.0)) << mon.err();
    {
      std::lock_guard<std::mutex> l(rig.feed_m);
      rig.x = models::hover_state(Eigen::Vector3d(0.2, 0.0, 1.0));
      rig.x.segment<3>(models::kV) = Eigen::Vector3d(4.0, 0.0, 0.0);
    }
    ASSERT_TRUE(testing::eventually([&] { return rig.last_source().rfind("fallback", 0) == 0; }, 5.0));
    mon.signal(SIGTERM);
    ASSERT_TRUE(mon.wait(5.0));
    EXPECT_EQ(mon.exit_code(), 0) << mon.err();
  }
  std::ifstream in(base + ".csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("t_s,state,reasons,source,x_m,", 0), 0u) << line;
  int passed = 0, vetoed = 0, rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (line.find(",PASS,,test,") != std::string::npos) ++passed;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 19u) << line;
    // The estimate is the odometry brought forward to the tick: near (0.2, 0, 1) at 4 m/s.
    if (f[1] == "BRAKE" && f[2].find("KEEP_OUT") != std::string::npos && f[3].rfind("fallback:", 0) == 0 &&
        std::abs(std::stod(f[4]) - 0.2) < 0.15 && std::abs(std::stod(f[6]) - 1.0) < 0.05 &&
        std::abs(std::stod(f[7]) - 4.0) < 0.5)
      ++vetoed;
  }
  EXPECT_GT(passed, 0);
  EXPECT_GT(vetoed, 0) << "a veto row with the fallback and the estimate at (0.2, 0, 1)";
  EXPECT_GE(rows, passed + vetoed);
  std::remove((base + ".csv").c_str());

  { std::ofstream(base + ".yaml") << "node:\n  trace_csv: /nonexistent_dir/trace.csv\n"; }
  Process bad({"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain",
               std::to_string(testing::test_domain()), "--config", base + ".yaml"});
  ASSERT_TRUE(bad.wait(20.0));
  EXPECT_NE(bad.exit_code(), 0);
  EXPECT_NE(bad.err().find("trace_csv"), std::string::npos) << bad.err();
  std::remove((base + ".yaml").c_str());
}

TEST(SafetyNode, GivenBadConfigThenExitCodeTwoNamingTheKey) {
  const std::string cfg = "/tmp/vlrr_test_" + std::to_string(getpid()) + "_safety_bad.yaml";
  { std::ofstream(cfg) << "safety:\n  rollout_horizon_s: -1\n"; }
  Process mon({"vlrr-safety-monitor", "--config", cfg});
  ASSERT_TRUE(mon.wait(10.0));
  EXPECT_EQ(mon.exit_code(), 2);
  EXPECT_NE(mon.err().find("rollout_horizon_s"), std::string::npos) << mon.err();
  std::remove(cfg.c_str());
}

}  // namespace
}  // namespace vlrr
