// vlrr mission submit: the operator on the ground host of a lab deployment. Publishes the
// MissionRequest (the photo's PNG bytes, the sentence, the camera model: perception may
// run on any host), then follows the mission until the controller reports every target
// reached, the plan fails, or the timeout. While no plan has arrived it says so every
// second ("waiting for plan ..."), with what it hears from the drone. It starts no
// participant and owns no part of the flight: cutting the ground host off changes nothing
// on the drone.
//
// Exit code: 0 every target reached; 1 plan failed, timeout, or no plan in --plan-timeout;
// 2 bad input; 130 interrupted.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "participants/cli/commands.hpp"
#include "participants/cli/deployment.hpp"
#include "participants/cli/launch.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "vlrr_msgs/msg/MissionRequestPubSubTypes.h"

namespace vlrr::cli {

namespace fs = std::filesystem;

namespace {

struct SubmitOptions {
  std::string scene, image, command, qos, deployment, host = "ground", keystore;
  int domain = -1;
  double timeout_s = 60.0;       // after the plan
  double plan_timeout_s = 0.0;   // 0: wait for the plan until interrupted
  std::uint64_t seed = 1;
  bool json = false, quiet = false;
};

struct Outcome {
  bool success = false;
  std::string error, request_id;
  double perception_s = 0, flight_s = 0, total_s = 0;
  int targets_reached = 0, targets_total = 0;
  std::uint64_t vetoes = 0;
  int wait_reports = 0;  // "waiting for plan" lines printed
};

int submit(const SubmitOptions& o, Shutdown& shutdown) {
  const Scene scene = load_scene(o.scene);
  const std::string command = o.command.empty() ? scene.command : o.command;
  const std::vector<std::uint8_t> png = launch::png_of(launch::mission_photo(scene, o.image, o.seed));

  // The participant profile: given, or this host's from the deployment.
  dds::QosOptions q;
  q.qos_file = o.qos;
  q.keystore = o.keystore;
  std::string generated;
  if (!o.deployment.empty()) {
    if (!o.qos.empty()) throw ConfigError("--qos and --deployment: give one");
    const deploy::Deployment d = deploy::load_deployment(o.deployment);
    generated = (fs::temp_directory_path() / ("vlrr-submit-" + std::to_string(getpid()) + ".xml")).string();
    { std::ofstream(generated) << deploy::host_profile(d, d.host(o.host)); }
    q.qos_file = generated;
    q.domain = d.domain;
  }
  if (o.domain >= 0) q.domain = o.domain;
  struct Cleanup {
    std::string path;
    ~Cleanup() {
      if (!path.empty()) fs::remove(path);
    }
  } cleanup{generated};
  auto say = [&](const std::string& line) {
    if (!o.quiet) std::fprintf(stderr, "%s\n", line.c_str());
  };

  // The bus first: the participant's reader callbacks write to it until the participant
  // is gone, so it must outlive the participant (destroyed in reverse order).
  launch::Bus bus;
  dds::Participant part("operator", q);
  Outcome out;
  out.request_id = scene.name + "-" + std::to_string(SystemClock().now_ns());
  auto& req_w = part.writer<vlrr_msgs::msg::dds_::MissionRequest_PubSubType>(topics::mission_request());
  launch::attach(part, bus, out.request_id);
  // Reliable, transient local: a perception that matches later (or again, after a cut)
  // still gets the request.
  if (!req_w.write(launch::make_request(out.request_id, scene, command, png)))
    throw std::runtime_error("DDS refused the MissionRequest");
  const double t_submit = monotonic_s();
  say("submitted '" + out.request_id + "': \"" + command + "\" (" + std::to_string(png.size()) + " bytes of PNG)");

  double next = t_submit + 1.0;
  bool plan_said = false;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double now = monotonic_s();
    if (shutdown.requested()) {
      out.error = "interrupted";
      break;
    }
    std::lock_guard<std::mutex> l(bus.m);
    if (!bus.have_plan) {
      if (o.plan_timeout_s > 0 && now - t_submit > o.plan_timeout_s) {
        out.error = "no plan from perception after " + launch::fixed(o.plan_timeout_s, 0) + " s";
        break;
      }
      if (now >= next) {
        next = now + 1.0;
        ++out.wait_reports;
        std::string drone = bus.have_truth ? "drone at (" + launch::fixed(bus.p.x(), 2) + ", " + launch::fixed(bus.p.y(), 2) +
                                                 ", " + launch::fixed(bus.p.z(), 2) + ") m, " +
                                                 launch::fixed(bus.v.norm(), 2) + " m/s"
                                           : "drone not heard";
        if (bus.have_safety) drone += std::string(", safety ") + launch::safety_state_name(bus.safety.state());
        say("waiting for plan (" + launch::fixed(now - t_submit, 1) + " s; perception " +
            (req_w.matched() > 0 ? "matched" : "not matched") + "; " + drone + ")");
      }
      continue;
    }
    if (!plan_said) {
      plan_said = true;
      out.perception_s = bus.plan_at - t_submit;
      if (bus.plan.status() != vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK) {
        out.error = "perception could not plan: " + bus.plan.error();
        break;
      }
      out.targets_total = static_cast<int>(bus.plan.targets().size());
      say("plan after " + launch::fixed(out.perception_s, 3) + " s: " + std::to_string(bus.plan.targets().size()) +
          " targets, " + std::to_string(bus.plan.obstacles().size()) + " obstacles");
    }
    const bool complete = bus.complete_at >= 0;
    if (now >= next || complete) {
      next = now + 1.0;
      say(launch::progress_line(bus, now - bus.plan_at));
    }
    out.targets_reached = static_cast<int>(bus.status.targets_reached());
    out.vetoes = bus.have_safety ? bus.safety.vetoed() : 0;
    if (complete) {
      out.flight_s = bus.complete_at - bus.plan_at;
      out.total_s = bus.complete_at - t_submit;
      out.success = true;
      break;
    }
    if (now - bus.plan_at > o.timeout_s) {
      out.error = "timeout: not every target reported reached after " + launch::fixed(o.timeout_s, 0) + " s";
      break;
    }
  }
  if (o.json) {
    nlohmann::json j = {{"request_id", out.request_id},       {"success", out.success},
                        {"error", out.error},                 {"perception_s", out.perception_s},
                        {"flight_s", out.flight_s},           {"total_s", out.total_s},
                        {"targets_reached", out.targets_reached}, {"targets_total", out.targets_total},
                        {"vetoes", out.vetoes},               {"wait_reports", out.wait_reports}};
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << "mission " << out.request_id << ": " << (out.success ? "SUCCESS" : "FAILED")
              << (out.error.empty() ? "" : " (" + out.error + ")") << "; targets " << out.targets_reached << "/"
              << out.targets_total << ", perception " << launch::fixed(out.perception_s, 3) << " s, flight "
              << launch::fixed(out.flight_s, 2) << " s\n";
  }
  if (out.success) return 0;
  return shutdown.requested() ? 130 : 1;
}

}  // namespace

void add_mission_submit_command(CLI::App* mission, Context& ctx) {
  auto o = std::make_shared<SubmitOptions>();
  CLI::App* sub = mission->add_subcommand(
      "submit", "operator: publish the MissionRequest to a running deployment and follow it to the last target");
  sub->add_option("--scene", o->scene, "scene file (its photo rendered, its sentence and camera)")->required();
  sub->add_option("--image", o->image, "the operator's photo (default: the scene rendered)");
  sub->add_option("--command", o->command, "the operator's sentence (default: the scene's)");
  sub->add_option("--timeout", o->timeout_s, "flight timeout after the plan [s]");
  sub->add_option("--plan-timeout", o->plan_timeout_s, "give up without a plan after this long [s] (0: wait)");
  sub->add_option("--qos", o->qos, "participant profile XML");
  sub->add_option("--deployment", o->deployment, "deployment file: take the profile and domain of --host from it");
  sub->add_option("--host", o->host, "this host's name in the deployment (default ground)");
  sub->add_option("--domain", o->domain, "DDS domain (default: the deployment's, else $ROS_DOMAIN_ID or 0)");
  sub->add_option("--keystore", o->keystore, "DDS-Security keystore");
  sub->add_option("--seed", o->seed, "render seed");
  sub->add_flag("--json", o->json, "print the outcome as one JSON object on stdout");
  sub->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  sub->callback([&ctx, o] { guarded(ctx, "vlrr mission submit", [&] { return submit(*o, ctx.shutdown); }); });
}

}  // namespace vlrr::cli
