#include "participants/perception/node.hpp"

#include <opencv2/imgcodecs.hpp>

#include "models/world/world.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/perception/command.hpp"
#include "participants/lib/perception/llm.hpp"

namespace vlrr::perception {

namespace {

CameraParams camera_of(const vlrr_msgs::msg::dds_::CameraModel_& c) {
  CameraParams p;
  p.width_px = static_cast<int>(c.width_px());
  p.height_px = static_cast<int>(c.height_px());
  p.height_m = c.height_m();
  p.diagonal_fov_deg = c.diagonal_fov_deg();
  p.position = {c.position_x_m(), c.position_y_m()};
  p.yaw_deg = c.yaw_deg();
  p.tilt_deg = c.tilt_deg();
  if (c.fx_px() > 0) p.fx = c.fx_px();
  if (c.fy_px() > 0) p.fy = c.fy_px();
  if (c.cx_px() > 0) p.cx = c.cx_px();
  if (c.cy_px() > 0) p.cy = c.cy_px();
  bool any = false;
  for (double d : c.distortion()) any = any || d != 0.0;
  if (any) p.distortion.assign(c.distortion().begin(), c.distortion().end());
  // The same checks a camera from a config file gets: a bad request is an error plan.
  p.validate(ConfigPath("MissionRequest", "camera"));
  return p;
}

TaskSpec task_of(const std::string& sentence, const std::string& backend) {
  if (backend == "llm") {
    const LlmConfig cfg = LlmConfig::from_env("VLRR_LLM");
    auto transport = make_curl_transport();
    if (!transport) throw CommandError("the llm backend needs libcurl, which this build lacks");
    return interpret_command_llm(sentence, cfg, *transport);
  }
  return interpret_command(sentence);
}

}  // namespace

vlrr_msgs::msg::dds_::MissionPlan_ make_plan(const vlrr_msgs::msg::dds_::MissionRequest_& request,
                                             const PerceptionNodeConfig& config, int64_t now_ns) {
  const double t0 = monotonic_s();
  vlrr_msgs::msg::dds_::MissionPlan_ plan;
  plan.request_id(request.request_id());
  plan.flight_altitude_m(request.flight_altitude_m());
  auto fail = [&](const std::string& why) {
    plan.status(vlrr_msgs::msg::MissionPlan_Constants::STATUS_ERROR);
    plan.error(why);
    plan.targets().clear();
    plan.obstacles().clear();
  };
  try {
    if (!(request.flight_altitude_m() > 0.0)) throw ConfigError("flight_altitude_m must be > 0");
    const PinholeCamera camera(camera_of(request.camera()));
    const auto& bytes = request.image().data();
    if (bytes.empty()) throw ImageError("the request holds no image");
    const cv::Mat img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                                             const_cast<uint8_t*>(bytes.data())),
                                     cv::IMREAD_COLOR);
    if (img.empty())
      throw ImageError("the image (" + std::to_string(bytes.size()) + " bytes, format '" + request.image().format() +
                       "') cannot be decoded");
    if (img.cols != camera.width() || img.rows != camera.height())
      throw ImageError("the image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                       " but the camera model says " + std::to_string(camera.width()) + "x" +
                       std::to_string(camera.height()));
    const TaskSpec task = task_of(request.command(), config.command_backend);
    DetectorParams dp = config.detector;
    if (dp.mast_height_m > 0) dp.mast_height_m = config.obstacle_height_m;  // the mast's top: the height kept clear
    const std::vector<Detection> dets = detect(img, camera, task, dp);
    for (const auto& d : dets) {
      vlrr_msgs::msg::dds_::PlanPoint_ p;
      p.label(d.label);
      p.position().x(d.p_W.x());
      p.position().y(d.p_W.y());
      p.pixel_u(d.uv_px.x());
      p.pixel_v(d.uv_px.y());
      p.confidence(d.confidence);
      if (d.role == "obstacle") {
        p.position().z(0.0);
        p.radius_m(config.obstacle_radius_m);
        p.height_m(config.obstacle_height_m);
        plan.obstacles().push_back(p);
      } else {
        p.position().z(request.flight_altitude_m());
        p.height_m(d.z_m);
        plan.targets().push_back(p);
      }
    }
    if (plan.targets().empty()) throw ImageError("no target matching the command was found in the photo");
    plan.status(vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK);
  } catch (const CommandError& e) {
    fail(std::string("command: ") + e.what());
  } catch (const ImageError& e) {
    fail(std::string("image: ") + e.what());
  } catch (const ConfigError& e) {
    fail(std::string("request: ") + e.what());
  } catch (const std::exception& e) {
    fail(std::string("perception failed: ") + e.what());
  }
  plan.perception_time_s(monotonic_s() - t0);
  plan.stamp(convert::to_time(now_ns));
  return plan;
}

visualization_msgs::msg::dds_::MarkerArray_ make_markers(const vlrr_msgs::msg::dds_::MissionPlan_& plan,
                                                         const PerceptionNodeConfig& config, int64_t now_ns) {
  namespace mc = visualization_msgs::msg::Marker_Constants;
  visualization_msgs::msg::dds_::MarkerArray_ out;
  visualization_msgs::msg::dds_::Marker_ clear;
  clear.header().frame_id(convert::kWorldFrame);
  clear.action(mc::DELETEALL);
  out.markers().push_back(clear);
  int id = 0;
  auto add = [&](const std::string& ns, int32_t type, double x, double y, double z, double sx, double sy, double sz,
                 float r, float g, float b, float a) {
    visualization_msgs::msg::dds_::Marker_ m;
    m.header().stamp(convert::to_time(now_ns));
    m.header().frame_id(convert::kWorldFrame);
    m.ns(ns);
    m.id(id++);
    m.type(type);
    m.action(mc::ADD);
    m.pose().position().x(x);
    m.pose().position().y(y);
    m.pose().position().z(z);
    m.pose().orientation().w(1.0);
    m.scale().x(sx);
    m.scale().y(sy);
    m.scale().z(sz);
    m.color().r(r);
    m.color().g(g);
    m.color().b(b);
    m.color().a(a);
    out.markers().push_back(m);
  };
  for (const auto& t : plan.targets())
    add("targets", mc::SPHERE, t.position().x(), t.position().y(), t.position().z(), 0.15, 0.15, 0.15, 1.0f, 0.85f,
        0.1f, 1.0f);
  for (const auto& o : plan.obstacles()) {
    add("obstacles", mc::CYLINDER, o.position().x(), o.position().y(), o.height_m() / 2, 2 * o.radius_m(),
        2 * o.radius_m(), o.height_m(), 0.9f, 0.1f, 0.1f, 1.0f);
    const world::Obstacle ob{o.position().x(), o.position().y(), o.radius_m(), o.height_m()};
    const double k = 2 * world::keep_out_radius_m(ob, config.vehicle_radius_m, 0.0);
    add("keep_out", mc::CYLINDER, o.position().x(), o.position().y(), o.height_m() / 2, k, k, o.height_m(), 0.9f,
        0.1f, 0.1f, 0.25f);
  }
  return out;
}

PerceptionNode::PerceptionNode(const NodeContext& ctx, const PerceptionNodeConfig& config) : ctx_(ctx), cfg_(config) {
  plan_ = &ctx_.participant.writer<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(topics::mission_plan());
  markers_ = &ctx_.participant.writer<visualization_msgs::msg::dds_::MarkerArray_PubSubType>(topics::markers());
  ctx_.participant.reader<vlrr_msgs::msg::dds_::MissionRequest_PubSubType>(
      topics::mission_request(), [this](const vlrr_msgs::msg::dds_::MissionRequest_& r, const dds::SampleMeta&) {
        {
          std::lock_guard<std::mutex> l(mutex_);
          queue_.push_back(r);
        }
        cv_.notify_one();
      });
  spdlog::info("perception ready (command backend: {})", cfg_.command_backend);
  thread_ = std::thread([this] { loop(); });
}

PerceptionNode::~PerceptionNode() {
  stop_ = true;
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PerceptionNode::loop() {
  while (!stop_) {
    vlrr_msgs::msg::dds_::MissionRequest_ req;
    {
      std::unique_lock<std::mutex> l(mutex_);
      cv_.wait_for(l, std::chrono::milliseconds(100), [this] { return stop_ || !queue_.empty(); });
      if (stop_ || queue_.empty()) continue;
      req = std::move(queue_.front());
      queue_.pop_front();
    }
    spdlog::info("request '{}': \"{}\" ({} image bytes)", req.request_id(), req.command(), req.image().data().size());
    const auto plan = make_plan(req, cfg_, ctx_.clock.now_ns());
    plan_->write(plan);
    markers_->write(make_markers(plan, cfg_, ctx_.clock.now_ns()));
    if (plan.status() == vlrr_msgs::msg::MissionPlan_Constants::STATUS_OK)
      spdlog::info("plan '{}': {} targets, {} obstacles in {:.1f} ms", plan.request_id(), plan.targets().size(),
                   plan.obstacles().size(), plan.perception_time_s() * 1e3);
    else
      spdlog::warn("plan '{}' failed: {}", plan.request_id(), plan.error());
  }
}

}  // namespace vlrr::perception
