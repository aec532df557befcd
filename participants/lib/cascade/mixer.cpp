#include "participants/lib/cascade/mixer.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlrr::autopilot {

Mixer::Mixer(const models::VehicleParams& vp) : vp_(vp) {
  M_.row(0).setOnes();
  M_.bottomRows<3>() = vp.torque_matrix();
  M_inv_ = M_.inverse();
}

MixResult Mixer::mix(double thrust_N, const Eigen::Vector3d& tau_B) const {
  MixResult r;
  const double lo = vp_.motor_force_min_N, hi = vp_.motor_force_max_N;
  if (!std::isfinite(thrust_N) || !tau_B.allFinite()) {
    r.u_N = models::hover_input(vp_);
    r.invalid_input = r.saturated = true;
    r.thrust_N = r.u_N.sum();
    return r;
  }
  // Feasible as requested: the exact inverse.
  const Eigen::Vector4d u_exact = M_inv_ * Eigen::Vector4d(thrust_N, tau_B.x(), tau_B.y(), tau_B.z());
  if (u_exact.minCoeff() >= lo && u_exact.maxCoeff() <= hi) {
    r.u_N = u_exact;
    r.thrust_N = thrust_N;
    r.tau_B = tau_B;
    return r;
  }
  // Columns of M⁻¹: collective (uniform, no torque), roll, pitch, yaw.
  const Eigen::Vector4d c_T = M_inv_.col(0);
  const Eigen::Vector4d rp = M_inv_.col(1) * tau_B.x() + M_inv_.col(2) * tau_B.y();
  const Eigen::Vector4d yaw = M_inv_.col(3) * tau_B.z();
  // c_T is uniform (0.25): u = b·1 + rp + yaw with b = thrust/4.
  const double c = c_T.mean();
  double b = thrust_N * c;
  Eigen::Vector4d rp_used = rp;
  const double spread = rp.maxCoeff() - rp.minCoeff();
  if (spread > hi - lo) {  // roll/pitch alone do not fit: scale them, centre the thrust
    r.roll_pitch_scale = (hi - lo) / spread;
    rp_used = rp * r.roll_pitch_scale;
    b = lo - rp_used.minCoeff();
    r.saturated = true;
  } else {
    const double b_lo = lo - rp.minCoeff(), b_hi = hi - rp.maxCoeff();
    const double b_fit = std::clamp(b, b_lo, b_hi);
    if (b_fit != b) r.saturated = true;
    b = b_fit;
  }
  Eigen::Vector4d u = Eigen::Vector4d::Constant(b) + rp_used;
  // Yaw: the largest share s in [0, 1] of the request that fits.
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (yaw[i] > 0.0) s = std::min(s, (hi - u[i]) / yaw[i]);
    if (yaw[i] < 0.0) s = std::min(s, (lo - u[i]) / yaw[i]);
  }
  s = std::max(s, 0.0);
  if (s < 1.0) r.saturated = true;
  r.yaw_scale = s;
  u += s * yaw;
  for (int i = 0; i < 4; ++i) u[i] = std::clamp(u[i], lo, hi);  // rounding only
  r.u_N = u;
  const Eigen::Vector4d w = M_ * u;
  r.thrust_N = w[0];
  r.tau_B = w.tail<3>();
  return r;
}

}  // namespace vlrr::autopilot
