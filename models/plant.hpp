// The plant the simulator flies: the paper's model plus what a real vehicle has and the
// NMPC's model lacks. No DDS, no scene files.
//
// Inputs : commanded motor forces u_cmd [N] held over each step(dt_s); obstacles as
//          vertical cylinders standing on the floor.
// Outputs: the 13-state x (as models/quadrotor.hpp), the motor forces [N], collision
//          count/events and the smallest clearance seen.
// Effects (each switchable in PlantParams, all on by default):
//   - linear aerodynamic drag, world frame: v_W' += −diag(d)·v_W / m   [d in N/(m/s)]
//   - first-order motor lag: T' = (u − T)/tau, motor forces are 4 extra CVODE states
//   - thrust noise: u = u_cmd + N(0, σ²) per motor, drawn once per step (std::mt19937_64)
//   - motor saturation to [motor_force_min_N, motor_force_max_N] (physical, always on)
//   - floor contact at z = 0: never below; touching down zeroes v_z; while on the floor
//     with thrust·R33 <= weight the vehicle rests (v = 0, w = 0, pose held)
//   - collisions: horizontal distance < cylinder radius + vehicle radius while z is below
//     the cylinder's height; counted once per entry, the simulation goes on.
// Determinism: the same params, seed, obstacles, x0 and command sequence give identical
// trajectories; reset() restarts the noise generator from the seed.
// step() never throws; it returns an IntegrationStatus.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "models/cvode.hpp"
#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "models/world/world.hpp"

namespace vlrr::models {

struct PlantParams {
  bool drag_enabled = true;
  std::array<double, 3> drag_coeff_N_per_mps{0.25, 0.25, 0.35};  // [N/(m/s)] world x, y, z
  bool motor_lag_enabled = true;
  double motor_time_constant_s = 0.03;  // [s]
  bool thrust_noise_enabled = true;
  double thrust_noise_std_N = 0.03;  // [N] per motor per step
  bool floor_enabled = true;         // floor at z = 0
  bool collisions_enabled = true;
  CvodeParams cvode;

  template <class V>
  void visit(V& v) {
    v("drag_enabled", drag_enabled);
    v("drag_coeff_N_per_mps", drag_coeff_N_per_mps, at_least(0.0));
    v("motor_lag_enabled", motor_lag_enabled);
    v("motor_time_constant_s", motor_time_constant_s, greater_than(0.0));
    v("thrust_noise_enabled", thrust_noise_enabled);
    v("thrust_noise_std_N", thrust_noise_std_N, at_least(0.0));
    v("floor_enabled", floor_enabled);
    v("collisions_enabled", collisions_enabled);
    v("cvode", cvode);
  }
};

struct CollisionEvent {
  double t_s = 0.0;          // [s] plant time at the first step in contact
  int obstacle = -1;         // index into the obstacle list
  Eigen::Vector3d p_W{0, 0, 0};  // [m] vehicle position then
};

class Plant {
 public:
  // Throws std::invalid_argument / std::runtime_error on unusable parameters.
  Plant(const PlantParams& params, const VehicleParams& vehicle, std::uint64_t seed);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  void set_obstacles(std::vector<world::Obstacle> obstacles);  // also clears the contact flags
  // Starts over at x0 (q normalised; z clamped to the floor if enabled) with motors at
  // m·g/4 (or at motor_forces_N); clears time, collisions and clearance; reseeds the noise.
  void reset(const State& x0);
  void reset(const State& x0, const Input& motor_forces_N);

  // Advances dt_s > 0 with u_cmd held. On failure (non-finite command, CVODE error) the
  // state is unchanged and the status says why.
  IntegrationStatus step(const Input& u_cmd_N, double dt_s);

  const State& state() const { return x_; }
  const Input& motor_forces_N() const { return motors_; }  // [N] actual, after lag
  double time_s() const { return t_s_; }
  bool on_floor() const { return on_floor_; }
  int collisions() const { return static_cast<int>(events_.size()); }
  const std::vector<CollisionEvent>& collision_events() const { return events_; }
  bool in_collision() const;  // touching any obstacle now
  // Smallest clearance [m] to any obstacle since reset (negative: penetration);
  // +infinity when there are no obstacles.
  double min_clearance_m() const { return min_clearance_m_; }
  // Clearance [m] of a position to the obstacles: horizontal gap minus both radii below
  // the top, max(that, height above the top) above it; +infinity without obstacles.
  double clearance_m(const Eigen::Vector3d& p_W) const;

  const PlantParams& params() const { return params_; }
  const VehicleParams& vehicle() const { return vehicle_; }

 private:
  struct System;
  void check_contacts();

  PlantParams params_;
  VehicleParams vehicle_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::unique_ptr<System> system_;
  std::unique_ptr<CvodeSolver> solver_;
  std::vector<world::Obstacle> obstacles_;
  std::vector<char> touching_;
  std::vector<CollisionEvent> events_;
  State x_ = hover_state();
  Input motors_ = Input::Zero();
  double t_s_ = 0.0;
  bool on_floor_ = false;
  double min_clearance_m_ = std::numeric_limits<double>::infinity();
};

// The vehicle as identified on this plant: vp with the plant's drag as its modelled drag
// (zero when the plant's drag is off). What a lab's drag identification gives, exactly.
inline VehicleParams identified_on(VehicleParams vp, const PlantParams& plant) {
  vp.drag_coeff_N_per_mps = plant.drag_enabled ? plant.drag_coeff_N_per_mps : std::array<double, 3>{0.0, 0.0, 0.0};
  return vp;
}

}  // namespace vlrr::models
