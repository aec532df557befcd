// The PX4-style cascade: position -> velocity -> acceleration/thrust vector -> attitude
// -> body rates -> torques -> mixer -> the four motor forces.
//
// Inputs : a Setpoint (position, velocity and acceleration feed-forward, yaw; NaN in a
//          position axis means "velocity control only" on that axis, as PX4's
//          trajectory_setpoint), the measured 13-state x, the step dt_s.
// Outputs: motor forces [N] within the motor limits, and every intermediate setpoint.
// Stages (PX4 PositionControl, AttitudeControl, RateControl, mixer):
//   v_sp  = K_p (p_sp − p) + v_ff, horizontal norm <= cruise, vertical in [−dn, up];
//   optionally jerk-limited (VelocitySmoother) from the vehicle's velocity;
//   a_sp  = a_ff + PID(v_sp − v), horizontal <= acc_hor_max, vertical in [−down, up];
//   F_W   = m (a_sp + g e_z); vertical part in the thrust limits; horizontal part limited
//           by the tilt limit and the thrust left (vertical first, as PX4);
//   q_sp  = body z along F_W, heading yaw_sp; collective = |F_W|;
//   w_sp  = K_att ⊙ 2·vec(q⁻¹ ⊗ q_sp) with PX4's reduced-attitude/yaw weighting, limited;
//   τ_B   = J (K_P e_w + K_I ∫e_w − K_D ẇ) + w × J w   (model-based rate PID);
//   u     = Mixer(collective, τ_B).
// Invariants: update() never throws and never returns a non-finite or out-of-limit force;
//   integrators freeze while their stage saturates (anti-windup).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "participants/lib/cascade/mixer.hpp"
#include "participants/lib/cascade/params.hpp"

namespace vlrr::autopilot {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Setpoint {
  Eigen::Vector3d p_W{kNaN, kNaN, kNaN};  // [m] world; NaN axis: not position-controlled
  Eigen::Vector3d v_W{0, 0, 0};           // [m/s] world feed-forward (the setpoint on free axes)
  Eigen::Vector3d a_W{0, 0, 0};           // [m/s²] world feed-forward
  double yaw_rad = 0.0;                   // [rad] heading
  Eigen::Vector3d w_ff_B{0, 0, 0};        // [rad/s] body-rate feed-forward (a planned trajectory's rates)
  bool smooth = false;  // jerk-limit the velocity setpoint (hold/brake); off for trajectories
};

// Jerk-limited tracking of a velocity target: acceleration <= limits, jerk <= limit,
// the acceleration brought to zero on arrival (a_des = ê·min(A, sqrt(2 J |e|))).
class VelocitySmoother {
 public:
  void set_limits(const SmoothingLimits& l) { lim_ = l; }
  const SmoothingLimits& limits() const { return lim_; }
  void reset(const Eigen::Vector3d& v_W, const Eigen::Vector3d& a_W = Eigen::Vector3d::Zero()) {
    v_ = v_W;
    a_ = a_W;
  }
  void update(const Eigen::Vector3d& v_target_W, double dt_s);
  const Eigen::Vector3d& velocity() const { return v_; }
  const Eigen::Vector3d& acceleration() const { return a_; }

 private:
  SmoothingLimits lim_;
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ = Eigen::Vector3d::Zero();
};

struct CascadeOutput {
  models::Input u_N = models::Input::Zero();  // [N] motor forces
  Eigen::Vector3d v_sp_W = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d a_sp_W = Eigen::Vector3d::Zero();  // [m/s²]
  Eigen::Vector3d thrust_W = Eigen::Vector3d::Zero();  // [N] thrust vector setpoint
  Eigen::Vector4d q_sp{1, 0, 0, 0};                    // (w, x, y, z) attitude setpoint
  Eigen::Vector3d w_sp_B = Eigen::Vector3d::Zero();    // [rad/s]
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();     // [N·m] requested
  MixResult mix;
  bool invalid_state = false;  // non-finite state or setpoint: hover forces returned
};

class Cascade {
 public:
  Cascade(const CascadeParams& p, const models::VehicleParams& vp);
  // Clears integrators and filters; the smoother starts from x's velocity.
  void reset(const models::State& x);
  void set_smoothing(const SmoothingLimits& l) { smoother_.set_limits(l); }
  // New limits and gains, the integrators and filters kept (a change of flight mode).
  void set_params(const CascadeParams& p) { p_ = p; }
  CascadeOutput update(double dt_s, const models::State& x, const Setpoint& sp);

  // Attitude stage alone (used by the blind level-hold): body-rate setpoint for q -> q_sp.
  Eigen::Vector3d attitude_rates(const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_sp) const;
  // Rate stage alone: torques for w_B -> w_sp_B (updates the integrator).
  Eigen::Vector3d rate_torques(double dt_s, const Eigen::Vector3d& w_B, const Eigen::Vector3d& w_sp_B,
                               bool saturated);
  // Attitude with body z along thrust_W and heading yaw_rad (PX4 bodyzToAttitude).
  static Eigen::Quaterniond attitude_from_thrust(const Eigen::Vector3d& thrust_W, double yaw_rad);

  const Mixer& mixer() const { return mixer_; }
  const CascadeParams& params() const { return p_; }
  const models::VehicleParams& vehicle() const { return vp_; }

 private:
  CascadeParams p_;
  models::VehicleParams vp_;
  Mixer mixer_;
  VelocitySmoother smoother_;
  Eigen::Vector3d vel_int_ = Eigen::Vector3d::Zero();   // [m/s] ∫ velocity error
  Eigen::Vector3d rate_int_ = Eigen::Vector3d::Zero();  // [rad] ∫ rate error
  Eigen::Vector3d v_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_filt_ = Eigen::Vector3d::Zero();  // [m/s²] filtered measured acceleration
  Eigen::Vector3d w_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d wdot_filt_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
  bool last_saturated_ = false;
};

// Yaw [rad] of an attitude (w, x, y, z), z-up world.
double yaw_of(const Eigen::Vector4d& q_WB);
// Angle [rad] between body z and world z.
double tilt_of(const Eigen::Vector4d& q_WB);

}  // namespace vlrr::autopilot
