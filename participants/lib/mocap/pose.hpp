// A rigid body's pose in the world frame, and the Euler-angle conversions of the Vicon stream.
//
// World frame (ARCHITECTURE.md): x, y horizontal, z up, metres, origin at the arena centre
// (the Vicon frame). q_WB rotates body-frame vectors into the world frame, v_W = q_WB * v_B;
// stored as Eigen (w, x, y, z), unit norm, w >= 0 after conversion.
//
// Euler convention of Vicon's "rotation x, y, z (Euler XYZ)": Vicon's documentation found by
// our search does not say whether the angles are applied about fixed or moving axes. We
// ASSUME intrinsic X-Y'-Z'' (rotate about body x, then the new y, then the newest z):
//     R_WB = Rx(rx) * Ry(ry) * Rz(rz)
// which is what the open Vicon-UDP bridge we read does ("vicon UDP specific rotation
// order: XYZ", AngleAxis X * Y * Z). The other reading, extrinsic (fixed axes) X then Y then
// Z, i.e. R_WB = Rz(rz) * Ry(ry) * Rx(rx), is available as EulerConvention::kExtrinsicXYZ and
// selectable in the config (MocapConfig::euler_convention) if a lab check shows otherwise.
// The encoder uses the same function pair, so parse(encode(pose)) == pose for both.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <string>

namespace vlrr::mocap {

enum class EulerConvention : std::uint8_t {
  kIntrinsicXYZ,  // R = Rx * Ry * Rz (default, see header comment)
  kExtrinsicXYZ,  // R = Rz * Ry * Rx
};

// "intrinsic_xyz" / "extrinsic_xyz"; parse returns false for anything else.
const char* to_string(EulerConvention c);
bool parse_euler_convention(const std::string& s, EulerConvention& out);

// [rad] angles (rx, ry, rz) -> unit quaternion q_WB with w >= 0.
Eigen::Quaterniond euler_xyz_to_quaternion(const Eigen::Vector3d& r_rad, EulerConvention c);
// Unit quaternion -> [rad] angles with rx, rz in (-pi, pi], ry in [-pi/2, pi/2]; the exact
// inverse of euler_xyz_to_quaternion up to rounding (and, at ry = +-pi/2, up to the choice
// of rz = 0 that gimbal lock leaves free; the rotation is still the same).
Eigen::Vector3d quaternion_to_euler_xyz(const Eigen::Quaterniond& q, EulerConvention c);

struct BodyPose {
  std::string name;                                         // Vicon object name ("" for NatNet)
  std::int32_t id = 0;                                      // NatNet streaming id (Vicon: item id, 0)
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();            // [m] world frame
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity(); // body -> world, unit
  bool seen = false;  // false: occluded (NaN, all-zero, tracking invalid); p_W/q_WB then meaningless
  double mean_error_m = std::numeric_limits<double>::quiet_NaN();  // [m] NatNet mean marker error; NaN if unknown
};

}  // namespace vlrr::mocap
