// vlrr-viz's node: what rviz2 needs to show a flight, from the stack's own topics.
//
// In : /vlrr/odom (vehicle pose), /vlrr/mission/request (the photo and its camera),
//      /vlrr/mission/plan (a new plan starts a new trail).
// Out: /tf (world -> base_link per odometry sample, stamped with it), /tf_static (world ->
//      mocap identity; world -> camera once the request is known: the set in one message,
//      transient local), /vlrr/viz/trail (the flown path, trail_rate_hz),
//      /vlrr/viz/photo/compressed (the operator's photo, frame "camera").
// Targets, obstacles and keep-out cylinders are perception's /vlrr/markers; the NMPC
// prediction is /vlrr/nmpc/path: rviz2 shows both as they are (rviz/vlrr.rviz).
// The logic is participants/lib/viz/viz.hpp; this file only moves samples and time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "participants/lib/dds/node.hpp"
#include "participants/lib/viz/viz.hpp"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "vlrr_msgs/msg/MissionRequest.h"

namespace vlrr::viz {

struct VizConfig {
  TrailParams trail;
  double trail_rate_hz = 5.0;           // [Hz] /vlrr/viz/trail
  std::string camera_frame = "camera";  // the operator's camera (OpenCV optical frame)
  std::string mocap_frame = "mocap";    // the motion-capture frame (= world here)
  template <class V>
  void visit(V& v) {
    v("trail_min_spacing_m", trail.min_spacing_m, at_least(0.0));
    v("trail_max_poses", trail.max_poses, in_range(2, 1000000));
    v("trail_rate_hz", trail_rate_hz, in_range(0.1, 100.0));
    v("camera_frame", camera_frame);
    v("mocap_frame", mocap_frame);
  }
};

// world -> child of odometry, stamped with it (no DDS; used by the node and its test).
geometry_msgs::msg::dds_::TransformStamped_ transform_of(const nav_msgs::msg::dds_::Odometry_& odom);
// The static transforms: world -> mocap, and world -> camera when `request` is given.
tf2_msgs::msg::dds_::TFMessage_ static_transforms(const VizConfig& cfg, const vlrr_msgs::msg::dds_::MissionRequest_* request,
                                                  int64_t now_ns);

class VizNode {
 public:
  VizNode(const NodeContext& ctx, const VizConfig& cfg);
  ~VizNode();

 private:
  void loop();

  NodeContext ctx_;
  VizConfig cfg_;
  dds::Writer<tf2_msgs::msg::dds_::TFMessage_>* tf_ = nullptr;
  dds::Writer<tf2_msgs::msg::dds_::TFMessage_>* tf_static_ = nullptr;
  dds::Writer<nav_msgs::msg::dds_::Path_>* trail_out_ = nullptr;
  dds::Writer<sensor_msgs::msg::dds_::CompressedImage_>* photo_ = nullptr;
  std::mutex mutex_;  // guards trail_
  Trail trail_;
  tf2_msgs::msg::dds_::TFMessage_ tf_msg_;  // reused per odometry sample (listener thread only)
  std::atomic<bool> stop_{false};
  std::condition_variable wake_;
  std::thread thread_;
};

}  // namespace vlrr::viz
