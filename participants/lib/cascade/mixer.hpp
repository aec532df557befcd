// The mixer: collective thrust and body torques -> the four motor forces, inverting the
// paper's allocation [Σu; τ_B] = M u with M = [1 1 1 1; torque_matrix()].
//
// Inputs : thrust_N (collective, along body +z) and tau_B [N·m]; VehicleParams limits.
// Outputs: u [N] with motor_force_min_N <= u_i <= motor_force_max_N always, and what was
//          actually achieved.
// Saturation (PX4's sequential desaturation, ControlAllocationSequentialDesaturation):
//   1. roll/pitch first: the collective thrust is shifted (up or down) just as far as
//      needed to fit the roll/pitch torques between the motor limits; if their spread
//      alone exceeds the motor range, roll/pitch is scaled down uniformly (direction kept)
//      and the thrust centred;
//   2. thrust next: it is kept exactly whenever roll/pitch fit at it;
//   3. yaw last: scaled down to fit the headroom the first two leave.
// A non-finite input gives hover forces (flagged), never a non-finite output.
#pragma once

#include <Eigen/Core>

#include "models/params.hpp"
#include "models/quadrotor.hpp"

namespace vlrr::autopilot {

struct MixResult {
  models::Input u_N = models::Input::Zero();  // [N] motor forces, within limits
  double thrust_N = 0.0;                      // [N] achieved collective thrust
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // [N·m] achieved torques
  double roll_pitch_scale = 1.0;  // [-] share of the requested roll/pitch torque kept
  double yaw_scale = 1.0;         // [-] share of the requested yaw torque kept
  bool saturated = false;         // anything was changed from the exact inverse
  bool invalid_input = false;     // non-finite request: hover forces returned
};

class Mixer {
 public:
  explicit Mixer(const models::VehicleParams& vp);
  MixResult mix(double thrust_N, const Eigen::Vector3d& tau_B) const;
  // The allocation matrix M (rows: Σu, τ_x, τ_y, τ_z) and its inverse.
  const Eigen::Matrix4d& allocation() const { return M_; }
  const Eigen::Matrix4d& allocation_inverse() const { return M_inv_; }

 private:
  models::VehicleParams vp_;
  Eigen::Matrix4d M_;
  Eigen::Matrix4d M_inv_;
};

}  // namespace vlrr::autopilot
