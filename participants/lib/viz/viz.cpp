#include "participants/lib/viz/viz.hpp"

#include <cmath>

namespace vlrr::viz {

bool Trail::add(const StampedPose& pose) {
  if (!pose.p_W.allFinite() || !pose.q_WB.coeffs().allFinite()) {
    ++refused_;
    return false;
  }
  if (!poses_.empty() && (pose.p_W - poses_.back().p_W).norm() < p_.min_spacing_m) return false;
  poses_.push_back(pose);
  while (static_cast<int>(poses_.size()) > p_.max_poses) poses_.pop_front();
  return true;
}

Eigen::Isometry3d camera_pose_W(double x_m, double y_m, double height_m, double yaw_deg, double tilt_deg) {
  const double yaw = yaw_deg * M_PI / 180.0, tilt = tilt_deg * M_PI / 180.0;
  // Nadir camera: x_C = image right, y_C = image down = -(image up), z_C = x_C x y_C = -z_W.
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  R_WC.col(1) = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0.0);
  R_WC.col(2) = R_WC.col(0).cross(R_WC.col(1));
  // Tilt: the optical axis turns about x_C toward -y_C (the image top).
  const Eigen::Matrix3d R_tilt = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_WC * R_tilt;
  T.translation() = Eigen::Vector3d(x_m, y_m, height_m);
  return T;
}

}  // namespace vlrr::viz
