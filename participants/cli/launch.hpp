// The pieces every launcher shares: `vlrr mission run` (everything on this host),
// `vlrr deploy run` (one host's share of a lab deployment) and `vlrr mission submit`
// (the operator on the ground host).
//
//   participant_configs  the YAML config of every participant for one scene
//   ChildSet             the participants as child processes: start, "has one died?", stop
//   Bus + attach         what an observer hears: plan, NMPC status, safety status, ground
//                        truth, approved commands (one mutex)
//   make_request         the MissionRequest: the photo (PNG bytes travel in the request, so
//                        perception may run on any host), the sentence, the camera model
//
// Invariant of ChildSet: stop() signals in reverse start order (perception first,
// simulator last) and reaps everything; the destructor of each ChildProcess kills what is
// still running, so no participant outlives its launcher.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "participants/cli/mission.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/scene/scene.hpp"
#include "vlrr_msgs/msg/MissionPlan.h"
#include "vlrr_msgs/msg/MissionRequest.h"
#include "vlrr_msgs/msg/NmpcStatus.h"
#include "vlrr_msgs/msg/SafetyStatus.h"

namespace vlrr::dds {
class Participant;
}

namespace vlrr::launch {

// A UDP port on 127.0.0.1 free right now (the kernel picks it), for the mocap stream.
int free_udp_port();
// b merged into a (maps recursively; anything else replaced).
YAML::Node merge_yaml(YAML::Node a, const YAML::Node& b);
std::string write_yaml(const std::string& path, const YAML::Node& node);
// The last `lines` lines of a text file, indented by four spaces.
std::string tail_of(const std::string& path, std::size_t lines);
std::string fixed(double v, int decimals);
const char* safety_state_name(int state);

// Where the simulator sends its Vicon datagrams and where the ingest listens.
struct MocapLink {
  std::string sim_address = "127.0.0.1";   // the ingest's host
  std::string ingest_bind = "127.0.0.1";   // 0.0.0.0 when the simulator is on another host
  int port = 51001;
};

// The participants a scene flight needs, in start order, with their executables.
std::vector<std::pair<std::string, std::string>> participant_order(const std::string& controller);
// SCHED_FIFO priority of a participant under --realtime (0: the ordinary scheduler): the
// safety monitor highest (the gate), then the odometry, the simulated world and the PX4
// link, then the controller; perception, viz and the bridges stay ordinary.
int realtime_priority(const std::string& participant);
// Perception's config (it needs no scene: the photo and camera come in the request).
YAML::Node perception_config();
// The config of each of them (keyed by participant name) for `scene`, read from scene_path.
std::map<std::string, YAML::Node> participant_configs(const Scene& scene, const std::string& scene_path,
                                                      const std::string& controller, const std::string& preset,
                                                      std::uint64_t seed, const MocapLink& mocap);

class ChildSet {
 public:
  // Writes `config` (merged with extra_config_dir/<name>.yaml when that exists) to
  // config_dir/<name>.yaml and starts argv + {--config, that file}, output to log_dir/<name>.log.
  void start(const std::string& name, std::vector<std::string> argv, YAML::Node config,
             const std::string& config_dir, const std::string& log_dir, const std::string& extra_config_dir = {});
  // Starts argv as is (no config), output to log_dir/<name>.log.
  void start_plain(const std::string& name, const std::vector<std::string>& argv, const std::string& log_dir);
  // "" while every child runs; else which one exited, its code and the last lines of its log.
  std::string dead();
  // SIGTERM in reverse start order, wait up to grace_s, SIGKILL the rest; returns how many were killed.
  int stop(double grace_s);
  std::size_t size() const { return children_.size(); }
  std::vector<std::string> names() const;

 private:
  struct Child {
    std::string name, log;
    std::unique_ptr<ChildProcess> proc;
  };
  std::vector<Child> children_;
};

// What an observer's participant hears, under one mutex.
struct Bus {
  std::mutex m;
  bool have_plan = false;
  vlrr_msgs::msg::dds_::MissionPlan_ plan;
  double plan_at = 0;  // monotonic
  bool have_status = false;
  vlrr_msgs::msg::dds_::NmpcStatus_ status;
  double complete_at = -1;  // monotonic, first mission_complete of the followed request
  std::vector<double> solve_ms;
  bool have_safety = false;
  vlrr_msgs::msg::dds_::SafetyStatus_ safety;
  bool have_truth = false;
  Eigen::Vector3d p{0, 0, 0}, v{0, 0, 0};
  std::vector<std::pair<double, mission::Sample>> truth;  // monotonic, sample
  std::vector<std::pair<double, mission::CommandSample>> commands;
  bool record_before_plan = false;  // also keep truth samples while no plan has arrived
  // With attach_px4: truth and PX4's republished odometry by their stamps [ns], position.
  std::vector<std::pair<std::int64_t, Eigen::Vector3d>> truth_stamped, px4_odom;
};

// Subscribes `part` to plan, NMPC status, safety status, truth and approved commands.
// request_id: the request whose plan to follow; empty: the first plan of any request.
void attach(dds::Participant& part, Bus& bus, const std::string& request_id);
// Also keeps truth and /vlrr/px4/odom by their stamps (vlrr mission run --px4).
void attach_px4(dds::Participant& part, Bus& bus);
// The simulator's PX4 side and the bridge configured for a flight through PX4's protocol:
// the simulated airframe has the model's motors and spins in PX4's quad-X numbering and a
// non-linear thrust curve (so a wrong order, frame or mapping would crash it).
void add_px4(std::map<std::string, YAML::Node>& cfg, const std::string& report_file);
// One progress line of the flight ("[  3.0 s] targets 2/4, at (...) m, ..."); caller holds bus.m.
std::string progress_line(const Bus& bus, double t_s);

// The scene rendered (image_path empty) or the photo loaded; ConfigError if unreadable.
cv::Mat mission_photo(const Scene& scene, const std::string& image_path, std::uint64_t seed);
std::vector<std::uint8_t> png_of(const cv::Mat& photo);
vlrr_msgs::msg::dds_::MissionRequest_ make_request(const std::string& request_id, const Scene& scene,
                                                   const std::string& command, const std::vector<std::uint8_t>& png);

}  // namespace vlrr::launch
