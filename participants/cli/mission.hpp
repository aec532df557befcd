// `vlrr mission run`: the main job. Renders (or loads) the scene's photo, starts every
// participant as its own process over DDS on this machine (perception, mocap ingest,
// NMPC or autopilot, safety monitor, simulator), submits the MissionRequest, follows the
// flight until every target is reached or the timeout, stops every process cleanly and
// measures the result independently of the controller's own claims where it can:
//   perception_s  request published -> plan received (operator's clock)
//   flight_s      plan received -> the controller reports the last target reached
//   total_s       request published -> last target reached
//   targets_*     the controller's sequencer (NmpcStatus), acceptance radius as configured
//   min_clearance_m, collisions  from the simulator's ground truth against the scene's
//                 true obstacles (not the detected ones): horizontal gap minus obstacle and
//                 vehicle radius below the obstacle top; a collision is an entry below 0
//   vetoes        the safety monitor's counter
//   max_target_miss_m  closest approach of the true trajectory to each true target (worst)
// Failure modes (a participant that exits, a plan with an error, a timeout, Ctrl-C) end the
// run with every process stopped and the reason in `error`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "participants/lib/scene/scene.hpp"
#include "participants/lib/base/shutdown.hpp"

namespace vlrr::mission {

struct MissionOptions {
  std::string scene_path;          // required
  std::string image_path;          // photo to use; empty: render the scene
  std::string command;             // operator's sentence; empty: the scene's
  std::string controller = "nmpc";  // nmpc | autopilot
  // NMPC preset (fast | paper | default). `fast` (the planner's time-optimal trajectory,
  // tracked and certified) by default since stop 30: over DDS 36 of 36 flights of scenes 1
  // and 2 with 0 vetoes; `paper` is the seed's formulation, to compare against (README).
  std::string preset = "fast";
  std::string out_dir = "mission_out";
  std::string qos_file;            // participant profile; empty: qos/local.xml of the source tree
  int domain = -1;                 // -1: $ROS_DOMAIN_ID or 0
  std::string keystore;            // DDS-Security keystore: each participant uses its /vlrr/<name> enclave
  double timeout_s = 60.0;         // [s] flight timeout after the plan
  double startup_timeout_s = 20.0; // [s] for every participant to come up
  double plan_timeout_s = 20.0;    // [s] for perception's plan
  std::uint64_t seed = 1;          // render and simulator noise
  bool progress = true;            // progress lines on stderr
  bool plots = true;
  bool viz = false;                // also start vlrr-viz (TF, trail, photo for rviz2)
  int foxglove_port = -1;          // >= 0: also start vlrr-foxglove-bridge on this port (localhost)
  double deadman_s = 0.0;          // [s] > 0: the monitor's dead-man on this heartbeat timeout
  std::string bin_dir;             // participants' executables; empty: this executable's dir
  std::string extra_config_dir;    // optional: <participant>.yaml here is merged into its config
  bool px4 = false;                // fly through vlrr-px4-bridge, the simulator speaking PX4's side
  bool realtime = false;           // the control participants on SCHED_FIFO (launch::realtime_priority)
};

struct Sample {  // one ground-truth sample of the flight
  double t_s = 0.0;  // [s] since the plan arrived
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
};
struct CommandSample {  // one approved command
  double t_s = 0.0;
  double force_N[4] = {0, 0, 0, 0};
  bool fallback = false;
};
struct PlanPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double u_px = 0, v_px = 0, radius_m = 0;
  std::string label;
};

struct MissionResult {
  std::string scene, controller, preset;
  bool success = false;
  std::string error;  // why not
  double perception_s = 0, flight_s = 0, total_s = 0;
  int targets_reached = 0, targets_total = 0;
  double min_clearance_m = 0;
  int collisions = 0;
  std::uint64_t vetoes = 0, fallback_commands = 0;
  double max_target_miss_m = 0;
  double solve_ms_median = 0, solve_ms_max = 0;
  // The approved commands as this launcher heard them during the flight: their rate and the
  // longest gap between two (a vehicle is never left without a command).
  double approved_rate_hz = 0, approved_max_gap_s = 0;
  int domain = 0;
  std::string out_dir;
  std::vector<Sample> trajectory;
  std::vector<CommandSample> commands;
  std::vector<PlanPoint> plan_targets, plan_obstacles;
  std::vector<std::string> files;  // written to out_dir
  // --px4: the PX4 side's protocol report, and PX4's republished odometry against the truth.
  nlohmann::json px4;
};

// Runs the mission; never throws for a failed flight (success false, error set); throws
// ConfigError for a bad scene or options, std::runtime_error when it cannot start.
MissionResult run_mission(const MissionOptions& options, Shutdown& shutdown);

nlohmann::json to_json(const MissionResult& r);
std::string result_table(const MissionResult& r);


// The plots of --out: top-down trajectory and the time plot (PNG). Returns the files.
std::vector<std::string> write_plots(const Scene& scene, const MissionResult& r, double vehicle_radius_m,
                                     double keep_out_margin_m, double acceptance_radius_m, const std::string& dir);

}  // namespace vlrr::mission
