#include "participants/cli/launch.hpp"

#include "participants/lib/px4/motors.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "models/params.hpp"
#include "models/plant.hpp"
#include "models/quadrotor.hpp"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/perception/camera.hpp"
#include "participants/lib/perception/render.hpp"
#include "vlrr_msgs/msg/MissionPlanPubSubTypes.h"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/NmpcStatusPubSubTypes.h"
#include "vlrr_msgs/msg/SafetyStatusPubSubTypes.h"

namespace vlrr::launch {

namespace fs = std::filesystem;

namespace {
// Whether a UDP socket can bind 127.0.0.1:port now (0: any; the port bound is returned).
int try_bind_udp(int port) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) throw std::runtime_error("cannot open a UDP socket to pick the mocap port");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  socklen_t len = sizeof a;
  int got = -1;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    got = ntohs(a.sin_port);
  close(s);
  return got;
}
}  // namespace

// A port below the kernel's ephemeral range and clear of the RTPS port blocks: an
// ephemeral one, handed back by the kernel and closed again, can be handed to another
// socket (a DDS participant's sender, another test) before the ingest binds it ("Address
// already in use", seen once under ctest -j2); below the range only an explicit bind can
// take it.
int free_udp_port() {
  int eph_lo = 32768;
  if (std::ifstream f("/proc/sys/net/ipv4/ip_local_port_range"); f) f >> eph_lo;
  const int lo = 20000, hi = eph_lo - 1;  // above the well-known and registered ports lab tools use
  if (hi - lo >= 1000) {
    std::mt19937 rng(std::random_device{}() ^ static_cast<unsigned>(getpid()));
    std::uniform_int_distribution<int> pick(lo, hi);
    for (int i = 0; i < 200; ++i) {
      const int p = pick(rng);
      // Not where DDS binds: RTPS ports are 7400 + 250·domain + 0..(11 + 2·participant id).
      if ((p - 7400) % 250 < 150) continue;
      if (try_bind_udp(p) == p) return p;
    }
  }
  const int p = try_bind_udp(0);
  if (p <= 0) throw std::runtime_error("cannot bind a UDP socket on 127.0.0.1 to pick the mocap port");
  return p;
}

YAML::Node merge_yaml(YAML::Node a, const YAML::Node& b) {
  if (!b.IsDefined() || b.IsNull()) return a;
  if (!a.IsMap() || !b.IsMap()) return YAML::Clone(b);
  for (const auto& kv : b) {
    const std::string k = kv.first.Scalar();
    a[k] = merge_yaml(a[k].IsDefined() ? YAML::Node(a[k]) : YAML::Node(), kv.second);
  }
  return a;
}

std::string write_yaml(const std::string& path, const YAML::Node& node) {
  YAML::Emitter e;
  e << node;
  std::ofstream f(path);
  f << e.c_str() << "\n";
  if (!f) throw std::runtime_error("cannot write " + path);
  return path;
}

std::string tail_of(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  std::string l;
  while (std::getline(in, l)) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "    " + all[i] + "\n";
  return out;
}

std::string fixed(double v, int decimals) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << v;
  return o.str();
}

const char* safety_state_name(int s) {
  static const char* names[] = {"WAITING", "PASS", "BRAKE", "LAND", "LANDED"};
  return s >= 0 && s < 5 ? names[s] : "?";
}

namespace {

YAML::Node seq3(double a, double b, double c) {
  YAML::Node n(YAML::NodeType::Sequence);
  n.push_back(a);
  n.push_back(b);
  n.push_back(c);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

vlrr_msgs::msg::dds_::CameraModel_ camera_model(const perception::CameraParams& c) {
  vlrr_msgs::msg::dds_::CameraModel_ m;
  m.height_m(c.height_m);
  m.diagonal_fov_deg(c.diagonal_fov_deg);
  m.width_px(static_cast<uint32_t>(c.width_px));
  m.height_px(static_cast<uint32_t>(c.height_px));
  m.position_x_m(c.position[0]);
  m.position_y_m(c.position[1]);
  m.yaw_deg(c.yaw_deg);
  m.tilt_deg(c.tilt_deg);
  m.fx_px(c.fx.value_or(0.0));
  m.fy_px(c.fy.value_or(0.0));
  m.cx_px(c.cx.value_or(0.0));
  m.cy_px(c.cy.value_or(0.0));
  std::array<double, 5> d{0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < c.distortion.size() && i < 5; ++i) d[i] = c.distortion[i];
  m.distortion(d);
  return m;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> participant_order(const std::string& controller) {
  return {{"simulator", "vlrr-simulator"},
          {"mocap_ingest", "vlrr-mocap-ingest"},
          {"safety_monitor", "vlrr-safety-monitor"},
          {controller, "vlrr-" + controller},
          {"perception", "vlrr-perception"}};
}

int realtime_priority(const std::string& participant) {
  if (participant == "safety_monitor") return 30;
  if (participant == "mocap_ingest") return 29;
  if (participant == "simulator") return 28;
  if (participant == "px4_bridge") return 27;
  if (participant == "nmpc" || participant == "autopilot") return 20;
  return 0;
}

YAML::Node perception_config() {
  YAML::Node n;
  n["vehicle_radius_m"] = models::VehicleParams{}.radius_m;
  return n;
}

std::map<std::string, YAML::Node> participant_configs(const Scene& scene, const std::string& scene_path,
                                                      const std::string& controller, const std::string& preset,
                                                      std::uint64_t seed, const MocapLink& mocap) {
  // The scene's arena, one key (models::ArenaParams) for the controller's plan and the
  // monitor's geofence.
  YAML::Node arena;
  arena["min_m"] = seq3(scene.arena.x[0], scene.arena.y[0], scene.arena.z[0]);
  arena["max_m"] = seq3(scene.arena.x[1], scene.arena.y[1], scene.arena.z[1]);
  std::map<std::string, YAML::Node> cfg;
  cfg["simulator"]["scene"] = fs::absolute(scene_path).string();
  cfg["simulator"]["seed"] = seed;
  cfg["simulator"]["mocap"]["address"] = mocap.sim_address;
  cfg["simulator"]["mocap"]["port"] = mocap.port;
  cfg["mocap_ingest"]["bind_address"] = mocap.ingest_bind;
  cfg["mocap_ingest"]["port"] = mocap.port;
  cfg["perception"] = perception_config();
  cfg[controller]["node"]["arena"] = arena;
  if (controller == "nmpc") cfg["nmpc"]["nmpc"]["preset"] = preset;
  cfg["safety_monitor"]["safety"]["arena"] = YAML::Clone(arena);
  // The simulated vehicle as a lab would have identified it: the plant's drag, for the
  // controller (whose preset says whether it models it) and the monitor's rollout.
  const std::array<double, 3> d = models::identified_on(models::VehicleParams{}, models::PlantParams{}).drag_coeff_N_per_mps;
  for (const std::string& who : {controller, std::string("safety_monitor")})
    cfg[who]["vehicle"]["drag_coeff_N_per_mps"] = seq3(d[0], d[1], d[2]);
  return cfg;
}

void ChildSet::start(const std::string& name, std::vector<std::string> argv, YAML::Node config,
                     const std::string& config_dir, const std::string& log_dir, const std::string& extra_config_dir) {
  if (!extra_config_dir.empty()) {
    const fs::path extra = fs::path(extra_config_dir) / (name + ".yaml");
    if (fs::exists(extra)) config = merge_yaml(config, load_yaml_file(extra.string()));
  }
  const std::string cpath = write_yaml((fs::path(config_dir) / (name + ".yaml")).string(), config);
  argv.push_back("--config");
  argv.push_back(cpath);
  start_plain(name, argv, log_dir);
}

void ChildSet::start_plain(const std::string& name, const std::vector<std::string>& argv, const std::string& log_dir) {
  Child c;
  c.name = name;
  c.log = (fs::path(log_dir) / (name + ".log")).string();
  c.proc = std::make_unique<ChildProcess>(argv, c.log, c.log);
  children_.push_back(std::move(c));
}

std::string ChildSet::dead() {
  for (auto& c : children_)
    if (!c.proc->running())
      return "participant " + c.name + " exited (code " + std::to_string(c.proc->exit_code()) + "); last lines of " +
             c.log + ":\n" + tail_of(c.log, 8);
  return "";
}

int ChildSet::stop(double grace_s) {
  std::vector<ChildProcess*> procs;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) procs.push_back(it->proc.get());
  return stop_children(procs, grace_s);
}

std::vector<std::string> ChildSet::names() const {
  std::vector<std::string> n;
  for (const auto& c : children_) n.push_back(c.name);
  return n;
}

void attach_px4(dds::Participant& part, Bus& bus) {
  part.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(
      topics::sim_truth(), [&bus](const nav_msgs::msg::dds_::Odometry_& m, const dds::SampleMeta&) {
        const models::State x = convert::from_odometry(m);
        std::lock_guard<std::mutex> l(bus.m);
        if (bus.have_plan) bus.truth_stamped.emplace_back(convert::from_time(m.header().stamp()), x.segment<3>(models::kP));
      });
  part.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(
      topics::px4_odom(), [&bus](const nav_msgs::msg::dds_::Odometry_& m, const dds::SampleMeta&) {
        const models::State x = convert::from_odometry(m);
        std::lock_guard<std::mutex> l(bus.m);
        if (bus.have_plan) bus.px4_odom.emplace_back(convert::from_time(m.header().stamp()), x.segment<3>(models::kP));
      });
}

void add_px4(std::map<std::string, YAML::Node>& cfg, const std::string& report_file) {
  const px4::ActuatorParams airframe = px4::model_airframe(models::VehicleParams{});
  YAML::Node actuators;
  actuators["px4_index"] = std::vector<int>(airframe.px4_index.begin(), airframe.px4_index.end());
  actuators["px4_position"] = std::vector<std::string>(airframe.px4_position.begin(), airframe.px4_position.end());
  actuators["px4_ccw"] = std::vector<bool>(airframe.px4_ccw.begin(), airframe.px4_ccw.end());
  actuators["thrust_model_factor"] = 0.3;
  cfg["simulator"]["px4"]["enabled"] = true;
  cfg["simulator"]["px4"]["report_file"] = report_file;
  cfg["simulator"]["px4"]["vehicle"]["actuators"] = actuators;
  cfg["px4_bridge"]["bridge"]["actuators"] = YAML::Clone(actuators);
}

void attach(dds::Participant& part, Bus& bus, const std::string& request_id) {
  // The followed request: the one given, else the first plan's.
  auto followed = [&bus, request_id]() { return request_id.empty() ? bus.plan.request_id() : request_id; };
  part.reader<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(
      topics::mission_plan(), [&bus, request_id](const vlrr_msgs::msg::dds_::MissionPlan_& m, const dds::SampleMeta&) {
        if (!request_id.empty() && m.request_id() != request_id) return;
        std::lock_guard<std::mutex> l(bus.m);
        if (bus.have_plan) return;
        bus.plan = m;
        bus.have_plan = true;
        bus.plan_at = monotonic_s();
      });
  part.reader<vlrr_msgs::msg::dds_::NmpcStatus_PubSubType>(
      topics::nmpc_status(), [&bus, followed](const vlrr_msgs::msg::dds_::NmpcStatus_& m, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(bus.m);
        bus.status = m;
        bus.have_status = true;
        if (bus.have_plan && m.plan_request_id() == followed()) {
          bus.solve_ms.push_back(m.solve_time_ms());
          if (m.mission_complete() && bus.complete_at < 0) bus.complete_at = monotonic_s();
        }
      });
  part.reader<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(
      topics::safety_status(), [&bus](const vlrr_msgs::msg::dds_::SafetyStatus_& m, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(bus.m);
        bus.safety = m;
        bus.have_safety = true;
      });
  part.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(
      topics::sim_truth(), [&bus](const nav_msgs::msg::dds_::Odometry_& m, const dds::SampleMeta&) {
        const models::State x = convert::from_odometry(m);
        const double now = monotonic_s();
        std::lock_guard<std::mutex> l(bus.m);
        bus.p = x.segment<3>(models::kP);
        bus.v = x.segment<3>(models::kV);
        bus.have_truth = true;
        if (bus.have_plan || bus.record_before_plan) bus.truth.push_back({now, mission::Sample{0.0, bus.p, bus.v}});
      });
  part.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
      topics::control_approved(), [&bus](const vlrr_msgs::msg::dds_::MotorCommand_& m, const dds::SampleMeta&) {
        mission::CommandSample c;
        for (int i = 0; i < 4; ++i) c.force_N[i] = m.force_newton()[static_cast<std::size_t>(i)];
        c.fallback = m.source().rfind("fallback", 0) == 0;
        const double now = monotonic_s();
        std::lock_guard<std::mutex> l(bus.m);
        if (bus.have_plan) bus.commands.push_back({now, c});
      });
}

std::string progress_line(const Bus& bus, double t_s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%5.1f s] targets %d/%d, at (%.2f, %.2f, %.2f) m, %.2f m/s, safety %s, vetoes %llu; %s",
                t_s, static_cast<int>(bus.status.targets_reached()), static_cast<int>(bus.status.targets_total()),
                bus.p.x(), bus.p.y(), bus.p.z(), bus.v.norm(),
                bus.have_safety ? safety_state_name(bus.safety.state()) : "?",
                static_cast<unsigned long long>(bus.have_safety ? bus.safety.vetoed() : 0),
                bus.status.status_text().substr(0, 60).c_str());
  return buf;
}

cv::Mat mission_photo(const Scene& scene, const std::string& image_path, std::uint64_t seed) {
  if (image_path.empty()) return perception::render_scene(scene, perception::RenderOptions{}, seed);
  cv::Mat photo = cv::imread(image_path, cv::IMREAD_COLOR);
  if (photo.empty()) throw ConfigError("--image " + image_path + ": not a readable image (PNG, JPEG, ...)");
  return photo;
}

std::vector<std::uint8_t> png_of(const cv::Mat& photo) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", photo, png)) throw std::runtime_error("cannot encode the photo as PNG");
  return png;
}

vlrr_msgs::msg::dds_::MissionRequest_ make_request(const std::string& request_id, const Scene& scene,
                                                   const std::string& command, const std::vector<std::uint8_t>& png) {
  vlrr_msgs::msg::dds_::MissionRequest_ req;
  req.request_id(request_id);
  req.stamp(convert::to_time(SystemClock().now_ns()));
  req.command(command);
  req.image().header().stamp(req.stamp());
  req.image().header().frame_id("camera");
  req.image().format("png");
  req.image().data(png);
  req.camera(camera_model(perception::camera_from_scene(scene.camera)));
  req.flight_altitude_m(scene.flight_altitude_m);
  return req;
}

}  // namespace vlrr::launch
