#include "participants/lib/cascade/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlrr::autopilot {

namespace {

// Jerk phase and constant-acceleration phase of a 0 -> v acceleration with limits a, j.
void accel_phases(double v, double a_max, double j_max, double& T_j, double& T_a) {
  if (v * j_max >= a_max * a_max) {  // the acceleration limit is reached
    T_j = a_max / j_max;
    T_a = v / a_max - T_j;
  } else {
    T_j = std::sqrt(v / j_max);
    T_a = 0.0;
  }
}

// Distance covered while accelerating from rest to v (symmetric phase: mean speed v/2).
double accel_distance(double v, double a_max, double j_max) {
  double T_j = 0, T_a = 0;
  accel_phases(v, a_max, j_max, T_j, T_a);
  return 0.5 * v * (2.0 * T_j + T_a);
}

}  // namespace

JerkLimitedProfile JerkLimitedProfile::rest_to_rest(double distance_m, double v_max, double a_max, double j_max) {
  JerkLimitedProfile prof;
  prof.distance_m_ = std::max(0.0, distance_m);
  if (!(prof.distance_m_ > 1e-9) || !(v_max > 0) || !(a_max > 0) || !(j_max > 0)) return prof;
  const double L = prof.distance_m_;
  double v = v_max;
  if (2.0 * accel_distance(v, a_max, j_max) > L) {  // cruise speed not reached: bisect the peak speed
    double lo = 0.0, hi = v_max;
    for (int k = 0; k < 100; ++k) {
      const double mid = 0.5 * (lo + hi);
      (2.0 * accel_distance(mid, a_max, j_max) > L ? hi : lo) = mid;
    }
    v = lo;
  }
  double T_j = 0, T_a = 0;
  accel_phases(v, a_max, j_max, T_j, T_a);
  const double T_c = std::max(0.0, (L - 2.0 * accel_distance(v, a_max, j_max)) / v);
  prof.T_ = {T_j, T_a, T_j, T_c, T_j, T_a, T_j};
  prof.jerk_ = {j_max, 0.0, -j_max, 0.0, -j_max, 0.0, j_max};
  prof.v_peak_ = v;
  prof.duration_s_ = 0;
  for (double t : prof.T_) prof.duration_s_ += t;
  return prof;
}

ProfileSample JerkLimitedProfile::at(double t_s) const {
  ProfileSample s;
  if (!(t_s > 0.0) || duration_s_ <= 0.0) return s;
  if (t_s >= duration_s_) {
    s.s = distance_m_;
    return s;
  }
  double t = t_s;
  for (std::size_t k = 0; k < T_.size(); ++k) {
    const double dt = std::min(t, T_[k]);
    const double j = jerk_[k];
    s.s += s.v * dt + 0.5 * s.a * dt * dt + j * dt * dt * dt / 6.0;
    s.v += s.a * dt + 0.5 * j * dt * dt;
    s.a += j * dt;
    t -= dt;
    if (t <= 0.0) break;
  }
  s.s = std::clamp(s.s, 0.0, distance_m_);
  s.v = std::max(0.0, s.v);
  return s;
}

StraightLeg::StraightLeg(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W, const TrajectoryParams& p)
    : from_(from_W), to_(to_W) {
  const Eigen::Vector3d d = to_W - from_W;
  const double L = d.norm();
  if (L > 1e-9) dir_ = d / L;
  // Map the horizontal and vertical limits onto the leg direction.
  const double h = dir_.head<2>().norm(), vz = dir_.z();
  const double inf = std::numeric_limits<double>::infinity();
  auto along = [&](double hor, double up, double down) {
    const double by_h = h > 1e-9 ? hor / h : inf;
    const double by_z = vz > 1e-9 ? up / vz : (vz < -1e-9 ? down / -vz : inf);
    return std::min(by_h, by_z);
  };
  const double V = along(p.xy_cruise_mps, p.z_vel_max_up_mps, p.z_vel_max_dn_mps);
  const double A = along(p.acc_hor_mps2, p.acc_up_mps2, p.acc_down_mps2);
  const double J = along(p.jerk_mps3, p.jerk_mps3, p.jerk_mps3);
  profile_ = JerkLimitedProfile::rest_to_rest(L, V, A, J);
}

LegSample StraightLeg::at(double t_s) const {
  const ProfileSample s = profile_.at(t_s);
  LegSample out;
  out.p_W = from_ + dir_ * s.s;
  out.v_W = dir_ * s.v;
  out.a_W = dir_ * s.a;
  return out;
}

}  // namespace vlrr::autopilot
