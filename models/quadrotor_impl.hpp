// Template definitions for models/quadrotor.hpp. Include only to instantiate the model
// for a new scalar type (the library already instantiates double and its AutoDiff type).
#pragma once

#include "models/quadrotor.hpp"

namespace vlrr::models {

template <class S>
StateT<S> dynamics(const VehicleParams& vp, const StateT<S>& x, const InputT<S>& u) {
  const S qw = x[kQ + 0], qx = x[kQ + 1], qy = x[kQ + 2], qz = x[kQ + 3];
  const S wx = x[kW + 0], wy = x[kW + 1], wz = x[kW + 2];
  const double jx = vp.inertia_kgm2[0], jy = vp.inertia_kgm2[1], jz = vp.inertia_kgm2[2];

  const S thrust_N = u[0] + u[1] + u[2] + u[3];
  const S a = thrust_N / vp.mass_kg;  // [m/s²] specific thrust along body z

  StateT<S> xd;
  // p_W' = v_W
  xd[kP + 0] = x[kV + 0];
  xd[kP + 1] = x[kV + 1];
  xd[kP + 2] = x[kV + 2];
  // v_W' = R(q)·[0, 0, Σu]/m − g·e_z (gravity towards −z; see the header on the paper's sign).
  xd[kV + 0] = a * (2.0 * (qx * qz + qw * qy));
  xd[kV + 1] = a * (2.0 * (qy * qz - qw * qx));
  xd[kV + 2] = a * (1.0 - 2.0 * (qx * qx + qy * qy)) - vp.gravity_mps2;
  // linear drag, when modelled: v_W' −= diag(d)·v_W / m
  for (int i = 0; i < 3; ++i) {
    const double c = vp.drag_coeff_N_per_mps[static_cast<std::size_t>(i)];
    if (c > 0) xd[kV + i] -= (c / vp.mass_kg) * x[kV + i];
  }
  // q' = ½ q ⊗ (0, w_B)
  xd[kQ + 0] = 0.5 * (-qx * wx - qy * wy - qz * wz);
  xd[kQ + 1] = 0.5 * (qw * wx + qy * wz - qz * wy);
  xd[kQ + 2] = 0.5 * (qw * wy - qx * wz + qz * wx);
  xd[kQ + 3] = 0.5 * (qw * wz + qx * wy - qy * wx);
  // w_B' = J⁻¹(τ − w × J w); for diagonal J, w × J w = [(Jz−Jy) wy wz, (Jx−Jz) wz wx, (Jy−Jx) wx wy].
  const S tau_x = vp.l_y_m * (-u[0] + u[1] + u[2] - u[3]);
  const S tau_y = vp.l_x_m * (-u[0] - u[1] + u[2] + u[3]);
  const S tau_z = vp.k_t_m * (u[0] - u[1] + u[2] - u[3]);
  xd[kW + 0] = (tau_x - (jz - jy) * (wy * wz)) / jx;
  xd[kW + 1] = (tau_y - (jx - jz) * (wz * wx)) / jy;
  xd[kW + 2] = (tau_z - (jy - jx) * (wx * wy)) / jz;
  return xd;
}

template <class S>
StateT<S> rk4_step(const VehicleParams& vp, const StateT<S>& x, const InputT<S>& u, double dt_s) {
  const S h(dt_s), h2(0.5 * dt_s), h6(dt_s / 6.0);
  const StateT<S> k1 = dynamics<S>(vp, x, u);
  const StateT<S> k2 = dynamics<S>(vp, StateT<S>(x + k1 * h2), u);
  const StateT<S> k3 = dynamics<S>(vp, StateT<S>(x + k2 * h2), u);
  const StateT<S> k4 = dynamics<S>(vp, StateT<S>(x + k3 * h), u);
  return x + (k1 + k2 * S(2.0) + k3 * S(2.0) + k4) * h6;
}

}  // namespace vlrr::models
