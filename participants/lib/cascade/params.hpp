// Parameters of the built-in stabilising controller (the PX4-style cascade), its
// straight-leg trajectory generator and its landing (the autopilot's visibility planner
// has its own, in participants/lib/autopilot/planner.hpp).
//
// Every default names where it comes from: a PX4 multicopter parameter (mc_pos_control /
// mc_att_control / mc_rate_control module.yaml, PX4 v1.14 defaults) or, where PX4's value
// is in normalised thrust units that do not carry over to a force-commanded model, a
// model-based value chosen here (marked "model-based").
// No DDS in here.
#pragma once

#include <array>

#include "participants/lib/base/config.hpp"

namespace vlrr::autopilot {

inline constexpr double kDegToRad = 0.017453292519943295;

// Limits of a jerk-limited velocity-setpoint change (see VelocitySmoother).
struct SmoothingLimits {
  double acc_hor_mps2 = 3.0;   // [m/s²] MPC_ACC_HOR (auto modes)
  double acc_up_mps2 = 4.0;    // [m/s²] MPC_ACC_UP_MAX
  double acc_down_mps2 = 3.0;  // [m/s²] MPC_ACC_DOWN_MAX
  double jerk_mps3 = 4.0;      // [m/s³] MPC_JERK_AUTO
  template <class V>
  void visit(V& v) {
    v("acc_hor_mps2", acc_hor_mps2, greater_than(0.0));
    v("acc_up_mps2", acc_up_mps2, greater_than(0.0));
    v("acc_down_mps2", acc_down_mps2, greater_than(0.0));
    v("jerk_mps3", jerk_mps3, greater_than(0.0));
  }
};

struct CascadeParams {
  // Position loop: v_sp = K_p (p_sp - p) + v_ff.
  double xy_pos_p = 0.95;  // [1/s] MPC_XY_P
  double z_pos_p = 1.0;    // [1/s] MPC_Z_P
  // Velocity limits of the position loop.
  double xy_cruise_mps = 5.0;    // [m/s] MPC_XY_CRUISE
  double z_vel_max_up_mps = 3.0;  // [m/s] MPC_Z_VEL_MAX_UP
  double z_vel_max_dn_mps = 1.5;  // [m/s] MPC_Z_VEL_MAX_DN
  // Velocity loop (PID, output an acceleration): PX4's "_ACC" gains are in acceleration units.
  double xy_vel_p = 1.8;  // [1/s]  MPC_XY_VEL_P_ACC
  double xy_vel_i = 0.4;  // [1/s²] MPC_XY_VEL_I_ACC
  double xy_vel_d = 0.2;  // [-]    MPC_XY_VEL_D_ACC
  double z_vel_p = 4.0;   // [1/s]  MPC_Z_VEL_P_ACC
  double z_vel_i = 2.0;   // [1/s²] MPC_Z_VEL_I_ACC
  double z_vel_d = 0.0;   // [-]    MPC_Z_VEL_D_ACC
  double vel_d_cutoff_hz = 5.0;  // [Hz] low-pass on the measured acceleration for the D term (MPC_VELD_LP)
  // Acceleration limits of the velocity loop's output.
  double acc_hor_max_mps2 = 5.0;   // [m/s²] MPC_ACC_HOR_MAX
  double acc_up_max_mps2 = 4.0;    // [m/s²] MPC_ACC_UP_MAX
  double acc_down_max_mps2 = 3.0;  // [m/s²] MPC_ACC_DOWN_MAX
  // Thrust vector limits.
  double tilt_max_deg = 45.0;    // [deg] MPC_TILTMAX_AIR
  double thrust_min_frac = 0.12;  // [-] of the total maximum thrust; MPC_THR_MIN
  double thrust_max_frac = 1.0;   // [-] MPC_THR_MAX
  // Attitude loop (quaternion error -> body rates), PX4 AttitudeControl.
  double roll_p = 6.5;    // [1/s] MC_ROLL_P
  double pitch_p = 6.5;   // [1/s] MC_PITCH_P
  double yaw_p = 2.8;     // [1/s] MC_YAW_P
  double yaw_weight = 0.4;  // [-] MC_YAW_WEIGHT: yaw is corrected after roll/pitch
  double rollrate_max_deg_s = 220.0;  // [deg/s] MC_ROLLRATE_MAX
  double pitchrate_max_deg_s = 220.0;  // [deg/s] MC_PITCHRATE_MAX
  double yawrate_max_deg_s = 200.0;   // [deg/s] MC_YAWRATE_MAX
  // Rate loop: tau = J (P e + I ∫e − D ẇ) + w × J w (model-based; PX4's MC_*RATE_* gains are
  // normalised torques of its own airframes and do not carry over).
  std::array<double, 3> rate_p{20.0, 20.0, 8.0};  // [1/s]  model-based: ~4x the attitude loop bandwidth
  std::array<double, 3> rate_i{10.0, 10.0, 4.0};  // [1/s²] model-based
  std::array<double, 3> rate_d{0.0, 0.0, 0.0};    // [-]    model-based; off (the mocap rates are clean)
  std::array<double, 3> rate_i_limit{3.0, 3.0, 1.0};  // [rad/s] clamp of ∫e (MC_RR_INT_LIM-like)

  template <class V>
  void visit(V& v) {
    v("xy_pos_p", xy_pos_p, greater_than(0.0));
    v("z_pos_p", z_pos_p, greater_than(0.0));
    v("xy_cruise_mps", xy_cruise_mps, greater_than(0.0));
    v("z_vel_max_up_mps", z_vel_max_up_mps, greater_than(0.0));
    v("z_vel_max_dn_mps", z_vel_max_dn_mps, greater_than(0.0));
    v("xy_vel_p", xy_vel_p, at_least(0.0));
    v("xy_vel_i", xy_vel_i, at_least(0.0));
    v("xy_vel_d", xy_vel_d, at_least(0.0));
    v("z_vel_p", z_vel_p, at_least(0.0));
    v("z_vel_i", z_vel_i, at_least(0.0));
    v("z_vel_d", z_vel_d, at_least(0.0));
    v("vel_d_cutoff_hz", vel_d_cutoff_hz, greater_than(0.0));
    v("acc_hor_max_mps2", acc_hor_max_mps2, greater_than(0.0));
    v("acc_up_max_mps2", acc_up_max_mps2, greater_than(0.0));
    v("acc_down_max_mps2", acc_down_max_mps2, greater_than(0.0));
    v("tilt_max_deg", tilt_max_deg, in_range(1.0, 89.0));
    v("thrust_min_frac", thrust_min_frac, in_range(0.0, 1.0));
    v("thrust_max_frac", thrust_max_frac, in_range(0.05, 1.0));
    v("roll_p", roll_p, greater_than(0.0));
    v("pitch_p", pitch_p, greater_than(0.0));
    v("yaw_p", yaw_p, greater_than(0.0));
    v("yaw_weight", yaw_weight, in_range(0.0, 1.0));
    v("rollrate_max_deg_s", rollrate_max_deg_s, greater_than(0.0));
    v("pitchrate_max_deg_s", pitchrate_max_deg_s, greater_than(0.0));
    v("yawrate_max_deg_s", yawrate_max_deg_s, greater_than(0.0));
    v("rate_p", rate_p, at_least(0.0));
    v("rate_i", rate_i, at_least(0.0));
    v("rate_d", rate_d, at_least(0.0));
    v("rate_i_limit", rate_i_limit, at_least(0.0));
  }
  void validate(const ConfigPath& at) const {
    if (thrust_min_frac >= thrust_max_frac) at.child("thrust_min_frac").fail("must be below thrust_max_frac");
  }
};

// Straight legs between waypoints (PX4 AUTO mission with the jerk-limited trajectory).
struct TrajectoryParams {
  double xy_cruise_mps = 5.0;     // [m/s] MPC_XY_CRUISE
  double z_vel_max_up_mps = 3.0;  // [m/s] MPC_Z_VEL_MAX_UP
  double z_vel_max_dn_mps = 1.5;  // [m/s] MPC_Z_VEL_MAX_DN
  double acc_hor_mps2 = 3.0;      // [m/s²] MPC_ACC_HOR
  double acc_up_mps2 = 4.0;       // [m/s²] MPC_ACC_UP_MAX
  double acc_down_mps2 = 3.0;     // [m/s²] MPC_ACC_DOWN_MAX
  double jerk_mps3 = 4.0;         // [m/s³] MPC_JERK_AUTO
  double acceptance_radius_m = 0.15;  // [m] a waypoint is passed within this (the NMPC's target acceptance)
  template <class V>
  void visit(V& v) {
    v("xy_cruise_mps", xy_cruise_mps, greater_than(0.0));
    v("z_vel_max_up_mps", z_vel_max_up_mps, greater_than(0.0));
    v("z_vel_max_dn_mps", z_vel_max_dn_mps, greater_than(0.0));
    v("acc_hor_mps2", acc_hor_mps2, greater_than(0.0));
    v("acc_up_mps2", acc_up_mps2, greater_than(0.0));
    v("acc_down_mps2", acc_down_mps2, greater_than(0.0));
    v("jerk_mps3", jerk_mps3, greater_than(0.0));
    v("acceptance_radius_m", acceptance_radius_m, greater_than(0.0));
  }
};

struct LandParams {
  double land_speed_mps = 0.7;     // [m/s] MPC_LAND_SPEED
  double floor_z_m = 0.0;          // [m] world height of the floor
  double landed_height_m = 0.05;   // [m] within this of the floor ...
  double landed_speed_mps = 0.15;  // [m/s] ... and slower than this ...
  double landed_time_s = 0.3;      // [s] ... for this long: landed, motors cut (LNDMC_TRIG_TIME)
  template <class V>
  void visit(V& v) {
    v("land_speed_mps", land_speed_mps, greater_than(0.0));
    v("floor_z_m", floor_z_m);
    v("landed_height_m", landed_height_m, greater_than(0.0));
    v("landed_speed_mps", landed_speed_mps, greater_than(0.0));
    v("landed_time_s", landed_time_s, at_least(0.0));
  }
};

}  // namespace vlrr::autopilot
