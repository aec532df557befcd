#include "participants/lib/cascade/cascade.hpp"

#include <algorithm>
#include <cmath>

namespace vlrr::autopilot {

using models::kP;
using models::kQ;
using models::kV;
using models::kW;

namespace {

Eigen::Quaterniond quat_of(const models::State& x) {
  Eigen::Quaterniond q(x[kQ + 0], x[kQ + 1], x[kQ + 2], x[kQ + 3]);
  const double n = q.norm();
  if (!(n > 1e-9)) return Eigen::Quaterniond::Identity();
  q.coeffs() /= n;
  return q;
}

// Moves a toward a_des by at most max_step (vector norm).
Eigen::Vector2d step_toward(const Eigen::Vector2d& a, const Eigen::Vector2d& a_des, double max_step) {
  const Eigen::Vector2d d = a_des - a;
  const double n = d.norm();
  return n <= max_step ? a_des : Eigen::Vector2d(a + d * (max_step / n));
}

Eigen::Vector2d limit_norm(const Eigen::Vector2d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector2d(v * (max_norm / n)) : v;
}

}  // namespace

double yaw_of(const Eigen::Vector4d& q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

double tilt_of(const Eigen::Vector4d& q) {
  const double n2 = q.squaredNorm();
  const double r33 = n2 > 0 ? 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]) / n2 : 1.0;
  return std::acos(std::clamp(r33, -1.0, 1.0));
}

void VelocitySmoother::update(const Eigen::Vector3d& v_target_W, double dt_s) {
  const double J = lim_.jerk_mps3;
  // Horizontal: one 2-D vector, so the direction of the change is kept.
  {
    const Eigen::Vector2d e = v_target_W.head<2>() - v_.head<2>();
    const double en = e.norm();
    Eigen::Vector2d a_des = Eigen::Vector2d::Zero();
    if (en > 1e-12) a_des = e / en * std::min({lim_.acc_hor_mps2, std::sqrt(2.0 * J * en), en / dt_s});
    Eigen::Vector2d a = step_toward(a_.head<2>(), a_des, J * dt_s);
    a = limit_norm(a, lim_.acc_hor_mps2);
    a_.head<2>() = a;
    v_.head<2>() += a * dt_s;
  }
  // Vertical: asymmetric acceleration limits.
  {
    const double e = v_target_W.z() - v_.z();
    const double A = e >= 0 ? lim_.acc_up_mps2 : lim_.acc_down_mps2;
    const double mag = std::min({A, std::sqrt(2.0 * J * std::abs(e)), std::abs(e) / dt_s});
    const double a_des = e >= 0 ? mag : -mag;
    double a = a_.z() + std::clamp(a_des - a_.z(), -J * dt_s, J * dt_s);
    a = std::clamp(a, -lim_.acc_down_mps2, lim_.acc_up_mps2);
    a_.z() = a;
    v_.z() += a * dt_s;
  }
}

Cascade::Cascade(const CascadeParams& p, const models::VehicleParams& vp) : p_(p), vp_(vp), mixer_(vp) {}

void Cascade::reset(const models::State& x) {
  vel_int_.setZero();
  rate_int_.setZero();
  acc_filt_.setZero();
  wdot_filt_.setZero();
  const Eigen::Vector3d v = x.segment<3>(kV);
  v_prev_ = v.allFinite() ? v : Eigen::Vector3d::Zero();
  const Eigen::Vector3d w = x.segment<3>(kW);
  w_prev_ = w.allFinite() ? w : Eigen::Vector3d::Zero();
  smoother_.reset(v_prev_);
  have_prev_ = true;
  last_saturated_ = false;
}

Eigen::Quaterniond Cascade::attitude_from_thrust(const Eigen::Vector3d& thrust_W, double yaw_rad) {
  Eigen::Vector3d body_z = thrust_W.norm() > 1e-9 ? Eigen::Vector3d(thrust_W.normalized()) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y_C(-std::sin(yaw_rad), std::cos(yaw_rad), 0.0);
  Eigen::Vector3d body_x = y_C.cross(body_z);
  if (body_z.z() < 0.0) body_x = -body_x;  // keep the nose forward when inverted
  if (body_x.norm() < 1e-9) body_x = Eigen::Vector3d(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  body_x.normalize();
  const Eigen::Vector3d body_y = body_z.cross(body_x);
  Eigen::Matrix3d R;
  R.col(0) = body_x;
  R.col(1) = body_y;
  R.col(2) = body_z;
  return Eigen::Quaterniond(R).normalized();
}

Eigen::Vector3d Cascade::attitude_rates(const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_sp_in) const {
  // PX4 AttitudeControl::update: correct the tilt first, then a share yaw_weight of the yaw.
  Eigen::Quaterniond qd = q_sp_in;
  const Eigen::Vector3d e_z = q.toRotationMatrix().col(2);
  const Eigen::Vector3d e_z_d = qd.toRotationMatrix().col(2);
  Eigen::Quaterniond qd_red = Eigen::Quaterniond::FromTwoVectors(e_z, e_z_d);
  if (std::abs(qd_red.x()) > 1.0 - 1e-5 || std::abs(qd_red.y()) > 1.0 - 1e-5) {
    qd_red = qd;  // 180° tilt: the reduced attitude is undefined
  } else {
    qd_red = qd_red * q;
  }
  Eigen::Quaterniond q_mix = qd_red.inverse() * qd;
  if (q_mix.w() < 0) q_mix.coeffs() = -q_mix.coeffs();
  const double mw = std::clamp(q_mix.w(), -1.0, 1.0), mz = std::clamp(q_mix.z(), -1.0, 1.0);
  qd = qd_red * Eigen::Quaterniond(std::cos(p_.yaw_weight * std::acos(mw)), 0, 0, std::sin(p_.yaw_weight * std::asin(mz)));
  Eigen::Quaterniond qe = q.inverse() * qd;
  if (qe.w() < 0) qe.coeffs() = -qe.coeffs();
  const Eigen::Vector3d eq = 2.0 * qe.vec();
  Eigen::Vector3d w_sp(p_.roll_p * eq.x(), p_.pitch_p * eq.y(), p_.yaw_p * eq.z());
  const Eigen::Vector3d lim(p_.rollrate_max_deg_s * kDegToRad, p_.pitchrate_max_deg_s * kDegToRad,
                            p_.yawrate_max_deg_s * kDegToRad);
  return w_sp.cwiseMax(-lim).cwiseMin(lim);
}

Eigen::Vector3d Cascade::rate_torques(double dt_s, const Eigen::Vector3d& w, const Eigen::Vector3d& w_sp,
                                      bool saturated) {
  const Eigen::Vector3d J(vp_.inertia_kgm2[0], vp_.inertia_kgm2[1], vp_.inertia_kgm2[2]);
  const Eigen::Vector3d e = w_sp - w;
  // measured angular acceleration, low-passed at 30 Hz (PX4's MC_DTERM_CUTOFF default)
  const double alpha = dt_s / (dt_s + 1.0 / (2.0 * M_PI * 30.0));
  wdot_filt_ += alpha * ((w - w_prev_) / dt_s - wdot_filt_);
  w_prev_ = w;
  if (!saturated) {
    for (int i = 0; i < 3; ++i) {
      const double lim = p_.rate_i_limit[static_cast<std::size_t>(i)];
      rate_int_[i] = std::clamp(rate_int_[i] + e[i] * dt_s, -lim, lim);
    }
  }
  Eigen::Vector3d ang_acc;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ang_acc[i] = p_.rate_p[k] * e[i] + p_.rate_i[k] * rate_int_[i] - p_.rate_d[k] * wdot_filt_[i];
  }
  const Eigen::Vector3d Jw = J.cwiseProduct(w);
  return J.cwiseProduct(ang_acc) + w.cross(Jw);
}

CascadeOutput Cascade::update(double dt_s, const models::State& x, const Setpoint& sp) {
  CascadeOutput out;
  const bool sp_ok = sp.v_W.allFinite() && sp.a_W.allFinite() && std::isfinite(sp.yaw_rad) &&
                     !sp.p_W.array().isInf().any();
  if (!x.allFinite() || !sp_ok || !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    out.invalid_state = true;
    out.u_N = models::hover_input(vp_);
    out.mix.u_N = out.u_N;
    return out;
  }
  dt_s = std::min(dt_s, 0.1);
  if (!have_prev_) reset(x);
  const Eigen::Vector3d p = x.segment<3>(kP), v = x.segment<3>(kV), w = x.segment<3>(kW);
  const Eigen::Quaterniond q = quat_of(x);
  const double g = vp_.gravity_mps2, m = vp_.mass_kg;

  // --- position -> velocity setpoint
  Eigen::Vector3d v_sp = sp.v_W;
  const Eigen::Vector3d kp(p_.xy_pos_p, p_.xy_pos_p, p_.z_pos_p);
  for (int i = 0; i < 3; ++i)
    if (std::isfinite(sp.p_W[i])) v_sp[i] += kp[i] * (sp.p_W[i] - p[i]);
  v_sp.head<2>() = limit_norm(v_sp.head<2>(), p_.xy_cruise_mps);
  v_sp.z() = std::clamp(v_sp.z(), -p_.z_vel_max_dn_mps, p_.z_vel_max_up_mps);
  Eigen::Vector3d a_ff = sp.a_W;
  if (sp.smooth) {
    smoother_.update(v_sp, dt_s);
    v_sp = smoother_.velocity();
    a_ff = smoother_.acceleration();
  } else {
    smoother_.reset(v_sp, a_ff);
  }
  out.v_sp_W = v_sp;

  // --- velocity PID -> acceleration setpoint
  const double alpha = dt_s / (dt_s + 1.0 / (2.0 * M_PI * p_.vel_d_cutoff_hz));
  acc_filt_ += alpha * ((v - v_prev_) / dt_s - acc_filt_);
  v_prev_ = v;
  const Eigen::Vector3d e_v = v_sp - v;
  const Eigen::Vector3d kvp(p_.xy_vel_p, p_.xy_vel_p, p_.z_vel_p), kvi(p_.xy_vel_i, p_.xy_vel_i, p_.z_vel_i),
      kvd(p_.xy_vel_d, p_.xy_vel_d, p_.z_vel_d);
  Eigen::Vector3d a_sp = a_ff + kvp.cwiseProduct(e_v) + kvi.cwiseProduct(vel_int_) - kvd.cwiseProduct(acc_filt_);
  const Eigen::Vector3d a_unlim = a_sp;
  a_sp.head<2>() = limit_norm(a_sp.head<2>(), p_.acc_hor_max_mps2);
  a_sp.z() = std::clamp(a_sp.z(), -p_.acc_down_max_mps2, p_.acc_up_max_mps2);

  // --- thrust vector with tilt and thrust limits (vertical first)
  const double T_max = 4.0 * vp_.motor_force_max_N * p_.thrust_max_frac;
  const double T_min = 4.0 * vp_.motor_force_max_N * p_.thrust_min_frac;
  Eigen::Vector3d F = m * (a_sp + Eigen::Vector3d(0, 0, g));
  const double Fz = std::clamp(F.z(), T_min, T_max);
  const double tilt_max = p_.tilt_max_deg * kDegToRad;
  const double Fxy_max = std::min(Fz * std::tan(tilt_max), std::sqrt(std::max(0.0, T_max * T_max - Fz * Fz)));
  Eigen::Vector2d Fxy = limit_norm(F.head<2>(), Fxy_max);
  const bool thrust_sat_z = Fz != F.z();
  const bool thrust_sat_xy = (Fxy - F.head<2>()).norm() > 1e-9;
  F = Eigen::Vector3d(Fxy.x(), Fxy.y(), Fz);
  out.thrust_W = F;
  out.a_sp_W = F / m - Eigen::Vector3d(0, 0, g);

  // anti-windup: integrate only axes whose output was not limited
  const bool sat_xy = thrust_sat_xy || (a_unlim.head<2>() - a_sp.head<2>()).norm() > 1e-9;
  const bool sat_z = thrust_sat_z || a_unlim.z() != a_sp.z();
  for (int i = 0; i < 3; ++i) {
    const bool sat = i < 2 ? sat_xy : sat_z;
    const double di = e_v[i] * dt_s;
    // PX4: stop integrating in the direction that pushes further into the limit
    if (!sat || (a_unlim[i] - a_sp[i]) * di < 0) vel_int_[i] += di;
  }
  vel_int_.head<2>() = limit_norm(vel_int_.head<2>(), p_.acc_hor_max_mps2 / std::max(p_.xy_vel_i, 1e-6));
  vel_int_.z() = std::clamp(vel_int_.z(), -g / std::max(p_.z_vel_i, 1e-6), g / std::max(p_.z_vel_i, 1e-6));

  // --- attitude
  const Eigen::Quaterniond q_sp = attitude_from_thrust(F, sp.yaw_rad);
  out.q_sp = Eigen::Vector4d(q_sp.w(), q_sp.x(), q_sp.y(), q_sp.z());
  // Collective: the thrust vector's length, but never more than the vertical setpoint needs
  // at the attitude the vehicle has now. While the attitude is still turning (a brake out of
  // a steep dive turns through the vertical), the full length along a body z nearer the
  // vertical than F would climb: an NMPC flight braked at 60° tilt rose 0.3-0.5 m.
  const double b3_z = (q * Eigen::Vector3d::UnitZ()).z();
  double collective = F.norm();
  if (b3_z > 1e-3) collective = std::clamp(F.z() / b3_z, T_min, collective);
  out.w_sp_B = attitude_rates(q, q_sp);
  if (sp.w_ff_B.allFinite() && !sp.w_ff_B.isZero()) {
    const Eigen::Vector3d lim(p_.rollrate_max_deg_s * kDegToRad, p_.pitchrate_max_deg_s * kDegToRad,
                              p_.yawrate_max_deg_s * kDegToRad);
    out.w_sp_B = (out.w_sp_B + sp.w_ff_B).cwiseMax(-lim).cwiseMin(lim);
  }

  // --- rates -> torques -> mixer
  out.tau_B = rate_torques(dt_s, w, out.w_sp_B, last_saturated_);
  out.mix = mixer_.mix(collective, out.tau_B);
  last_saturated_ = out.mix.roll_pitch_scale < 1.0 || out.mix.yaw_scale < 1.0;
  out.u_N = out.mix.u_N;
  if (!out.u_N.allFinite()) {  // cannot happen (the mixer clamps); kept as the last line of defence
    out.invalid_state = true;
    out.u_N = models::hover_input(vp_);
    reset(x);
  }
  return out;
}

}  // namespace vlrr::autopilot
