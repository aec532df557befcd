// double instantiation of the model, and its exact first and second derivatives.
//
// Jacobians: forward tangent propagation through the four RK4 stages,
//   Y_1 = x, Y_2 = x + h/2 k_1, Y_3 = x + h/2 k_2, Y_4 = x + h k_3,  k_i = f(Y_i, u),
//   dk_i = A(Y_i, u) dY_i + B(Y_i, u) [0 I],  dx⁺ = [I 0] + h/6 (dk_1 + 2 dk_2 + 2 dk_3 + dk_4),
// with A·M applied block by block (A is sparse). Products are coefficient-based
// (lazyProduct): at these sizes Eigen's blocked GEMM path is slower and slow to compile.
// Measured (bench-models): analytic 1.5-1.9 µs vs Eigen AutoDiff 2.2-2.7 µs per call, so
// rk4_jacobians is the analytic one. Hessian: second-order adjoint,
//   ∇²(λᵀ x⁺) = Σ_i Z_iᵀ ∇²_(y,u)(k̄_iᵀ f)(Y_i, u) Z_i,  Z_i = ∂(Y_i, u)/∂(x, u),
// where k̄_i is the adjoint of k_i (k̄_4 = h/6 λ, k̄_3 = h/3 λ + h A_4ᵀ k̄_4, ...). Only f's
// thrust-rotation, quaternion-rate and gyroscopic terms are nonlinear, so ∇²(μᵀ f) lives
// on the coordinates (q, w, u).
#include "models/quadrotor_impl.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace vlrr::models {

template State dynamics<double>(const VehicleParams&, const State&, const Input&);
template State rk4_step<double>(const VehicleParams&, const State&, const Input&, double);

State dynamics(const VehicleParams& vp, const State& x, const Input& u) { return dynamics<double>(vp, x, u); }

State rk4_step(const VehicleParams& vp, const State& x, const Input& u, double dt_s) {
  return rk4_step<double>(vp, x, u, dt_s);
}

namespace {

using Tangent = Eigen::Matrix<double, kNx, kNz, Eigen::RowMajor>;  // ∂(state-sized)/∂(x, u); row blocks contiguous

// The nonzero blocks of A = ∂f/∂x and B = ∂f/∂u at one point.
struct LocalJacobian {
  Eigen::Matrix<double, 3, 4> dv_dq;
  Eigen::Vector3d dv_du;  // identical for the four motors
  Eigen::Vector3d dv_dv;  // −d/m: the drag (diagonal; zero without drag)
  Eigen::Matrix4d dq_dq;
  Eigen::Matrix<double, 4, 3> dq_dw;
  Eigen::Matrix3d dw_dw;
  Eigen::Matrix<double, 3, 4> dw_du;
};

void local_jacobian(const VehicleParams& vp, const State& y, const Input& u, LocalJacobian& L) {
  const double qw = y[kQ + 0], qx = y[kQ + 1], qy = y[kQ + 2], qz = y[kQ + 3];
  const double wx = y[kW + 0], wy = y[kW + 1], wz = y[kW + 2];
  const double jx = vp.inertia_kgm2[0], jy = vp.inertia_kgm2[1], jz = vp.inertia_kgm2[2];
  const double inv_m = 1.0 / vp.mass_kg;
  const double a = u.sum() * inv_m;

  // v' = a · c(q), c = [2(xz + wy), 2(yz − wx), 1 − 2(x² + y²)]
  L.dv_dq << 2 * qy, 2 * qz, 2 * qw, 2 * qx,  //
      -2 * qx, -2 * qw, 2 * qz, 2 * qy,       //
      0, -4 * qx, -4 * qy, 0;
  L.dv_dq *= a;
  L.dv_du << 2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy);
  L.dv_du *= inv_m;
  L.dv_dv = -vp.drag_rate();

  // q' = ½ Ω(w) q = ½ M(q) w
  L.dq_dq << 0, -wx, -wy, -wz,  //
      wx, 0, wz, -wy,           //
      wy, -wz, 0, wx,           //
      wz, wy, -wx, 0;
  L.dq_dq *= 0.5;
  L.dq_dw << -qx, -qy, -qz,  //
      qw, -qz, qy,           //
      qz, qw, -qx,           //
      -qy, qx, qw;
  L.dq_dw *= 0.5;

  // w' = J⁻¹(τ − w × J w)
  const double cx = (jz - jy) / jx, cy = (jx - jz) / jy, cz = (jy - jx) / jz;
  L.dw_dw << 0, -cx * wz, -cx * wy,  //
      -cy * wz, 0, -cy * wx,         //
      -cz * wy, -cz * wx, 0;
  L.dw_du = vp.torque_matrix();
  L.dw_du.row(0) /= jx;
  L.dw_du.row(1) /= jy;
  L.dw_du.row(2) /= jz;
}

// dK = A·dY + B·[0 I]
void apply_tangent(const LocalJacobian& L, const Tangent& dY, Tangent& dK) {
  dK.middleRows<3>(kP) = dY.middleRows<3>(kV);
  dK.middleRows<3>(kV).noalias() = L.dv_dq.lazyProduct(dY.middleRows<4>(kQ));
  if (!L.dv_dv.isZero()) dK.middleRows<3>(kV) += L.dv_dv.asDiagonal() * dY.middleRows<3>(kV);
  dK.block<3, kNu>(kV, kNx).colwise() += L.dv_du;
  dK.middleRows<4>(kQ).noalias() = L.dq_dq.lazyProduct(dY.middleRows<4>(kQ));
  dK.middleRows<4>(kQ).noalias() += L.dq_dw.lazyProduct(dY.middleRows<3>(kW));
  dK.middleRows<3>(kW).noalias() = L.dw_dw.lazyProduct(dY.middleRows<3>(kW));
  dK.block<3, kNu>(kW, kNx) += L.dw_du;
}

// dK = [A B] (the tangent of a stage whose point is x itself)
void stage_one_tangent(const LocalJacobian& L, Tangent& dK) {
  dK.setZero();
  dK.block<3, 3>(kP, kV).setIdentity();
  dK.block<3, 4>(kV, kQ) = L.dv_dq;
  dK.block<3, 3>(kV, kV).diagonal() = L.dv_dv;
  dK.block<3, kNu>(kV, kNx).colwise() = L.dv_du;
  dK.block<4, 4>(kQ, kQ) = L.dq_dq;
  dK.block<4, 3>(kQ, kW) = L.dq_dw;
  dK.block<3, 3>(kW, kW) = L.dw_dw;
  dK.block<3, kNu>(kW, kNx) = L.dw_du;
}

// Aᵀ μ
State apply_adjoint(const LocalJacobian& L, const State& mu) {
  State r;
  r.segment<3>(kP).setZero();
  r.segment<3>(kV) = mu.segment<3>(kP) + L.dv_dv.cwiseProduct(mu.segment<3>(kV));
  r.segment<4>(kQ).noalias() = L.dv_dq.transpose() * mu.segment<3>(kV);
  r.segment<4>(kQ).noalias() += L.dq_dq.transpose() * mu.segment<4>(kQ);
  r.segment<3>(kW).noalias() = L.dq_dw.transpose() * mu.segment<4>(kQ);
  r.segment<3>(kW).noalias() += L.dw_dw.transpose() * mu.segment<3>(kW);
  return r;
}

// ∇²_(y,u)(μᵀ f(y, u)): nonzero only on (q, w, u). Returned as the 7×7 block on (q, w)
// and the q-u block, whose four columns are equal (f depends on u only through Σu and τ,
// and τ enters linearly), as one 4-vector g; the u-u and w-u blocks are zero.
using Hess7 = Eigen::Matrix<double, 7, 7>;
void local_hessian(const VehicleParams& vp, const State& y, const Input& u, const State& mu, Hess7& Hs,
                   Eigen::Vector4d& g) {
  const double qw = y[kQ + 0], qx = y[kQ + 1], qy = y[kQ + 2], qz = y[kQ + 3];
  const double jx = vp.inertia_kgm2[0], jy = vp.inertia_kgm2[1], jz = vp.inertia_kgm2[2];
  const double inv_m = 1.0 / vp.mass_kg;
  const double a = u.sum() * inv_m;
  const double m0 = mu[kV + 0], m1 = mu[kV + 1], m2 = mu[kV + 2];
  const double pw = mu[kQ + 0], px = mu[kQ + 1], py = mu[kQ + 2], pz = mu[kQ + 3];
  const double n0 = mu[kW + 0] / jx, n1 = mu[kW + 1] / jy, n2 = mu[kW + 2] / jz;

  Hs.setZero();
  // thrust rotation: a · μ_vᵀ c(q); second derivatives in q ...
  Hs(0, 1) = Hs(1, 0) = -2 * m1 * a;
  Hs(0, 2) = Hs(2, 0) = 2 * m0 * a;
  Hs(1, 1) = -4 * m2 * a;
  Hs(1, 3) = Hs(3, 1) = 2 * m0 * a;
  Hs(2, 2) = -4 * m2 * a;
  Hs(2, 3) = Hs(3, 2) = 2 * m1 * a;
  // ... and mixed q-u (a is linear in each u_i): ∂²/∂q∂u_i = ∇_q(μ_vᵀ c) / m
  g << 2 * m0 * qy - 2 * m1 * qx, 2 * m0 * qz - 2 * m1 * qw - 4 * m2 * qx, 2 * m0 * qw + 2 * m1 * qz - 4 * m2 * qy,
      2 * m0 * qx + 2 * m1 * qy;
  g *= inv_m;
  // quaternion rate ½ μ_qᵀ M(q) w: bilinear in (q, w)
  Eigen::Matrix<double, 4, 3> C;
  C << px, py, pz,  //
      -pw, pz, -py,  //
      -pz, -pw, px,  //
      py, -px, -pw;
  C *= 0.5;
  Hs.block<4, 3>(0, 4) = C;
  Hs.block<3, 4>(4, 0) = C.transpose();
  // gyroscopic −μ_wᵀ J⁻¹ (w × J w): quadratic in w
  Hs(4, 5) = Hs(5, 4) = -n2 * (jy - jx);
  Hs(4, 6) = Hs(6, 4) = -n1 * (jx - jz);
  Hs(5, 6) = Hs(6, 5) = -n0 * (jz - jy);
}

struct Rk4Trace {
  State y[4], k[4];
  Tangent dY[4], dK[4];
  LocalJacobian L[4];
};

// Forward pass: stage points, stage slopes and their tangents; returns x⁺ and ∂x⁺/∂(x,u).
void rk4_forward(const VehicleParams& vp, const State& x, const Input& u, double h, Rk4Trace& t, State& x_next,
                 Tangent& dx_next) {
  const double c[4] = {0.0, 0.5 * h, 0.5 * h, h};
  Tangent I0 = Tangent::Zero();
  I0.leftCols<kNx>().setIdentity();
  for (int i = 0; i < 4; ++i) {
    if (i == 0) {
      t.y[0] = x;
      t.dY[0] = I0;
    } else {
      t.y[i] = x + c[i] * t.k[i - 1];
      t.dY[i] = I0 + c[i] * t.dK[i - 1];
    }
    t.k[i] = dynamics<double>(vp, t.y[i], u);
    local_jacobian(vp, t.y[i], u, t.L[i]);
    if (i == 0)
      stage_one_tangent(t.L[0], t.dK[0]);  // dY_1 = [I 0]: dK_1 = [A_1 B_1]
    else
      apply_tangent(t.L[i], t.dY[i], t.dK[i]);
  }
  const double h6 = h / 6.0;
  x_next = x + h6 * (t.k[0] + 2.0 * t.k[1] + 2.0 * t.k[2] + t.k[3]);
  dx_next = I0 + h6 * (t.dK[0] + 2.0 * t.dK[1] + 2.0 * t.dK[2] + t.dK[3]);
}

void rk4_hessian_from_trace(const VehicleParams& vp, const Input& u, double h, const Rk4Trace& t,
                            const Costate& lambda, Hessian& H) {
  // Adjoints of the stage slopes.
  State kbar[4];
  kbar[3] = (h / 6.0) * lambda;
  kbar[2] = (h / 3.0) * lambda + h * apply_adjoint(t.L[3], kbar[3]);
  kbar[1] = (h / 3.0) * lambda + (0.5 * h) * apply_adjoint(t.L[2], kbar[2]);
  kbar[0] = (h / 6.0) * lambda + (0.5 * h) * apply_adjoint(t.L[1], kbar[1]);

  // With Z_i = [D; E], D = ∂(q, w)/∂(x, u) of stage i, E = [0 I]:
  //   Z_iᵀ Hs Z_i = Dᵀ H7 D + (Dqᵀ g) placed in the u columns + its transpose in the u rows.
  // Row-major accumulators: each product row is a combination of contiguous rows.
  Eigen::Matrix<double, kNz, kNz, Eigen::RowMajor> Hr = Eigen::Matrix<double, kNz, kNz, Eigen::RowMajor>::Zero();
  Hess7 H7;
  Eigen::Vector4d g;
  Eigen::Matrix<double, 7, kNz, Eigen::RowMajor> HD;
  Eigen::Matrix<double, kNz, 1> G = Eigen::Matrix<double, kNz, 1>::Zero();
  for (int i = 0; i < 4; ++i) {
    local_hessian(vp, t.y[i], u, kbar[i], H7, g);
    const auto D = t.dY[i].middleRows<7>(kQ);
    HD.noalias() = H7.lazyProduct(D);
    Hr.noalias() += D.transpose().lazyProduct(HD);
    G.noalias() += t.dY[i].middleRows<4>(kQ).transpose().lazyProduct(g);
  }
  Hr.rightCols<kNu>().colwise() += G;
  Hr.bottomRows<kNu>().rowwise() += G.transpose();
  H = 0.5 * (Hr + Hr.transpose());
}

}  // namespace

void dynamics_jacobians(const VehicleParams& vp, const State& x, const Input& u, StateJacobian& A, InputJacobian& B) {
  LocalJacobian L;
  local_jacobian(vp, x, u, L);
  A.setZero();
  B.setZero();
  A.block<3, 3>(kP, kV).setIdentity();
  A.block<3, 4>(kV, kQ) = L.dv_dq;
  A.block<3, 3>(kV, kV).diagonal() = L.dv_dv;
  A.block<4, 4>(kQ, kQ) = L.dq_dq;
  A.block<4, 3>(kQ, kW) = L.dq_dw;
  A.block<3, 3>(kW, kW) = L.dw_dw;
  B.block<3, 4>(kV, 0).colwise() = L.dv_du;
  B.block<3, 4>(kW, 0) = L.dw_du;
}

void rk4_jacobians(const VehicleParams& vp, const State& x, const Input& u, double dt_s, StateJacobian& A,
                   InputJacobian& B) {
  Rk4Trace t;
  State x_next;
  Tangent d;
  rk4_forward(vp, x, u, dt_s, t, x_next, d);
  A = d.leftCols<kNx>();
  B = d.rightCols<kNu>();
}

void rk4_hessian(const VehicleParams& vp, const State& x, const Input& u, double dt_s, const Costate& lambda,
                 Hessian& H) {
  Rk4Trace t;
  State x_next;
  Tangent d;
  rk4_forward(vp, x, u, dt_s, t, x_next, d);
  rk4_hessian_from_trace(vp, u, dt_s, t, lambda, H);
}

void rk4_derivatives(const VehicleParams& vp, const State& x, const Input& u, double dt_s, const Costate& lambda,
                     State& x_next, StateJacobian& A, InputJacobian& B, Hessian& H) {
  Rk4Trace t;
  Tangent d;
  rk4_forward(vp, x, u, dt_s, t, x_next, d);
  A = d.leftCols<kNx>();
  B = d.rightCols<kNu>();
  rk4_hessian_from_trace(vp, u, dt_s, t, lambda, H);
}

Input hover_input(const VehicleParams& vp) { return Input::Constant(vp.hover_force_N()); }

State hover_state(const Eigen::Vector3d& p_W) {
  State x = State::Zero();
  x.segment<3>(kP) = p_W;
  x[kQ] = 1.0;
  return x;
}

void normalize_quaternion(State& x) {
  const double n = x.segment<4>(kQ).norm();
  if (n > 0.0 && std::isfinite(n)) {
    x.segment<4>(kQ) /= n;
  } else {
    x.segment<4>(kQ) << 1.0, 0.0, 0.0, 0.0;
  }
}

double attitude_error_rad(const Eigen::Vector4d& q_a, const Eigen::Vector4d& q_b) {
  const Eigen::Vector4d a = q_a.normalized(), b = q_b.normalized();
  // q_a⁻¹ ⊗ q_b for unit quaternions
  const Eigen::Vector3d av = a.tail<3>(), bv = b.tail<3>();
  const double w = a[0] * b[0] + av.dot(bv);
  const Eigen::Vector3d v = a[0] * bv - b[0] * av - av.cross(bv);
  return 2.0 * std::atan2(v.norm(), std::abs(w));
}

}  // namespace vlrr::models
