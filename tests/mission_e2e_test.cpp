// The main job end to end: `vlrr mission run` starts perception, mocap ingest, the
// controller, the safety monitor and the simulator as separate processes over DDS on
// loopback, and flies the paper's scene 1. The tests read the launcher's JSON and files
// and check that no participant process is left behind, also on failure and on Ctrl-C.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <dirent.h>

#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>
#include <atomic>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace vlrr {
namespace {

using testing::Process;
namespace fs = std::filesystem;

std::string out_dir(const std::string& name) {
  const std::string d = "/tmp/vlrr_mission_" + std::to_string(getpid()) + "_" + name;
  fs::remove_all(d);
  return d;
}

// Processes whose command line mentions `needle` (the participants' configs live in the
// mission's out dir, so this finds exactly that mission's participants).
int processes_mentioning(const std::string& needle) {
  int n = 0;
  DIR* d = opendir("/proc");
  if (!d) return -1;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    std::ifstream f(std::string("/proc/") + e->d_name + "/cmdline");
    std::string cmd((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    for (auto& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle + "/config/") != std::string::npos) ++n;
  }
  closedir(d);
  return n;
}

std::vector<std::string> mission_args(const std::string& out, const std::string& controller) {
  return {"vlrr", "mission", "run", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--controller", controller,
          "--out", out, "--domain", std::to_string(testing::test_domain()), "--json", "--timeout", "40"};
}

nlohmann::json run_and_parse(const std::vector<std::string>& args, int* code) {
  Process p(args);
  EXPECT_TRUE(p.wait(150.0)) << "vlrr mission run did not finish";
  *code = p.exit_code();
  const std::string out = p.out();
  // The JSON is the last line of stdout.
  auto nl = out.rfind("\n{");
  nl = nl == std::string::npos ? (out.rfind('{', 0) == 0 ? 0 : std::string::npos) : nl + 1;
  if (nl == std::string::npos) {
    ADD_FAILURE() << "no JSON on stdout; stderr:\n" << p.err();
    return {};
  }
  try {
    return nlohmann::json::parse(out.substr(nl));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "bad JSON: " << e.what() << "\n" << out;
    return {};
  }
}

void expect_flown(const nlohmann::json& j, const std::string& out) {
  ASSERT_FALSE(j.is_null());
  EXPECT_TRUE(j.value("success", false)) << j.dump(2);
  EXPECT_EQ(j.value("targets_total", 0), 3);
  EXPECT_EQ(j.value("targets_reached", -1), 3);
  EXPECT_EQ(j.value("collisions", -1), 0);
  EXPECT_GT(j.value("min_clearance_m", -1.0), 0.0);
  // The true trajectory passes every true target closely (acceptance 0.15 m around the
  // detected point, perception error below 0.1 m in scene 1).
  EXPECT_LT(j.value("max_target_miss_m", 9.0), 0.25);
  EXPECT_GT(j.value("perception_s", 0.0), 0.0);
  EXPECT_LT(j.value("perception_s", 99.0), 10.0);
  EXPECT_GT(j.value("flight_s", 0.0), 0.5);
  EXPECT_NEAR(j.value("total_s", 0.0), j.value("perception_s", 0.0) + j.value("flight_s", 0.0), 0.05);
  for (const char* f : {"photo.png", "detection.png", "trajectory.png", "timeplot.png", "result.json", "trajectory.csv"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  const cv::Mat plot = cv::imread((fs::path(out) / "trajectory.png").string());
  EXPECT_GT(plot.cols, 400);
  for (const char* f : {"simulator", "mocap_ingest", "safety_monitor", "perception"})
    EXPECT_TRUE(fs::exists(fs::path(out) / "logs" / (std::string(f) + ".log"))) << f;
  EXPECT_EQ(processes_mentioning(out), 0) << "participants left running";
}

// GIVEN scene 1 WHEN the NMPC flies it over DDS THEN every target is reached without a
// collision, the result JSON has the keys of ARCHITECTURE.md and no process is left.
TEST(MissionEndToEnd, GivenSceneOneWhenNmpcFliesThenEveryTargetReachedSafely) {
  const std::string out = out_dir("nmpc");
  int code = -1;
  auto args = mission_args(out, "nmpc");
  args.insert(args.end(), {"--preset", "paper"});  // the seed's formulation, against its lockstep flight
  const auto j = run_and_parse(args, &code);
  EXPECT_EQ(code, 0);
  for (const char* k : {"scene", "controller", "perception_s", "flight_s", "total_s", "targets_reached", "targets_total",
                        "min_clearance_m", "collisions", "vetoes"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j.value("controller", ""), "nmpc");
  expect_flown(j, out);
  fs::remove_all(out);
  // The same scene flown in lockstep (one process, same plant, the monitor library in the
  // loop, true targets) agrees with the DDS flight within 25%.
  Process bench({"vlrr", "bench", "mission", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--controllers",
                 "nmpc-paper", "--json"});
  ASSERT_TRUE(bench.wait(120.0));
  ASSERT_EQ(bench.exit_code(), 0) << bench.err();
  const auto b = nlohmann::json::parse(bench.out());
  const auto& row = b.at("rows").at(0);
  EXPECT_TRUE(row.value("completed", false));
  const double lock = row.value("flight_s", 0.0), dds = j.value("flight_s", 0.0);
  EXPECT_NEAR(dds / lock, 1.0, 0.25) << "DDS " << dds << " s vs lockstep " << lock << " s";
  // The bench's physical-limit column: the planner's limit of scene 1 and the ratio to it.
  EXPECT_NEAR(row.value("limit_s", 0.0), 1.68, 0.05 * 1.68);
  EXPECT_NEAR(row.value("ratio_to_limit", 0.0), lock / row.value("limit_s", 1.0), 1e-9);
  std::printf("[mission] scene1 nmpc paper: DDS %.2f s, lockstep %.2f s\n", dds, lock);
}

// GIVEN scene 1 WHEN the fast preset (the default) flies it over DDS, its control
// participants real-time THEN every target is reached without a collision, and the NMPC's
// trajectory reaches the monitor on /vlrr/nmpc/trajectory (its log names it, and follows it:
// follow_plan is on).
TEST(MissionEndToEnd, GivenSceneOneWhenTheFastPresetFliesThenTheMonitorGetsItsTrajectory) {
  const std::string out = out_dir("fast");
  auto args = mission_args(out, "nmpc");
  args.insert(args.end(), {"--realtime"});  // no --preset: fast is the default
  int code = -1;
  const auto j = run_and_parse(args, &code);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j.value("preset", ""), "fast");
  expect_flown(j, out);
  // --realtime: each control participant asked for SCHED_FIFO at its priority, and says
  // whether it got it (root here; a user without CAP_SYS_NICE gets the warning instead).
  for (const auto& [who, prio] : {std::pair<const char*, int>{"safety_monitor", 30}, {"mocap_ingest", 29},
                                  {"simulator", 28}, {"nmpc", 20}}) {
    std::ifstream in(fs::path(out) / "logs" / (std::string(who) + ".log"));
    const std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool got = t.find("real-time: SCHED_FIFO priority " + std::to_string(prio)) != std::string::npos;
    const bool not_granted = t.find("real-time priority " + std::to_string(prio) + " not granted") != std::string::npos;
    EXPECT_TRUE(got != not_granted) << who << ": " << (geteuid() == 0 ? "root" : "not root");
    if (geteuid() == 0) EXPECT_TRUE(got) << who;
  }
  std::ifstream plog(fs::path(out) / "logs" / "perception.log");
  const std::string ptext((std::istreambuf_iterator<char>(plog)), std::istreambuf_iterator<char>());
  EXPECT_EQ(ptext.find("real-time"), std::string::npos) << "perception stays on the ordinary scheduler";
  EXPECT_EQ(j.value("targets_total", 0), 3);
  std::ifstream log(fs::path(out) / "logs" / "safety_monitor.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("] trajectory "), std::string::npos) << "no trajectory reached the monitor";
  EXPECT_EQ(text.find("not followed"), std::string::npos);
  EXPECT_EQ(text.find("refused"), std::string::npos);
  EXPECT_EQ(processes_mentioning(out), 0) << "participants left running";
  fs::remove_all(out);
}

// GIVEN the vehicle's drag identified 30 % low or high (the controller and the monitor told
// 0.7x or 1.3x the plant's) WHEN the fast preset flies scene 1 in lockstep THEN every target
// is reached without a collision or a keep-out entry (measured: 2.29 / 2.26 s, 0 vetoes).
TEST(BenchMission, GivenTheDragIdentifiedThirtyPercentOffThenSceneOneStillFliesClean) {
  for (const char* scale : {"0.7", "1.3"}) {
    Process bench({"vlrr", "bench", "mission", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--controllers",
                   "nmpc-fast", "--no-limit", "--drag-scale", scale, "--json"});
    ASSERT_TRUE(bench.wait(120.0));
    ASSERT_EQ(bench.exit_code(), 0) << bench.err();
    const auto row = nlohmann::json::parse(bench.out()).at("rows").at(0);
    EXPECT_NEAR(row.value("drag_scale", 0.0), std::stod(scale), 1e-12);
    EXPECT_TRUE(row.value("completed", false)) << scale;
    EXPECT_EQ(row.value("collisions", -1), 0) << scale;
    EXPECT_EQ(row.value("keep_out_entries", -1), 0) << scale;
  }
}

// GIVEN scene files WHEN `vlrr plan` plans them THEN the limit, the JSON keys, and clear
// errors for a mission that cannot be flown (exit 1) and for a bad scene file (exit 2).
TEST(PlanCommand, GivenScenesWhenPlannedThenLimitJsonAndClearErrors) {
  Process limit(
      {"vlrr", "plan", "--scene", testing::source_dir() + "/scenes/scene2.yaml", "--limit", "--certify", "--json"});
  ASSERT_TRUE(limit.wait(120.0));
  ASSERT_EQ(limit.exit_code(), 0) << limit.err();
  const auto j = nlohmann::json::parse(limit.out());
  EXPECT_NEAR(j.value("planned_s", 0.0), 1.91, 0.05 * 1.91);
  EXPECT_EQ(j.value("status", ""), "ok");
  EXPECT_EQ(j.at("order").size(), 4u);
  for (const char* k : {"point_mass_s", "point_mass_solve_ms", "full_solve_ms", "pass_t_s", "leg_s", "params"})
    EXPECT_TRUE(j.contains(k)) << k;
  // --certify: the monitor's rollout rule at every 10 ms of the plan. The limit flies with
  // no margin at full thrust, so the monitor refuses part of it, and says where and why.
  const auto& c = j.at("certification");
  EXPECT_EQ(c.value("samples", 0), static_cast<int>(std::floor(j.value("duration_s", 0.0) / 0.01 + 1e-9)) + 1);
  EXPECT_LT(c.value("certified", -1), c.value("samples", 0));
  EXPECT_NEAR(c.value("fraction", -1.0), c.value("certified", 0) / static_cast<double>(c.value("samples", 1)), 1e-12);
  EXPECT_GE(c.value("first_refusal_s", -1.0), 0.0);
  EXPECT_FALSE(c.value("first_refusal_reasons", std::string()).empty());
  EXPECT_FALSE(c.at("refused_s").empty());

  const std::string dir = out_dir("plan");
  fs::create_directories(dir);
  const std::string blocked = dir + "/blocked.yaml";
  {
    std::ofstream f(blocked);
    f << "name: blocked\ncommand: \"Fly over the X.\"\narena: {x: [-2.5, 2.5], y: [-2.5, 2.5], z: [0, 3]}\n"
         "camera: {height_m: 4.0, diagonal_fov_deg: 84.0}\n"
         "targets:\n  - {x: 1.0, y: 1.0}\nobstacles:\n  - {x: 1.05, y: 1.0}\n";
  }
  Process p1({"vlrr", "plan", "--scene", blocked});
  ASSERT_TRUE(p1.wait(60.0));
  EXPECT_EQ(p1.exit_code(), 1);
  EXPECT_NE(p1.out().find("target_in_keep_out: target 0"), std::string::npos) << p1.out();
  const std::string bad = dir + "/bad.yaml";
  {
    std::ofstream f(bad);
    f << "name: bad\ncommand: x\ncamera: {height_m: -4.0, diagonal_fov_deg: 84.0}\ntargets: []\n";
  }
  Process p2({"vlrr", "plan", "--scene", bad});
  ASSERT_TRUE(p2.wait(60.0));
  EXPECT_EQ(p2.exit_code(), 2);
  EXPECT_NE(p2.err().find("height_m"), std::string::npos) << p2.err();
  fs::remove_all(dir);
}

// GIVEN scene 1 WHEN the autopilot baseline flies it THEN it also succeeds (more slowly).
// (With --viz: vlrr-viz runs too, and /tf carries world -> base_link while it flies.)
// GIVEN scene 2 and two vehicles WHEN planned THEN every target goes to one vehicle, the
// table's and the planned makespans are printed with their gap, and a fleet that cannot be
// placed is a usage error naming why.
TEST(PlanCommand, GivenVehiclesThenWhoFliesWhereTheMakespansAndTheGap) {
  Process p({"vlrr", "plan", "--scene", testing::source_dir() + "/scenes/scene2.yaml", "--vehicles", "2", "--json"});
  ASSERT_TRUE(p.wait(120.0));
  EXPECT_EQ(p.exit_code(), 0) << p.err();
  const auto j = nlohmann::json::parse(p.out());
  ASSERT_EQ(j["vehicles"].size(), 2u);
  std::vector<int> all;
  for (const auto& v : j["vehicles"]) {
    for (int t : v["targets"]) all.push_back(t);
    EXPECT_EQ(v["status"], "ok") << v.dump();
    EXPECT_LE(v["planned_s"].get<double>(), j["planned_makespan_s"].get<double>() + 1e-9);
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(j["exact"].get<bool>());
  EXPECT_NEAR(j["gap"].get<double>(), j["planned_makespan_s"].get<double>() / j["table_makespan_s"].get<double>() - 1.0, 1e-9);
  EXPECT_LT(j["planned_makespan_s"].get<double>(), 1.922);  // one vehicle's physical limit on scene 2
  Process bad({"vlrr", "plan", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--vehicles", "12"});
  ASSERT_TRUE(bad.wait(30.0));
  EXPECT_EQ(bad.exit_code(), 2);
  EXPECT_NE(bad.err().find("vehicle 10 would start outside the arena"), std::string::npos) << bad.err();
}

TEST(MissionEndToEnd, GivenSceneOneWhenAutopilotFliesThenEveryTargetReachedSafely) {
  const std::string out = out_dir("autopilot");
  const dds::QosOptions q = testing::local_qos_options();
  std::atomic<int> body_tf{0};  // before the participant: its reader callback outlives nothing
  dds::Participant p("test_mission_tf", q);
  p.reader<tf2_msgs::msg::dds_::TFMessage_PubSubType>(topics::tf(), [&](const auto& m, const dds::SampleMeta&) {
    for (const auto& t : m.transforms())
      if (t.child_frame_id() == "base_link" && t.header().frame_id() == "world") ++body_tf;
  });
  int code = -1;
  auto args = mission_args(out, "autopilot");
  args.push_back("--viz");
  const auto j = run_and_parse(args, &code);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(j.value("controller", ""), "autopilot");
  expect_flown(j, out);
  EXPECT_GT(body_tf.load(), 100) << "vlrr-viz published too little TF";
  EXPECT_EQ(processes_mentioning(out), 0);
  fs::remove_all(out);
}

// GIVEN a sentence perception cannot map WHEN the mission runs THEN it fails with
// perception's reason, exit code 1, and every participant stopped.
TEST(MissionEndToEnd, GivenUnmappableSentenceThenFailsCleanlyWithReason) {
  const std::string out = out_dir("badcmd");
  auto args = mission_args(out, "nmpc");
  args.push_back("--command");
  args.push_back("make me a sandwich");
  int code = -1;
  const auto j = run_and_parse(args, &code);
  EXPECT_EQ(code, 1);
  EXPECT_FALSE(j.value("success", true));
  EXPECT_NE(j.value("error", "").find("perception"), std::string::npos) << j.dump(2);
  EXPECT_EQ(processes_mentioning(out), 0);
  fs::remove_all(out);
}

// GIVEN a mission in flight WHEN the operator presses Ctrl-C (SIGINT) THEN the launcher
// stops every participant and exits within seconds, leaving no process behind.
TEST(MissionEndToEnd, GivenFlightWhenInterruptedThenEverythingStops) {
  const std::string out = out_dir("sigint");
  Process p(mission_args(out, "nmpc"));
  // Interrupt once the participants are up (their logs exist and the plan may be in).
  ASSERT_TRUE(testing::eventually([&] { return processes_mentioning(out) >= 5; }, 30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  p.signal(SIGINT);
  ASSERT_TRUE(p.wait(15.0)) << "launcher did not stop after SIGINT";
  EXPECT_NE(p.exit_code(), 0);
  EXPECT_TRUE(testing::eventually([&] { return processes_mentioning(out) == 0; }, 5.0));
  fs::remove_all(out);
}

// GIVEN a mission in flight WHEN the operator presses Ctrl-C once THEN the launcher sends the
// operator's land, waits until the monitor reports the vehicle on the floor, and only then
// stops everything; a second Ctrl-C while it lands sends kill (issue 21).
TEST(MissionEndToEnd, GivenFlightWhenCtrlCThenItLandsBeforeStoppingAndASecondCtrlCKills) {
  for (const bool twice : {false, true}) {
    SCOPED_TRACE(twice ? "Ctrl-C twice" : "Ctrl-C once");
    const std::string out = out_dir(twice ? "ctrlc2" : "ctrlc1");
    Process p(mission_args(out, "nmpc"));
    ASSERT_TRUE(testing::eventually([&] { return p.err().find("flying with nmpc") != std::string::npos; }, 60.0))
        << p.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    p.signal(SIGINT);
    if (twice) {
      ASSERT_TRUE(testing::eventually([&] { return p.err().find("Ctrl-C: landing") != std::string::npos; }, 10.0))
          << p.err();
      p.signal(SIGINT);
    }
    ASSERT_TRUE(p.wait(40.0)) << "launcher did not stop after SIGINT";
    EXPECT_NE(p.exit_code(), 0);
    const std::string err = p.err();
    EXPECT_NE(err.find("Ctrl-C: landing"), std::string::npos) << err;
    EXPECT_NE(err.find(twice ? "motors killed" : "landed after"), std::string::npos) << err;
    std::ifstream mon(out + "/logs/safety_monitor.log");
    const std::string log((std::istreambuf_iterator<char>(mon)), std::istreambuf_iterator<char>());
    EXPECT_NE(log.find("land: descending"), std::string::npos) << log;
    if (twice) {
      EXPECT_NE(log.find("kill: motors cut"), std::string::npos) << log;
    }
    EXPECT_TRUE(testing::eventually([&] { return processes_mentioning(out) == 0; }, 5.0));
    fs::remove_all(out);
  }
}

// The pid of the participant whose config is <out>/config/<name>.yaml, or -1.
pid_t participant_pid(const std::string& out, const std::string& name) {
  DIR* d = opendir("/proc");
  if (!d) return -1;
  pid_t found = -1;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    std::ifstream f(std::string("/proc/") + e->d_name + "/cmdline");
    std::string cmd((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (cmd.find(out + "/config/" + name + ".yaml") != std::string::npos) found = std::atoi(e->d_name);
  }
  closedir(d);
  return found;
}

// GIVEN a mission in flight WHEN a participant crashes (SIGKILL) THEN the launcher fails
// naming it and stops every other participant: no process left behind.
TEST(MissionEndToEnd, GivenParticipantCrashThenLauncherFailsNamingItAndLeavesNothing) {
  const std::string out = out_dir("crash");
  Process p(mission_args(out, "autopilot"));
  ASSERT_TRUE(testing::eventually([&] { return fs::exists(fs::path(out) / "photo.png") && participant_pid(out, "perception") > 0; }, 30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  const pid_t victim = participant_pid(out, "perception");
  ASSERT_GT(victim, 0);
  kill(victim, SIGKILL);
  ASSERT_TRUE(p.wait(20.0)) << "launcher did not notice the crash";
  EXPECT_EQ(p.exit_code(), 1);
  const std::string o = p.out();
  EXPECT_NE(o.find("perception exited"), std::string::npos) << o;
  EXPECT_TRUE(testing::eventually([&] { return processes_mentioning(out) == 0; }, 5.0));
  fs::remove_all(out);
}

// GIVEN a scene file that does not exist THEN a clear error and exit code 2, nothing started.
// GIVEN scene 1 WHEN it is flown through vlrr-px4-bridge to a PX4-protocol vehicle in the
// loop (the simulator speaking PX4 v1.15's uXRCE-DDS side, with PX4's rotor numbering and a
// non-linear thrust curve) THEN every target is reached without a collision, and PX4's side
// saw the protocol kept: a heartbeat well above 2 Hz streamed over a second before offboard,
// armed in offboard, ActuatorMotors only while armed in offboard with every control in
// [0, 1] and the unused NaN, the mocap odometry in NED matching the truth; PX4's odometry
// republished in our frames matches it too.
TEST(MissionPx4, GivenSceneOneThroughThePx4BridgeThenEveryTargetAndThePx4ProtocolHolds) {
  const std::string out = out_dir("px4");
  std::vector<std::string> args = mission_args(out, "nmpc");
  args.push_back("--px4");
  int code = -1;
  const auto j = run_and_parse(args, &code);
  EXPECT_EQ(code, 0);
  expect_flown(j, out);
  ASSERT_TRUE(j.contains("px4")) << j.dump(2);
  const auto& px4 = j["px4"];
  ASSERT_TRUE(px4.contains("vehicle")) << px4.dump(2);
  const auto& v = px4["vehicle"];
  EXPECT_TRUE(v.value("protocol_ok", false)) << v.dump(2);
  EXPECT_EQ(v.value("motors_while_disarmed", 1), 0);
  EXPECT_EQ(v.value("motors_outside_offboard", 1), 0);
  EXPECT_EQ(v.value("controls_out_of_range", 1), 0);
  EXPECT_EQ(v.value("unused_not_nan", 1), 0);
  EXPECT_LT(v.value("heartbeat_max_gap_s", 9.0), 0.5);  // PX4's proof of life: >= 2 Hz
  EXPECT_GT(v.value("heartbeat_rate_hz", 0.0), 10.0);
  EXPECT_GE(v.value("signal_before_offboard_s", 0.0), 1.0);
  EXPECT_TRUE(v.value("armed_in_offboard", false));
  EXPECT_LT(v.value("offboard_at_s", 99.0), v.value("armed_at_s", -1.0));
  EXPECT_GT(v.value("motor_messages", 0), 300);
  EXPECT_EQ(v.value("commands_rejected", 1), 0);
  EXPECT_TRUE(v["failsafes"].empty()) << v.dump(2);
  EXPECT_GT(v.value("vision_messages", 0), 300);
  EXPECT_LT(v.value("vision_max_error_m", 9.0), 0.05);  // mocap noise and latency, not a frame
  EXPECT_LT(v.value("vision_max_attitude_error_deg", 99.0), 5.0);
  EXPECT_GT(px4.value("odom_samples", 0), 300);
  EXPECT_LT(px4.value("odom_max_error_m", 9.0), 0.05);
  std::ifstream log(fs::path(out) / "logs" / "px4_bridge.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("ARMING -> ARMED: PX4 armed in offboard"), std::string::npos) << text.substr(0, 3000);
  fs::remove_all(out);
}

// GIVEN a bridge configured with two rotors swapped (front-left and rear-left: a plausible
// wiring mistake, consistent in itself, so the bridge's own check passes) WHEN scene 1 is
// flown THEN the vehicle does not fly it: the test above would catch a wrong rotor order.
TEST(MissionPx4, GivenTheBridgeBelievingAWrongRotorOrderThenNoTargetIsReached) {
  const std::string out = out_dir("px4_wrong");
  const std::string extra = out + "_config";
  fs::create_directories(extra);
  std::ofstream(fs::path(extra) / "px4_bridge.yaml")
      << "bridge:\n  actuators:\n    px4_index: [0, 1, 2, 3]\n"
         "    px4_position: [front_right, front_left, rear_left, rear_right]\n"
         "    px4_ccw: [false, true, false, true]\n";
  std::vector<std::string> args = mission_args(out, "nmpc");
  args[args.size() - 1] = "6";  // --timeout: it falls within a second
  args.insert(args.end(), {"--px4", "--config-dir", extra});
  int code = -1;
  const auto j = run_and_parse(args, &code);
  EXPECT_NE(code, 0);
  ASSERT_FALSE(j.is_null());
  EXPECT_FALSE(j.value("success", true));
  EXPECT_EQ(j.value("targets_reached", -1), 0) << j.dump(2);
  EXPECT_EQ(processes_mentioning(out), 0);
  fs::remove_all(out);
  fs::remove_all(extra);
}

// GIVEN the bridge's default rotors (PX4's quad-X: front-right counter-clockwise) and the
// default model (front-right clockwise) WHEN it starts THEN it refuses (exit 2), naming the
// fix, before it sends PX4 anything.
TEST(MissionPx4, GivenRotorsThatSpinAgainstTheModelThenTheBridgeRefusesToStartNamingTheFix) {
  Process p({"vlrr-px4-bridge", "--domain", std::to_string(testing::test_domain())});
  ASSERT_TRUE(p.wait(30.0));
  EXPECT_EQ(p.exit_code(), 2);
  Process secured({"vlrr", "mission", "run", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--px4",
                   "--keystore", "/nonexistent"});
  ASSERT_TRUE(secured.wait(30.0));
  EXPECT_EQ(secured.exit_code(), 2);
  EXPECT_NE(secured.err().find("--px4 with --keystore: not yet"), std::string::npos) << secured.err();
  EXPECT_NE(p.err().find("bridge.actuators"), std::string::npos) << p.err();
  EXPECT_NE((p.err() + p.out()).find("set the vehicle's k_t_m to -0.008"), std::string::npos) << p.err() << p.out();
}

// GIVEN a vlrr-px4-bridge child between this process's monitor and PX4 sides WHEN 200
// approved commands go through THEN each arrives as its ActuatorMotors (the bench's timing is
// its own business: no speed asserted here), PX4's side sees the protocol kept, and the kill
// reaches it as NaN motors.
TEST(MissionPx4, GivenTheBridgeBenchThenEveryApprovedCommandArrivesAndTheKillToo) {
  Process p({"vlrr", "bench", "px4", "--commands", "200", "--json", "--domain", std::to_string(testing::test_domain())});
  ASSERT_TRUE(p.wait(60.0));
  EXPECT_EQ(p.exit_code(), 0) << p.err();
  const auto j = nlohmann::json::parse(p.out());
  EXPECT_GE(j["received"].get<int>(), 198) << j.dump();  // best effort on loopback: at most 1 % lost
  EXPECT_TRUE(j["protocol_ok"].get<bool>());
  EXPECT_GE(j["kill_to_nan_ms"].get<double>(), 0.0);
}

TEST(MissionEndToEnd, GivenMissingSceneThenUsageError) {
  Process p({"vlrr", "mission", "run", "--scene", "/nonexistent/scene.yaml"});
  ASSERT_TRUE(p.wait(20.0));
  EXPECT_EQ(p.exit_code(), 2);
  EXPECT_NE(p.err().find("/nonexistent/scene.yaml"), std::string::npos) << p.err();
}

}  // namespace
}  // namespace vlrr
