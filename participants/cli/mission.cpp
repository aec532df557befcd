#include "participants/cli/mission.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "models/params.hpp"
#include "models/world/world.hpp"
#include "participants/cli/launch.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/perception/camera.hpp"
#include "participants/lib/perception/render.hpp"
#include "participants/lib/safety/params.hpp"
#include "vlrr_msgs/msg/MissionRequestPubSubTypes.h"
#include "vlrr_msgs/msg/OperatorCommandPubSubTypes.h"

#ifndef VLRR_SOURCE_DIR
#define VLRR_SOURCE_DIR "."
#endif

namespace vlrr::mission {

namespace fs = std::filesystem;

namespace {

const double kKeepOutMargin = safety::SafetyParams{}.keep_out_margin_m;  // [m] drawn in the plots

using launch::fixed;

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

namespace {

void check_options(const MissionOptions& opt) {
  if (opt.controller != "nmpc" && opt.controller != "autopilot")
    throw ConfigError("--controller: expected nmpc or autopilot, got '" + opt.controller + "'");
  if (opt.preset != "paper" && opt.preset != "default" && opt.preset != "fast")
    throw ConfigError("--preset: expected paper, default or fast, got '" + opt.preset + "'");
  if (opt.px4 && !opt.keystore.empty())
    throw ConfigError("--px4 with --keystore: not yet (PX4's uXRCE-DDS agent joins unsecured, and the keystore's "
                      "permissions do not cover PX4's /fmu topics)");
}

// The output folders and the photo (rendered or loaded) in them; the photo's PNG bytes.
std::vector<uint8_t> write_photo(const MissionOptions& opt, const Scene& scene, cv::Mat& photo, MissionResult& r) {
  std::error_code ec;
  fs::create_directories(fs::path(opt.out_dir) / "config", ec);
  fs::create_directories(fs::path(opt.out_dir) / "logs", ec);
  if (ec) throw std::runtime_error("cannot create " + opt.out_dir + ": " + ec.message());
  photo = launch::mission_photo(scene, opt.image_path, opt.seed);
  const std::string photo_path = (fs::path(opt.out_dir) / "photo.png").string();
  std::vector<uint8_t> png = launch::png_of(photo);
  { std::ofstream(photo_path, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size())); }
  r.files.push_back(photo_path);
  return png;
}

int domain_of(const MissionOptions& opt) {
  if (opt.domain >= 0) return opt.domain;
  const char* env = std::getenv("ROS_DOMAIN_ID");
  return env && *env ? std::atoi(env) : 0;
}

// Every participant's config written and its process started, in launch order.
void start_participants(const MissionOptions& opt, const Scene& scene, const std::string& qos, int domain,
                        launch::ChildSet& children) {
  const std::string bin = opt.bin_dir.empty() ? executable_dir() : opt.bin_dir;
  launch::MocapLink mocap;
  mocap.port = launch::free_udp_port();
  std::map<std::string, YAML::Node> cfg =
      launch::participant_configs(scene, opt.scene_path, opt.controller, opt.preset, opt.seed, mocap);
  if (opt.deadman_s > 0) cfg["safety_monitor"]["safety"]["deadman_timeout_s"] = opt.deadman_s;
  auto order = launch::participant_order(opt.controller);
  if (opt.viz) {
    order.emplace_back("viz", "vlrr-viz");
    cfg["viz"] = YAML::Node(YAML::NodeType::Map);
  }
  if (opt.px4) {
    order.emplace_back("px4_bridge", "vlrr-px4-bridge");
    launch::add_px4(cfg, fs::absolute(fs::path(opt.out_dir) / "px4_vehicle.json").string());
  }
  if (opt.foxglove_port >= 0) {
    order.emplace_back("foxglove_bridge", "vlrr-foxglove-bridge");
    cfg["foxglove_bridge"]["port"] = opt.foxglove_port;
  }
  for (const auto& [name, exe] : order) {
    std::vector<std::string> argv = {bin + "/" + exe, "--qos", qos, "--domain", std::to_string(domain)};
    if (!opt.keystore.empty()) argv.insert(argv.end(), {"--keystore", opt.keystore});
    if (opt.realtime && launch::realtime_priority(name) > 0)
      argv.insert(argv.end(), {"--realtime-priority", std::to_string(launch::realtime_priority(name))});
    children.start(name, argv, cfg[name], (fs::path(opt.out_dir) / "config").string(),
                   (fs::path(opt.out_dir) / "logs").string(), opt.extra_config_dir);
  }
}

// --px4: the PX4 side's report (written by the simulator at exit) and PX4's odometry as the
// bridge republished it against the truth at the nearest stamp.
nlohmann::json px4_result(const MissionOptions& opt, launch::Bus& bus) {
  nlohmann::json j;
  const fs::path report = fs::path(opt.out_dir) / "px4_vehicle.json";
  std::ifstream in(report);
  if (in) {
    try {
      j["vehicle"] = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      j["vehicle_error"] = report.string() + ": " + e.what();
    }
  } else {
    j["vehicle_error"] = report.string() + ": not written (the simulator's PX4 side did not stop cleanly)";
  }
  std::lock_guard<std::mutex> l(bus.m);
  auto& truth = bus.truth_stamped;
  std::sort(truth.begin(), truth.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  double worst = 0.0;
  std::size_t n = 0;
  for (const auto& [t, p] : bus.px4_odom) {
    auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const auto& a, std::int64_t v) { return a.first < v; });
    if (it == truth.end() || it == truth.begin()) continue;
    if (std::abs(t - std::prev(it)->first) < std::abs(it->first - t)) --it;
    if (std::abs(it->first - t) > 20'000'000) continue;  // no truth within 20 ms
    worst = std::max(worst, (it->second - p).norm());
    ++n;
  }
  j["odom_samples"] = n;
  j["odom_max_error_m"] = worst;
  return j;
}

// A running mission: the participants, the operator's participant and what it heard.
struct Flight {
  const MissionOptions& opt;
  Shutdown& shutdown;
  launch::ChildSet& children;
  launch::Bus& bus;
  MissionResult& r;
  dds::Writer<vlrr_msgs::msg::dds_::OperatorCommand_>* heartbeat = nullptr;
  double next_beat_s = 0.0;

  // The operator's heartbeat at its 5 Hz, from every wait loop (the monitor's dead-man).
  void beat() {
    const double now = monotonic_s();
    if (!heartbeat || now < next_beat_s) return;
    next_beat_s = now + 0.2;
    heartbeat->write(convert::to_operator_command(vlrr_msgs::msg::OperatorCommand_Constants::HEARTBEAT,
                                                  SystemClock().now_ns(), "vlrr mission run", 0));
  }

  void progress(const std::string& line) const {
    if (opt.progress) std::fprintf(stderr, "%s\n", line.c_str());
  }
  void stop_children() {
    const int killed = children.stop(5.0);
    if (killed > 0) progress(std::to_string(killed) + " participant(s) had to be killed after 5 s");
  }
  MissionResult finish(const std::string& error) {
    stop_children();
    r.error = error;
    if (opt.px4) r.px4 = px4_result(opt, bus);  // what PX4's side saw, failures included
    return r;
  }

  // 1. Every participant up: truth flowing, the controller and the monitor speaking,
  //    perception listening. An error, or "" when up.
  std::string wait_until_up(const dds::Writer<vlrr_msgs::msg::dds_::MissionRequest_>& req_w, const std::string& command) {
    const double t_start = monotonic_s();
    std::string waiting;
    for (;;) {
      if (shutdown.requested()) return "interrupted while starting";
      const std::string dead = children.dead();
      if (!dead.empty()) return dead;
      {
        std::lock_guard<std::mutex> l(bus.m);
        waiting.clear();
        if (!bus.have_truth) waiting += " simulator";
        if (!bus.have_status) waiting += " " + opt.controller + " (needs odometry from mocap_ingest)";
        if (!bus.have_safety) waiting += " safety_monitor";
      }
      if (req_w.matched() < 1) waiting += " perception";
      if (waiting.empty()) break;
      if (monotonic_s() - t_start > opt.startup_timeout_s)
        return "participants not up after " + fixed(opt.startup_timeout_s, 0) + " s: waiting for" + waiting;
      beat();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    progress("all participants up in " + fixed(monotonic_s() - t_start, 2) + " s; submitting: \"" + command + "\"");
    return "";
  }

  // 3. The plan, copied into the result. An error, or "" with the plan's time in t_plan.
  std::string wait_for_plan(double t_submit, double& t_plan) {
    for (;;) {
      if (shutdown.requested()) return "interrupted while waiting for the plan";
      const std::string dead = children.dead();
      if (!dead.empty()) return dead;
      {
        std::lock_guard<std::mutex> l(bus.m);
        if (bus.have_plan) break;
      }
      if (monotonic_s() - t_submit > opt.plan_timeout_s)
        return "no plan from perception after " + fixed(opt.plan_timeout_s, 0) + " s";
      beat();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::lock_guard<std::mutex> l(bus.m);
    t_plan = bus.plan_at;
    for (const auto& t : bus.plan.targets())
      r.plan_targets.push_back({Eigen::Vector3d(t.position().x(), t.position().y(), t.position().z()), t.pixel_u(),
                                t.pixel_v(), t.radius_m(), t.label()});
    for (const auto& o : bus.plan.obstacles())
      r.plan_obstacles.push_back({Eigen::Vector3d(o.position().x(), o.position().y(), o.position().z()), o.pixel_u(),
                                  o.pixel_v(), o.radius_m(), o.label()});
    r.perception_s = t_plan - t_submit;
    r.total_s = r.perception_s;
    if (bus.plan.status() != vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK)
      return "perception could not plan: " + bus.plan.error();
    return "";
  }

  // 4. Until every target is reached (""), or the error that ended the flight.
  std::string fly(double t_plan) {
    double next_progress = monotonic_s() + 1.0;
    for (;;) {
      const double now = monotonic_s();
      if (shutdown.requested()) return "interrupted during the flight";
      const std::string dead = children.dead();
      if (!dead.empty()) return dead;
      bool complete = false;
      {
        std::lock_guard<std::mutex> l(bus.m);
        complete = bus.complete_at >= 0;
        if (now >= next_progress || complete) {
          next_progress = now + 1.0;
          progress(launch::progress_line(bus, now - t_plan));
        }
      }
      if (complete) return "";
      if (now - t_plan > opt.timeout_s) return "timeout: not every target reached after " + fixed(opt.timeout_s, 0) + " s";
      beat();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // Ctrl-C in flight: the operator's land, until the monitor reports the vehicle landed; a
  // second Ctrl-C sends kill. What the flight's error then says.
  std::string land_on_interrupt(dds::Writer<vlrr_msgs::msg::dds_::OperatorCommand_>& op_w) {
    auto send = [&](std::uint8_t code, std::uint32_t seq) {
      op_w.write(convert::to_operator_command(code, SystemClock().now_ns(), "vlrr mission run (Ctrl-C)", seq));
    };
    send(vlrr_msgs::msg::OperatorCommand_Constants::LAND, 1);
    progress("Ctrl-C: landing (Ctrl-C again kills the motors, a third exits at once)");
    const double t0 = monotonic_s();
    for (;;) {
      if (shutdown.signals() >= 2) {
        send(vlrr_msgs::msg::OperatorCommand_Constants::KILL, 2);
        op_w.wait_for_acknowledgments(1.0);
        progress("Ctrl-C again: motors killed");
        return "interrupted during the flight: motors killed";
      }
      {
        std::lock_guard<std::mutex> l(bus.m);
        if (bus.have_safety && bus.safety.state() == vlrr_msgs::msg::SafetyStatus_Constants::STATE_LANDED) break;
      }
      if (const std::string dead = children.dead(); !dead.empty()) return "interrupted during the flight; then " + dead;
      if (monotonic_s() - t0 > 30.0) return "interrupted during the flight: the landing was not confirmed in 30 s";
      beat();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    progress("landed after " + fixed(monotonic_s() - t0, 1) + " s");
    return "interrupted during the flight: landed";
  }

  // 5. What the bus heard, into the result (times from the plan).
  void collect(double t_submit, double t_plan) {
    std::lock_guard<std::mutex> l(bus.m);
    r.targets_reached = bus.have_status ? static_cast<int>(bus.status.targets_reached()) : 0;
    if (bus.complete_at >= 0) {
      r.flight_s = bus.complete_at - t_plan;
      r.total_s = bus.complete_at - t_submit;
    } else {
      r.flight_s = monotonic_s() - t_plan;
      r.total_s = monotonic_s() - t_submit;
    }
    if (bus.have_safety) {
      r.vetoes = bus.safety.vetoed();
      r.fallback_commands = bus.safety.fallback_commands();
    }
    r.solve_ms_median = median_of(bus.solve_ms);
    r.solve_ms_max = bus.solve_ms.empty() ? 0.0 : *std::max_element(bus.solve_ms.begin(), bus.solve_ms.end());
    for (auto& [t, s] : bus.truth) {
      s.t_s = t - t_plan;
      r.trajectory.push_back(s);
    }
    for (auto& [t, c] : bus.commands) {
      c.t_s = t - t_plan;
      r.commands.push_back(c);
    }
    double first = 0, last = 0;
    std::size_t in_flight = 0;
    for (const auto& c : r.commands) {
      if (c.t_s < 0 || c.t_s > r.flight_s) continue;
      if (in_flight > 0) r.approved_max_gap_s = std::max(r.approved_max_gap_s, c.t_s - last);
      if (in_flight++ == 0) first = c.t_s;
      last = c.t_s;
    }
    if (in_flight > 1 && last > first) r.approved_rate_hz = static_cast<double>(in_flight - 1) / (last - first);
  }
};

// Clearance to the scene's true obstacles, collisions, and the largest miss of a true target.
void score_against_truth(const Scene& scene, double vehicle_radius_m, MissionResult& r) {
  r.min_clearance_m = std::numeric_limits<double>::infinity();
  const std::vector<world::Obstacle> truth = scene.world_obstacles();
  bool inside = false;
  for (const auto& s : r.trajectory) {
    const double c = world::clearance_m(truth, s.p_W, vehicle_radius_m);
    r.min_clearance_m = std::min(r.min_clearance_m, c);
    if (c < 0 && !inside) ++r.collisions;
    inside = c < 0;
  }
  for (const auto& t : scene.targets) {
    const Eigen::Vector3d p(t.x, t.y, scene.flight_altitude_m);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : r.trajectory) best = std::min(best, (s.p_W - p).norm());
    r.max_target_miss_m = std::max(r.max_target_miss_m, best);
  }
  if (!std::isfinite(r.min_clearance_m)) r.min_clearance_m = -1.0;  // no obstacles: JSON has no inf
}

// The plots, the annotated detection image and the samples as CSV (opt.plots), result.json.
void write_files(const MissionOptions& opt, const Scene& scene, const cv::Mat& photo, const std::string& command,
                 double vehicle_radius_m, MissionResult& r) {
  if (opt.plots) {
    const double acceptance = 0.15;
    auto files = write_plots(scene, r, vehicle_radius_m, kKeepOutMargin, acceptance, opt.out_dir);
    r.files.insert(r.files.end(), files.begin(), files.end());
    // The annotated detection image: what perception reported, on the photo.
    cv::Mat ann = photo.clone();
    for (const auto& t : r.plan_targets) {
      const cv::Point c(static_cast<int>(std::lround(t.u_px)), static_cast<int>(std::lround(t.v_px)));
      cv::drawMarker(ann, c, cv::Scalar(0, 200, 0), cv::MARKER_CROSS, 28, 3);
      cv::putText(ann, "target", c + cv::Point(14, -10), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 160, 0), 2);
    }
    for (const auto& o : r.plan_obstacles) {
      const cv::Point c(static_cast<int>(std::lround(o.u_px)), static_cast<int>(std::lround(o.v_px)));
      cv::circle(ann, c, 16, cv::Scalar(0, 0, 255), 3);
      cv::putText(ann, "obstacle", c + cv::Point(18, -12), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 200), 2);
    }
    cv::putText(ann, command.substr(0, 90), cv::Point(12, 28), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2);
    const std::string ann_path = (fs::path(opt.out_dir) / "detection.png").string();
    if (cv::imwrite(ann_path, ann)) r.files.push_back(ann_path);
    // The samples as CSV, for anyone's own plots.
    const std::vector<world::Obstacle> truth = scene.world_obstacles();
    const std::string csv = (fs::path(opt.out_dir) / "trajectory.csv").string();
    std::ofstream f(csv);
    f << "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,clearance_m\n";
    for (const auto& s : r.trajectory)
      f << s.t_s << "," << s.p_W.x() << "," << s.p_W.y() << "," << s.p_W.z() << "," << s.v_W.x() << "," << s.v_W.y()
        << "," << s.v_W.z() << "," << world::clearance_m(truth, s.p_W, vehicle_radius_m) << "\n";
    if (f) r.files.push_back(csv);
  }
  const std::string res_path = (fs::path(opt.out_dir) / "result.json").string();
  std::ofstream(res_path) << to_json(r).dump(2) << "\n";
  r.files.push_back(res_path);
}

}  // namespace

MissionResult run_mission(const MissionOptions& opt, Shutdown& shutdown) {
  check_options(opt);
  const Scene scene = load_scene(opt.scene_path);
  const models::VehicleParams vehicle;
  MissionResult r;
  r.scene = scene.name;
  r.controller = opt.controller;
  r.preset = opt.controller == "nmpc" ? opt.preset : "px4-defaults";
  r.targets_total = static_cast<int>(scene.targets.size());
  r.out_dir = opt.out_dir;
  const std::string command = opt.command.empty() ? scene.command : opt.command;
  cv::Mat photo;
  const std::vector<uint8_t> png = write_photo(opt, scene, photo, r);

  const std::string qos = opt.qos_file.empty() ? std::string(VLRR_SOURCE_DIR) + "/qos/local.xml" : opt.qos_file;
  const int domain = domain_of(opt);
  r.domain = domain;
  launch::ChildSet children;
  start_participants(opt, scene, qos, domain, children);
  // The bus first: the participant's reader callbacks write to it until the participant
  // is gone, so it must outlive the participant (destroyed in reverse order).
  launch::Bus bus;
  Flight flight{opt, shutdown, children, bus, r};
  flight.progress("mission '" + scene.name + "': " + std::to_string(children.size()) + " participants on DDS domain " +
                  std::to_string(domain) + " (" + qos + "), logs in " + opt.out_dir + "/logs");

  // The operator's participant.
  dds::QosOptions q;
  q.qos_file = qos;
  q.domain = domain;
  q.keystore = opt.keystore;
  dds::Participant part("operator", q);
  const std::string request_id = scene.name + "-" + std::to_string(SystemClock().now_ns());
  auto& req_w = part.writer<vlrr_msgs::msg::dds_::MissionRequest_PubSubType>(topics::mission_request());
  auto& op_w = part.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_command());
  flight.heartbeat = &part.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_heartbeat());
  launch::attach(part, bus, request_id);
  if (opt.px4) launch::attach_px4(part, bus);
  shutdown.exit_at_signal(3);  // in flight, the first Ctrl-C lands and the second kills

  if (std::string e = flight.wait_until_up(req_w, command); !e.empty()) return flight.finish(e);
  // 2. Submit the request.
  const vlrr_msgs::msg::dds_::MissionRequest_ req = launch::make_request(request_id, scene, command, png);
  const double t_submit = monotonic_s();
  if (!req_w.write(req)) return flight.finish("DDS refused the MissionRequest");
  double t_plan = 0.0;
  if (std::string e = flight.wait_for_plan(t_submit, t_plan); !e.empty()) return flight.finish(e);
  r.targets_total = static_cast<int>(r.plan_targets.size());
  flight.progress("plan after " + fixed(r.perception_s, 3) + " s: " + std::to_string(r.plan_targets.size()) +
                  " targets, " + std::to_string(r.plan_obstacles.size()) + " obstacles; flying with " + opt.controller);
  std::string error = flight.fly(t_plan);
  if (shutdown.requested() && !error.empty() && error.rfind("interrupted", 0) == 0) error = flight.land_on_interrupt(op_w);
  // Hover a moment after the last target (part of the plots, not of flight_s).
  if (error.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  flight.stop_children();
  flight.collect(t_submit, t_plan);
  if (opt.px4) r.px4 = px4_result(opt, bus);
  score_against_truth(scene, vehicle.radius_m, r);
  r.success = error.empty() && r.targets_reached == r.targets_total && r.collisions == 0;
  if (error.empty() && r.collisions > 0) error = std::to_string(r.collisions) + " collision(s) with the true obstacles";
  r.error = error;
  write_files(opt, scene, photo, command, vehicle.radius_m, r);
  return r;
}

nlohmann::json to_json(const MissionResult& r) {
  nlohmann::json j;
  j["scene"] = r.scene;
  j["controller"] = r.controller;
  j["preset"] = r.preset;
  j["success"] = r.success;
  j["error"] = r.error;
  j["perception_s"] = r.perception_s;
  j["flight_s"] = r.flight_s;
  j["total_s"] = r.total_s;
  j["targets_reached"] = r.targets_reached;
  j["targets_total"] = r.targets_total;
  j["min_clearance_m"] = r.min_clearance_m;
  j["collisions"] = r.collisions;
  j["vetoes"] = r.vetoes;
  j["fallback_commands"] = r.fallback_commands;
  j["max_target_miss_m"] = r.max_target_miss_m;
  j["acceptance_radius_m"] = 0.15;
  j["solve_ms"] = {{"median", r.solve_ms_median}, {"max", r.solve_ms_max}};
  j["approved_rate_hz"] = r.approved_rate_hz;
  j["approved_max_gap_s"] = r.approved_max_gap_s;
  j["domain"] = r.domain;
  j["files"] = r.files;
  if (!r.px4.is_null()) j["px4"] = r.px4;
  return j;
}

std::string result_table(const MissionResult& r) {
  std::ostringstream o;
  char buf[160];
  auto row = [&](const char* k, const std::string& v) {
    std::snprintf(buf, sizeof buf, "  %-22s %s\n", k, v.c_str());
    o << buf;
  };
  auto num = [](double v, int decimals, const char* unit) { return fixed(v, decimals) + unit; };
  o << "mission " << r.scene << " with " << r.controller << " (" << r.preset << "): "
    << (r.success ? "SUCCESS" : "FAILED") << "\n";
  if (!r.error.empty()) row("error", r.error);
  row("perception", num(r.perception_s, 3, " s"));
  row("flight", num(r.flight_s, 2, " s") + " (acceptance 0.15 m)");
  row("total", num(r.total_s, 2, " s"));
  row("targets reached", std::to_string(r.targets_reached) + " / " + std::to_string(r.targets_total));
  row("worst target miss", num(r.max_target_miss_m, 3, " m") + " (true trajectory to true targets)");
  row("min clearance", r.min_clearance_m < 0 && r.collisions == 0 ? "no obstacles" : num(r.min_clearance_m, 3, " m"));
  row("collisions", std::to_string(r.collisions));
  row("vetoes", std::to_string(r.vetoes) + " (fallback commands " + std::to_string(r.fallback_commands) + ")");
  if (r.controller == "nmpc")
    row("solve time", "median " + num(r.solve_ms_median, 2, " ms") + ", max " + num(r.solve_ms_max, 2, " ms"));
  if (!r.px4.is_null() && r.px4.contains("vehicle")) {
    const auto& v = r.px4["vehicle"];
    row("px4 protocol", std::string(v.value("protocol_ok", false) ? "ok" : "VIOLATED: " + v.value("first_violation", std::string())) +
                            "; heartbeat max gap " + num(v.value("heartbeat_max_gap_s", 0.0), 3, " s") + ", " +
                            std::to_string(v.value("motor_messages", 0)) + " ActuatorMotors, vision error max " +
                            num(v.value("vision_max_error_m", 0.0), 3, " m"));
    row("px4 odometry", "max " + num(r.px4.value("odom_max_error_m", 0.0), 3, " m") + " from the truth (" +
                            std::to_string(r.px4.value("odom_samples", 0)) + " samples)");
  }
  for (const auto& f : r.files) row("wrote", f);
  return o.str();
}

}  // namespace vlrr::mission
