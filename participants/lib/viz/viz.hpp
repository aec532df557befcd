// The logic of vlrr-viz, with no DDS: the flown trail and the camera frame.
//
// In : vehicle poses (world frame W, body frame B) as odometry gives them; the operator's
//      camera model.
// Out: the trail (poses at least min_spacing_m apart, at most max_poses, oldest dropped);
//      the camera's pose in W (OpenCV optical frame C: x image right, y image down, z
//      along the optical axis), for /tf_static.
// Invariants: the trail only grows by a pose that is finite and far enough from the last;
//      a non-finite pose is refused (counted), never stored.
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <deque>

namespace vlrr::viz {

struct StampedPose {
  int64_t stamp_ns = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();                  // [m] body origin in W
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();       // body to world
};

struct TrailParams {
  double min_spacing_m = 0.02;  // [m] a new pose at least this far from the last one
  int max_poses = 5000;         // poses kept; the oldest go first
};

class Trail {
 public:
  explicit Trail(TrailParams p) : p_(p) {}
  // True when the pose was appended.
  bool add(const StampedPose& pose);
  const std::deque<StampedPose>& poses() const { return poses_; }
  uint64_t refused() const { return refused_; }
  void clear() { poses_.clear(); }

 private:
  TrailParams p_;
  std::deque<StampedPose> poses_;
  uint64_t refused_ = 0;
};

// The pose of the operator's camera: over the nadir point (x, y) at height_m, image right
// along world +x turned by yaw_deg counter-clockwise, image up along the turned +y, the
// optical axis tilted from straight down toward the image top by tilt_deg.
Eigen::Isometry3d camera_pose_W(double x_m, double y_m, double height_m, double yaw_deg, double tilt_deg);

}  // namespace vlrr::viz
