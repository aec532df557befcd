#include "participants/lib/mocap/pose.hpp"

#include <algorithm>
#include <cmath>

namespace vlrr::mocap {

const char* to_string(EulerConvention c) {
  return c == EulerConvention::kIntrinsicXYZ ? "intrinsic_xyz" : "extrinsic_xyz";
}

bool parse_euler_convention(const std::string& s, EulerConvention& out) {
  if (s == "intrinsic_xyz") {
    out = EulerConvention::kIntrinsicXYZ;
    return true;
  }
  if (s == "extrinsic_xyz") {
    out = EulerConvention::kExtrinsicXYZ;
    return true;
  }
  return false;
}

Eigen::Quaterniond euler_xyz_to_quaternion(const Eigen::Vector3d& r_rad, EulerConvention c) {
  const Eigen::AngleAxisd rx(r_rad.x(), Eigen::Vector3d::UnitX());
  const Eigen::AngleAxisd ry(r_rad.y(), Eigen::Vector3d::UnitY());
  const Eigen::AngleAxisd rz(r_rad.z(), Eigen::Vector3d::UnitZ());
  Eigen::Quaterniond q = c == EulerConvention::kIntrinsicXYZ ? Eigen::Quaterniond(rx * ry * rz)
                                                             : Eigen::Quaterniond(rz * ry * rx);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Vector3d quaternion_to_euler_xyz(const Eigen::Quaterniond& q, EulerConvention c) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  constexpr double kLock = 1.0 - 1e-12;
  double rx = 0, ry = 0, rz = 0;
  if (c == EulerConvention::kIntrinsicXYZ) {
    // R = Rx Ry Rz: R02 = sin(ry), R12 = -sin(rx)cos(ry), R22 = cos(rx)cos(ry),
    //               R01 = -cos(ry)sin(rz), R00 = cos(ry)cos(rz).
    const double s = std::clamp(R(0, 2), -1.0, 1.0);
    ry = std::asin(s);
    if (std::abs(s) < kLock) {
      rx = std::atan2(-R(1, 2), R(2, 2));
      rz = std::atan2(-R(0, 1), R(0, 0));
    } else {  // gimbal lock: only rx +- rz is defined; take rz = 0
      rx = std::atan2(R(2, 1), R(1, 1));
    }
  } else {
    // R = Rz Ry Rx: R20 = -sin(ry), R21 = cos(ry)sin(rx), R22 = cos(ry)cos(rx),
    //               R10 = cos(ry)sin(rz), R00 = cos(ry)cos(rz).
    const double s = std::clamp(-R(2, 0), -1.0, 1.0);
    ry = std::asin(s);
    if (std::abs(s) < kLock) {
      rx = std::atan2(R(2, 1), R(2, 2));
      rz = std::atan2(R(1, 0), R(0, 0));
    } else {  // gimbal lock: take rz = 0
      rx = std::atan2(-R(1, 2), R(1, 1));
    }
  }
  return {rx, ry, rz};
}

}  // namespace vlrr::mocap
