// The world the vehicle flies in, defined once: the obstacles (vertical cylinders on the
// floor), the arena box, the keep-out radius and the clearance. The scene loader, the
// plant, the safety monitor's rules, the OCP, the autopilot's planner, the mission
// results, the plots and the markers all measure with these functions, so that the NMPC
// and the monitor agree on the geometry exactly; only their margins differ, and a margin
// is always an argument, never a default.
//
// Frames and units: world frame W (x, y horizontal, z up, origin at the arena centre),
// metres. Eigen only: no config, no DDS.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace vlrr::world {

// A vertical cylinder standing on the floor (z from 0 to height_m): a tripod stand's keep-out.
struct Obstacle {
  double x_m = 0.0;        // [m] world, axis
  double y_m = 0.0;        // [m] world, axis
  double radius_m = 0.10;  // [m] the obstacle's own radius (without the vehicle's)
  double height_m = 1.8;   // [m] top above the floor
};

// The arena (geofence) box, world frame.
struct ArenaBox {
  Eigen::Vector3d min_W{-2.5, -2.5, 0.0};  // [m]
  Eigen::Vector3d max_W{2.5, 2.5, 3.0};    // [m]
};

// The box from two corners given as {x, y, z} arrays (config files).
inline ArenaBox arena_box(const std::array<double, 3>& min_W, const std::array<double, 3>& max_W) {
  return {Eigen::Vector3d(min_W[0], min_W[1], min_W[2]), Eigen::Vector3d(max_W[0], max_W[1], max_W[2])};
}

// Distance from the obstacle's axis to p_W, in the horizontal plane [m].
double horizontal_distance_m(const Obstacle& o, const Eigen::Vector3d& p_W);

// The radius the vehicle's centre keeps from the axis: obstacle + vehicle + margin [m],
// summed in that order (the callers' values, bit for bit).
inline double keep_out_radius_m(const Obstacle& o, double vehicle_radius_m, double margin_m) {
  return o.radius_m + vehicle_radius_m + margin_m;
}

// Clearance between the vehicle (a sphere of vehicle_radius_m about p_W) and the obstacle:
// below the top (z < height) the horizontal gap, distance to the axis less keep_out_radius_m
// with no margin; at or above the top the larger of that gap and the height above the top.
// Negative: in contact.
double clearance_m(const Obstacle& o, const Eigen::Vector3d& p_W, double vehicle_radius_m);
// The smallest over all obstacles; +infinity without any.
double clearance_m(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& p_W, double vehicle_radius_m);

// Horizontal distance from c_W to the segment a_W..b_W (2-D, world x-y) [m].
double segment_point_distance_m(const Eigen::Vector2d& a_W, const Eigen::Vector2d& b_W, const Eigen::Vector2d& c_W);

// Whether the straight path a_W..b_W comes within keep_out_radius_m(o, vehicle, margin) of the
// axis, unless both ends are at or above the top plus the margin (strict inside).
bool segment_in_keep_out(const Obstacle& o, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W,
                         double vehicle_radius_m, double margin_m);

// How the safety monitor brakes a vehicle it vetoes, as a distance bound: the proposal is
// held `reaction_s` (the monitor's rollout hold), the fallback turns the thrust round in
// `turn_s` (its 500°/s rate limit; with it the monitor certifies 98-100 % of the stoppable
// plans of scenes 1 and 2, vlrr plan --stoppable --certify), the deceleration ramps up at
// `jerk_mps3` to `accel_mps2`, then stays there. The speed is carried on undiminished
// through the hold and the turn (the acceleration at the start is not in the bound). The
// defaults are the monitor's (SafetyParams brake_acc_mps2, brake_jerk_mps3, rollout_hold_s;
// its fallback's rate limit, emergency_pilot_params).
struct BrakeModel {
  double accel_mps2 = 12.0;  // [m/s²]
  double jerk_mps3 = 200.0;  // [m/s³]
  double reaction_s = 0.05;  // [s]
  double turn_s = 0.12;      // [s]
  // The hold, the turn and half the jerk ramp [s]: the time the speed is carried on
  // undiminished in the bound below.
  double lead_s() const { return reaction_s + turn_s + accel_mps2 / (2.0 * jerk_mps3); }
  // An upper bound of the distance to a stop from `speed_mps` [m]: speed·lead + speed²/(2a).
  // (Hold and turn, then deceleration j·t up to a, then a: the distance is exactly that less
  // a³/(24 j²) once the ramp completes, and less still when the vehicle stops within it.)
  double stop_distance_m(double speed_mps) const {
    return speed_mps * lead_s() + speed_mps * speed_mps / (2.0 * accel_mps2);
  }
};

// Contact as the simulator counts a collision: inside the keep-out radius (no margin) and
// below the top, both strict.
bool in_contact(const Obstacle& o, const Eigen::Vector3d& p_W, double vehicle_radius_m);

}  // namespace vlrr::world
