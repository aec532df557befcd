// The quadrotor's physical parameters (no DDS in here).
//
// Inputs : a YAML map (section "vehicle" by convention), see models/vehicles/default.yaml.
// Outputs: VehicleParams with every field in SI units.
// Invariants after loading: masses, inertias, arms and g strictly positive; motor forces
//   0 <= min < max and max > m·g/4 (so the vehicle can hover with margin).
//
// Defaults are the paper author's lab quadrotor (from the author's public NMPC code).
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "models/world/world.hpp"
#include "participants/lib/base/config.hpp"

namespace vlrr::models {

// The arena (geofence) box as configured, one key for every participant that reads it:
//   arena: {min_m: [x, y, z], max_m: [x, y, z]}   # [m] world frame
// under `node:` for the controllers (the plan's arena) and under `safety:` for the monitor
// (its geofence). `vlrr mission run` writes both from the scene's arena.
struct ArenaParams {
  std::array<double, 3> min_m{-2.5, -2.5, 0.0};  // [m] world; the vehicle's disc stays inside horizontally
  std::array<double, 3> max_m{2.5, 2.5, 3.0};    // [m] world

  world::ArenaBox box() const { return world::arena_box(min_m, max_m); }
  static ArenaParams of(const world::ArenaBox& b) {
    ArenaParams a;
    for (int i = 0; i < 3; ++i) {
      a.min_m[static_cast<std::size_t>(i)] = b.min_W[i];
      a.max_m[static_cast<std::size_t>(i)] = b.max_W[i];
    }
    return a;
  }
  template <class V>
  void visit(V& v) {
    v("min_m", min_m);
    v("max_m", max_m);
  }
  void validate(const ConfigPath& at) const {
    for (std::size_t i = 0; i < 3; ++i)
      if (!(min_m[i] < max_m[i])) at.child("min_m").fail("must be below max_m on every axis");
  }
};

struct VehicleParams {
  double mass_kg = 0.80;                                  // [kg] m
  std::array<double, 3> inertia_kgm2{0.0056, 0.0071, 0.0121};  // [kg·m²] diag(J_x, J_y, J_z), body frame
  double l_x_m = 0.12;                                    // [m] arm in the torque matrix's l_x entries
  double l_y_m = 0.14;                                    // [m] arm in the torque matrix's l_y entries
  double k_t_m = 0.008;                                   // [m] yaw torque per newton of motor force; its sign
                                                          //     is the rotors' spin: + u1 and u3 clockwise seen
                                                          //     from above, u2 and u4 counter-clockwise; − the
                                                          //     other way (PX4's quad-X with the model's order)
  double motor_force_min_N = 0.0;                         // [N] per motor
  double motor_force_max_N = 3.0 * 0.80 * 9.81 / 4.0;     // [N] per motor; default 3·m·g/4 = 5.886
  double radius_m = 0.26;                                 // [m] vehicle radius (for clearance/collision)
  double gravity_mps2 = 9.81;                             // [m/s²] g, acting along -z of the world frame
  // [N/(m/s)] linear aerodynamic drag as the controllers model it, world x, y, z:
  // v_W' −= diag(d)·v_W / m. Zero is the paper's model (no drag). A lab identifies it from a
  // flight log; the simulator's plant has its own truth (models::PlantParams).
  std::array<double, 3> drag_coeff_N_per_mps{0.0, 0.0, 0.0};

  template <class V>
  void visit(V& v) {
    v("mass_kg", mass_kg, greater_than(0.0));
    v("inertia_kgm2", inertia_kgm2, greater_than(0.0));
    v("l_x_m", l_x_m, greater_than(0.0));
    v("l_y_m", l_y_m, greater_than(0.0));
    v("k_t_m", k_t_m);
    v("motor_force_min_N", motor_force_min_N, at_least(0.0));
    v("motor_force_max_N", motor_force_max_N, greater_than(0.0));
    v("radius_m", radius_m, greater_than(0.0));
    v("gravity_mps2", gravity_mps2, greater_than(0.0));
    v("drag_coeff_N_per_mps", drag_coeff_N_per_mps, at_least(0.0));
  }
  // Cross-field checks: min < max, max > m·g/4 (hover feasible), min < m·g/4.
  void validate(const ConfigPath& at) const;

  double hover_force_N() const { return mass_kg * gravity_mps2 / 4.0; }  // [N] per motor at hover
  double weight_N() const { return mass_kg * gravity_mps2; }             // [N]
  // [1/s] the drag's velocity damping d_i / m, and whether any is modelled.
  Eigen::Vector3d drag_rate() const {
    return Eigen::Vector3d(drag_coeff_N_per_mps[0], drag_coeff_N_per_mps[1], drag_coeff_N_per_mps[2]) / mass_kg;
  }
  bool has_drag() const { return drag_coeff_N_per_mps[0] > 0 || drag_coeff_N_per_mps[1] > 0 || drag_coeff_N_per_mps[2] > 0; }
  // The paper's torque matrix: tau_B = torque_matrix() · u, rows (tau_x, tau_y, tau_z) [N·m].
  Eigen::Matrix<double, 3, 4> torque_matrix() const;
};

// Loads the "vehicle" section of a YAML file (absent section: defaults). Throws ConfigError.
VehicleParams load_vehicle_params(const std::string& path, const std::string& section = "vehicle");

}  // namespace vlrr::models
