// Straight-leg trajectories as PX4's AUTO mission flies them between two waypoints with a
// stop at the end: a time-optimal, jerk-limited, rest-to-rest profile along the leg
// (jerk <= J, acceleration <= A, speed <= V; up to 7 phases of constant jerk).
//
// Inputs : leg end points [m], the limits of TrajectoryParams (horizontal and vertical
//          limits are mapped onto the leg's direction so neither component exceeds its own).
// Outputs: s(t), v(t), a(t) along the leg; p_W(t), v_W(t), a_W(t) for the cascade's
//          feed-forward. Before t = 0 the leg is at its start, after the end at its end.
// Invariants: s is monotone from 0 to the leg length; v >= 0; |a| <= A; |j| <= J.
#pragma once

#include <Eigen/Core>

#include <array>

#include "participants/lib/cascade/params.hpp"

namespace vlrr::autopilot {

struct ProfileSample {
  double s = 0.0;  // [m] distance along the leg
  double v = 0.0;  // [m/s]
  double a = 0.0;  // [m/s²]
};

class JerkLimitedProfile {
 public:
  JerkLimitedProfile() = default;
  // Rest-to-rest over `distance_m` >= 0 with the given limits (> 0).
  static JerkLimitedProfile rest_to_rest(double distance_m, double v_max, double a_max, double j_max);
  ProfileSample at(double t_s) const;
  double duration_s() const { return duration_s_; }
  double distance_m() const { return distance_m_; }
  double peak_speed_mps() const { return v_peak_; }

 private:
  std::array<double, 7> T_{};     // [s] phase durations
  std::array<double, 7> jerk_{};  // [m/s³] phase jerks
  double duration_s_ = 0.0;
  double distance_m_ = 0.0;
  double v_peak_ = 0.0;
};

struct LegSample {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
};

class StraightLeg {
 public:
  StraightLeg() = default;
  StraightLeg(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W, const TrajectoryParams& p);
  LegSample at(double t_s) const;
  double duration_s() const { return profile_.duration_s(); }
  const Eigen::Vector3d& from() const { return from_; }
  const Eigen::Vector3d& to() const { return to_; }
  const JerkLimitedProfile& profile() const { return profile_; }

 private:
  Eigen::Vector3d from_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir_ = Eigen::Vector3d::UnitX();
  JerkLimitedProfile profile_;
};

}  // namespace vlrr::autopilot
