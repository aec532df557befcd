// A timed trajectory to track (Pilot::track): positions, velocities, accelerations, heading,
// body rates and the planned motor forces at increasing plan times, e.g. the planner's
// time-optimal trajectory resampled (safety::track_plan_of). Ends, by convention, at rest:
// past its end the pilot holds its last point.
//
// TrackController tracks it: the planned inputs as feed-forward (collective thrust and
// body torques, so an aggressive plan's attitude changes are not left to an attitude
// loop's lag) and feedback on the errors, geometric-controller style:
//   a = a_ref + k_p·(p_ref − p) + k_v·(v_ref − v)   (the correction limited to correction_max)
//   body z wanted along m(a + g e_z) + D v (D the vehicle's modelled drag, zero in the
//   paper's model; a_ref, from the model, carries the plan's drag): the plan's attitude turned by the least rotation that
//   takes its body z there (so on the plan it is the plan's attitude exactly); collective =
//   the projection on the body z now; w_sp = w_ref + k_att·(attitude error); τ = J(ẇ_ref + k_rate(w_sp − w))
//   + w×Jw, ẇ_ref from the planned forces; the mixer (PX4's desaturation) gives the forces.
#pragma once

#include <Eigen/Core>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "participants/lib/cascade/mixer.hpp"

#include <limits>
#include <vector>

namespace vlrr::autopilot {

struct TrackPoint {
  double t_s = 0.0;                             // [s] plan time
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  // [m/s²]
  double yaw_rad = 0.0;                         // [rad]
  Eigen::Vector4d q_WB{1, 0, 0, 0};             // (w, x, y, z) attitude
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  // [rad/s] body rates
  models::Input u_N = models::Input::Constant(std::numeric_limits<double>::quiet_NaN());  // [N] planned
                                                  // forces; NaN: none (then hover-like thrust, no torque)
};

class TrackPlan {
 public:
  TrackPlan() = default;
  // Points with strictly increasing, finite times; anything else leaves the plan empty.
  explicit TrackPlan(std::vector<TrackPoint> points);
  bool empty() const { return pts_.empty(); }
  double start_s() const { return pts_.empty() ? 0.0 : pts_.front().t_s; }
  double end_s() const { return pts_.empty() ? 0.0 : pts_.back().t_s; }
  const std::vector<TrackPoint>& points() const { return pts_; }
  // Linear between points, the first point before the start, the last (at rest: zero
  // velocity and acceleration) after the end.
  TrackPoint at(double t_s) const;
  // The plan time in [from_s, to_s] whose point is nearest to (p, v): the distance is
  // |Δp|² + (velocity_weight_s · |Δv|)². NaN if the plan is empty. On the points' own
  // times, the nearest of them; ties go to the earliest.
  double nearest_s(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W, double from_s, double to_s,
                   double velocity_weight_s = 0.1) const;

 private:
  std::vector<TrackPoint> pts_;
};

struct TrackGains {
  double pos_p = 16.0;          // [1/s²]
  double vel_p = 8.0;           // [1/s]
  double correction_max_mps2 = 10.0;  // [m/s²] largest feedback acceleration
  double att_p = 10.0;          // [1/s]
  double rate_p = 30.0;         // [1/s]
  double yaw_weight = 0.4;      // [-] share of the heading error (PX4 MC_YAW_WEIGHT)
  double feedback_rate_max_rps = 6.0;  // [rad/s] largest attitude-feedback rate
  template <class V>
  void visit(V& v) {
    v("pos_p", pos_p);
    v("vel_p", vel_p);
    v("correction_max_mps2", correction_max_mps2);
    v("att_p", att_p);
    v("rate_p", rate_p);
    v("yaw_weight", yaw_weight);
    v("feedback_rate_max_rps", feedback_rate_max_rps);
  }
};

class TrackController {
 public:
  TrackController(const TrackGains& g, const models::VehicleParams& vp);
  // Motor forces [N] for state x and the reference point r; always finite, within limits.
  models::Input update(const models::State& x, const TrackPoint& r) const;

 private:
  TrackGains g_;
  models::VehicleParams vp_;
  Mixer mixer_;
  Eigen::Matrix<double, 3, 4> torque_;
};

}  // namespace vlrr::autopilot
