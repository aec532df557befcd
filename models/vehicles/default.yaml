# The paper author's lab quadrotor (UAV-VLRR; values from the author's public NMPC code).
# Load with vlrr::load_config_file<vlrr::models::VehicleParams>(path, "vehicle").
vehicle:
  mass_kg: 0.80                           # [kg]
  inertia_kgm2: [0.0056, 0.0071, 0.0121]  # [kg·m²] diag(J_x, J_y, J_z), body frame
  l_x_m: 0.12                             # [m] l_x of the paper's torque matrix
  l_y_m: 0.14                             # [m] l_y of the paper's torque matrix
  k_t_m: 0.008                            # [m] torque constant k_t
  motor_force_min_N: 0.0                  # [N] per motor
  motor_force_max_N: 5.886                # [N] per motor, 3·m·g/4
  radius_m: 0.26                          # [m] for clearance and collision checks
  gravity_mps2: 9.81                      # [m/s²] along -z (world frame is z up)
  drag_coeff_N_per_mps: [0.0, 0.0, 0.0]  # [N/(m/s)] linear drag, world x, y, z, as identified (0: the paper's model, no drag)
