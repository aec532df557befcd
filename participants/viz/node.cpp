#include "participants/viz/node.hpp"

#include <spdlog/spdlog.h>

#include "participants/lib/dds/convert.hpp"
#include "vlrr_msgs/msg/MissionPlanPubSubTypes.h"
#include "vlrr_msgs/msg/MissionRequestPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"

namespace vlrr::viz {

namespace {

geometry_msgs::msg::dds_::TransformStamped_ transform(const std::string& parent, const std::string& child,
                                                      const Eigen::Isometry3d& T, int64_t stamp_ns) {
  geometry_msgs::msg::dds_::TransformStamped_ t;
  t.header().stamp(convert::to_time(stamp_ns));
  t.header().frame_id(parent);
  t.child_frame_id(child);
  t.transform().translation().x(T.translation().x());
  t.transform().translation().y(T.translation().y());
  t.transform().translation().z(T.translation().z());
  const Eigen::Quaterniond q(T.linear());
  t.transform().rotation().x(q.x());
  t.transform().rotation().y(q.y());
  t.transform().rotation().z(q.z());
  t.transform().rotation().w(q.w());
  return t;
}

StampedPose pose_of(const nav_msgs::msg::dds_::Odometry_& odom) {
  const auto& p = odom.pose().pose();
  StampedPose s;
  s.stamp_ns = convert::from_time(odom.header().stamp());
  s.p_W = Eigen::Vector3d(p.position().x(), p.position().y(), p.position().z());
  s.q_WB = Eigen::Quaterniond(p.orientation().w(), p.orientation().x(), p.orientation().y(), p.orientation().z());
  return s;
}

}  // namespace

geometry_msgs::msg::dds_::TransformStamped_ transform_of(const nav_msgs::msg::dds_::Odometry_& odom) {
  geometry_msgs::msg::dds_::TransformStamped_ t;
  t.header().stamp(odom.header().stamp());
  t.header().frame_id(odom.header().frame_id().empty() ? std::string(convert::kWorldFrame) : odom.header().frame_id());
  t.child_frame_id(odom.child_frame_id().empty() ? std::string(convert::kBodyFrame) : odom.child_frame_id());
  const auto& p = odom.pose().pose();
  t.transform().translation().x(p.position().x());
  t.transform().translation().y(p.position().y());
  t.transform().translation().z(p.position().z());
  t.transform().rotation(p.orientation());
  return t;
}

tf2_msgs::msg::dds_::TFMessage_ static_transforms(const VizConfig& cfg, const vlrr_msgs::msg::dds_::MissionRequest_* request,
                                                  int64_t now_ns) {
  tf2_msgs::msg::dds_::TFMessage_ m;
  m.transforms().push_back(transform(convert::kWorldFrame, cfg.mocap_frame, Eigen::Isometry3d::Identity(), now_ns));
  if (request) {
    const auto& c = request->camera();
    m.transforms().push_back(transform(convert::kWorldFrame, cfg.camera_frame,
                                       camera_pose_W(c.position_x_m(), c.position_y_m(), c.height_m(), c.yaw_deg(),
                                                     c.tilt_deg()),
                                       now_ns));
  }
  return m;
}

VizNode::VizNode(const NodeContext& ctx, const VizConfig& cfg) : ctx_(ctx), cfg_(cfg), trail_(cfg.trail) {
  auto& p = ctx_.participant;
  tf_ = &p.writer<tf2_msgs::msg::dds_::TFMessage_PubSubType>(topics::tf());
  tf_static_ = &p.writer<tf2_msgs::msg::dds_::TFMessage_PubSubType>(topics::tf_static());
  trail_out_ = &p.writer<nav_msgs::msg::dds_::Path_PubSubType>(topics::viz_trail());
  photo_ = &p.writer<sensor_msgs::msg::dds_::CompressedImage_PubSubType>(topics::viz_photo());
  tf_static_->write(static_transforms(cfg_, nullptr, ctx_.clock.now_ns()));
  tf_msg_.transforms().resize(1);
  p.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(
      topics::odom(), [this](const nav_msgs::msg::dds_::Odometry_& odom, const dds::SampleMeta&) {
        tf_msg_.transforms()[0] = transform_of(odom);
        tf_->write(tf_msg_);
        std::lock_guard<std::mutex> l(mutex_);
        trail_.add(pose_of(odom));
      });
  p.reader<vlrr_msgs::msg::dds_::MissionRequest_PubSubType>(
      topics::mission_request(), [this](const vlrr_msgs::msg::dds_::MissionRequest_& r, const dds::SampleMeta&) {
        auto photo = r.image();
        photo.header().frame_id(cfg_.camera_frame);
        photo_->write(photo);
        tf_static_->write(static_transforms(cfg_, &r, ctx_.clock.now_ns()));
        spdlog::info("request '{}': photo ({} bytes, {}) and camera frame published", r.request_id(),
                     r.image().data().size(), r.image().format());
      });
  p.reader<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(
      topics::mission_plan(), [this](const vlrr_msgs::msg::dds_::MissionPlan_& plan, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(mutex_);
        trail_.clear();  // a new plan, a new flight
        spdlog::info("plan '{}': trail restarted", plan.request_id());
      });
  thread_ = std::thread([this] { loop(); });
}

VizNode::~VizNode() {
  stop_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void VizNode::loop() {
  const auto period = std::chrono::duration<double>(1.0 / cfg_.trail_rate_hz);
  nav_msgs::msg::dds_::Path_ path;
  path.header().frame_id(convert::kWorldFrame);
  std::unique_lock<std::mutex> l(mutex_);
  while (!stop_) {
    wake_.wait_for(l, period, [this] { return stop_.load(); });
    if (stop_) break;
    path.poses().clear();
    for (const auto& s : trail_.poses()) {
      geometry_msgs::msg::dds_::PoseStamped_ ps;
      ps.header().stamp(convert::to_time(s.stamp_ns));
      ps.header().frame_id(convert::kWorldFrame);
      ps.pose().position().x(s.p_W.x());
      ps.pose().position().y(s.p_W.y());
      ps.pose().position().z(s.p_W.z());
      ps.pose().orientation().x(s.q_WB.x());
      ps.pose().orientation().y(s.q_WB.y());
      ps.pose().orientation().z(s.q_WB.z());
      ps.pose().orientation().w(s.q_WB.w());
      path.poses().push_back(ps);
    }
    path.header().stamp(convert::to_time(ctx_.clock.now_ns()));
    l.unlock();
    trail_out_->write(path);
    l.lock();
  }
}

}  // namespace vlrr::viz
