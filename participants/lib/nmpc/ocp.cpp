// OCP of ocp.hpp as an Ipopt TNLP, and the warm-started solver around it.
//
// Hessian choice (measured with bench-nmpc and the scene-1 closed loop, see the note in
// the report of issue 4 and SolverParams::hessian): the exact Lagrangian Hessian
// (rk4_hessian contracted with the dynamics multipliers) is the default. Gauss-Newton
// (cost and keep-out curvature only) and Ipopt's limited-memory BFGS both make each
// iteration slightly cheaper but need more iterations from the same warm start; the
// figures are in bench_nmpc's comparison.
//
// Linear solver (SolverParams::linear_solver): "ldl", the in-house LDLᵀ of kkt_ldl.hpp
// through Ipopt's MA27 interface, is the default: with MUMPS three quarters of a warm solve
// went into MUMPS (its symbolic analysis is redone on every ReOptimizeTNLP); the scene-1
// paper flight takes 2.5× less CPU with it, same iterations and flights (bench-nmpc's
// paper vs paper_mumps, and kkt_ldl_test's MUMPS comparison).
#include "participants/lib/nmpc/ocp.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <time.h>

#include <Eigen/Geometry>

#include "models/cvode.hpp"
#include "participants/lib/ldl/kkt_ldl.hpp"
#include "participants/lib/nmpc/ocp_nlp.hpp"

namespace vlrr::nmpc {

using models::kNu;
using models::kNx;
using models::kP;
using models::kQ;
using models::kV;
using models::kW;

namespace {

constexpr double kInf = 1e19;  // Ipopt's default nlp_upper_bound_inf is 1e19

// Structural sparsity of [A B] (13×17) and of ∇²(λᵀ rk4) (17×17), probed at generic points.
struct ModelPattern {
  std::array<std::array<bool, models::kNz>, kNx> ab{};
  std::array<std::array<bool, models::kNz>, models::kNz> h{};
};

const ModelPattern& model_pattern(const models::VehicleParams& vp, double dt) {
  static thread_local ModelPattern pattern;
  static thread_local bool done = false;
  static thread_local double done_dt = -1.0;
  // Every vehicle parameter the model's entries depend on: a zero (k_t, a drag, equal
  // inertias) can make an entry vanish at the probes, so a pattern is kept for one vehicle.
  using Key = std::array<double, 11>;
  const Key key{vp.mass_kg, vp.inertia_kgm2[0], vp.inertia_kgm2[1], vp.inertia_kgm2[2], vp.l_x_m, vp.l_y_m,
                vp.k_t_m, vp.drag_coeff_N_per_mps[0], vp.drag_coeff_N_per_mps[1], vp.drag_coeff_N_per_mps[2],
                vp.gravity_mps2};
  static thread_local Key done_key{};
  if (done && done_dt == dt && done_key == key) return pattern;
  done_key = key;
  pattern = ModelPattern{};
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int probe = 0; probe < 3; ++probe) {
    models::State x;
    for (int i = 0; i < kNx; ++i) x[i] = uni(rng);
    models::normalize_quaternion(x);
    models::Input u;
    for (int i = 0; i < kNu; ++i) u[i] = vp.hover_force_N() * (1.0 + 0.5 * uni(rng));
    models::Costate lam;
    for (int i = 0; i < kNx; ++i) lam[i] = uni(rng);
    models::StateJacobian A;
    models::InputJacobian B;
    models::Hessian H;
    models::State xn;
    models::rk4_derivatives(vp, x, u, dt, lam, xn, A, B, H);
    for (int r = 0; r < kNx; ++r) {
      for (int c = 0; c < kNx; ++c) pattern.ab[r][c] = pattern.ab[r][c] || A(r, c) != 0.0;
      for (int c = 0; c < kNu; ++c) pattern.ab[r][kNx + c] = pattern.ab[r][kNx + c] || B(r, c) != 0.0;
    }
    for (int r = 0; r < models::kNz; ++r)
      for (int c = 0; c < models::kNz; ++c) pattern.h[r][c] = pattern.h[r][c] || H(r, c) != 0.0;
  }
  done = true;
  done_dt = dt;
  return pattern;
}

const char* ipopt_status_text(int s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible problem detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search direction too small";
    case Ipopt::Diverging_Iterates: return "diverging iterates";
    case Ipopt::User_Requested_Stop: return "user requested stop";
    case Ipopt::Feasible_Point_Found: return "feasible point found";
    case Ipopt::Maximum_Iterations_Exceeded: return "iteration cap";
    case Ipopt::Restoration_Failed: return "restoration failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "cpu-time cap";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "not enough degrees of freedom";
    case Ipopt::Invalid_Problem_Definition: return "invalid problem definition";
    case Ipopt::Invalid_Option: return "invalid option";
    case Ipopt::Invalid_Number_Detected: return "invalid number detected";
    default: return "ipopt error";
  }
}

}  // namespace

Reference Reference::hover_at(const Eigen::Vector3d& p_W, int N) {
  Reference r;
  r.p_W.assign(static_cast<std::size_t>(N + 1), p_W);
  r.position_scale.assign(static_cast<std::size_t>(N + 1), 1.0);
  r.velocity_scale.assign(static_cast<std::size_t>(N + 1), 1.0);
  return r;
}

// ---------------------------------------------------------------------------------------
// OcpNlp

OcpNlp::OcpNlp(const OcpParams& ocp, const SolverParams& solver, const models::VehicleParams& vehicle)
    : ocp_(ocp), solver_(solver), vp_(vehicle) {
  u_hover_ = models::hover_input(vp_);
  configure(OcpWorld{});
}

void OcpNlp::configure(const OcpWorld& world) {
  N_ = ocp_.N;
  equality_x0_ = solver_.initial_state == "equality";
  hess_exact_ = solver_.hessian == "exact";
  hess_none_ = solver_.hessian == "limited_memory";
  ko_first_ = std::min(ocp_.keep_out_first_node, N_);
  chord_c2_ = std::pow(ocp_.keep_out_chord_factor * ocp_.dt_s, 2);

  obstacles_.clear();
  for (const auto& o : world.obstacles) {
    const double r = world::keep_out_radius_m(o, vp_.radius_m, ocp_.keep_out_margin_m);
    obstacles_.push_back({o.x_m, o.y_m, r * r});
  }
  const double shrink = vp_.radius_m + ocp_.arena_margin_m;
  p_lo_ = world.arena.min_W + Eigen::Vector3d(shrink, shrink, 0.0);
  p_hi_ = world.arena.max_W - Eigen::Vector3d(shrink, shrink, shrink);
  p_lo_.z() = std::max(world.arena.min_W.z(), ocp_.min_altitude_m);
  floor_z_ = world.arena.min_W.z();
  for (int i = 0; i < 3; ++i)
    if (p_lo_[i] > p_hi_[i]) p_lo_[i] = p_hi_[i] = 0.5 * (world.arena.min_W[i] + world.arena.max_W[i]);

  n_ = kStage * N_ + kNx;
  row_dyn0_ = equality_x0_ ? kNx : 0;
  row_ko0_ = row_dyn0_ + kNx * N_;
  const int n_ko = ocp_.keep_out ? static_cast<int>(obstacles_.size()) * (N_ - ko_first_ + 1) : 0;
  m_ = row_ko0_ + n_ko;

  // Sparsity.
  const ModelPattern& mp = model_pattern(vp_, ocp_.dt_s);
  ab_.clear();
  for (int r = 0; r < kNx; ++r)
    for (int c = 0; c < kStage; ++c)
      if (mp.ab[r][c]) ab_.push_back({r, c});
  hs_.clear();
  for (auto& row : hs_at_) row.fill(-1);
  for (int r = 0; r < kStage; ++r)
    for (int c = 0; c <= r; ++c) {
      const bool model = hess_exact_ && (mp.h[r][c] || mp.h[c][r]);
      const bool cost = r == c || (r == kP + 1 && c == kP);  // diagonal Q, R; (p_x, p_y) obstacle block
      if (model || cost) {
        hs_at_[r][c] = static_cast<int>(hs_.size());
        hs_.push_back({r, c});
      }
    }
  ht_.clear();
  for (auto& row : ht_at_) row.fill(-1);
  for (int r = 0; r < kNx; ++r)
    for (int c = 0; c <= r; ++c)
      if (r == c || (r == kP + 1 && c == kP)) {
        ht_at_[r][c] = static_cast<int>(ht_.size());
        ht_.push_back({r, c});
      }
  jac_dyn0_ = equality_x0_ ? kNx : 0;
  jac_ko0_ = jac_dyn0_ + N_ * (static_cast<int>(ab_.size()) + kNx);
  nnz_jac_ = jac_ko0_ + (chord_c2_ > 0 ? 4 : 2) * n_ko;
  nnz_h_ = hess_none_ ? 0 : N_ * static_cast<int>(hs_.size()) + static_cast<int>(ht_.size());

  if (static_cast<int>(ref_.p_W.size()) != N_ + 1) ref_ = Reference::hover_at(x_meas_.segment<3>(kP), N_);
  auto size = [](std::vector<double>& v, int len) { v.assign(static_cast<std::size_t>(len), 0.0); };
  size(z_init_, n_);
  size(zl_init_, n_);
  size(zu_init_, n_);
  size(lam_init_, m_);
  size(z_sol_, n_);
  size(zl_sol_, n_);
  size(zu_sol_, n_);
  size(lam_sol_, m_);
  size(xl_, n_);
  size(xu_, n_);
  size(gl_, m_);
  size(gu_, m_);
  have_duals_ = false;
  finalized_ = false;
}

void OcpNlp::set_reference(const Reference& ref) {
  const std::size_t len = static_cast<std::size_t>(N_ + 1);
  for (std::size_t k = 0; k < len; ++k) {
    ref_.p_W[k] = k < ref.p_W.size() ? ref.p_W[k] : (ref.p_W.empty() ? ref_.p_W[k] : ref.p_W.back());
    ref_.position_scale[k] = k < ref.position_scale.size() ? ref.position_scale[k] : 1.0;
    ref_.velocity_scale[k] = k < ref.velocity_scale.size() ? ref.velocity_scale[k] : 1.0;
  }
  // Full references: sized once (no allocation after the first tracking solve).
  auto copy = [](auto& to, const auto& from, std::size_t n) {
    if (from.empty()) {
      to.clear();
      return;
    }
    to.resize(n);
    for (std::size_t k = 0; k < n; ++k) to[k] = from[std::min(k, from.size() - 1)];
  };
  copy(ref_.x, ref.x, len);
  copy(ref_.u, ref.u, len - 1);
}

void OcpNlp::node_weights(int k, std::array<double, kNx>& w) const {
  const double f = k == N_ ? ocp_.terminal_factor : 1.0;
  const double qp = f * ocp_.q_position * ref_.position_scale[static_cast<std::size_t>(k)];
  const double qv = f * ocp_.q_velocity * ref_.velocity_scale[static_cast<std::size_t>(k)];
  for (int i = 0; i < 3; ++i) {
    w[kP + i] = qp;
    w[kV + i] = qv;
    w[kW + i] = f * ocp_.q_rate;
  }
  for (int i = 0; i < 4; ++i) w[kQ + i] = f * ocp_.q_attitude;
}

double OcpNlp::node_cost(int k, const double* xk, double* grad) const {
  std::array<double, kNx> w;
  node_weights(k, w);
  const Eigen::Vector3d& pr = ref_.p_W[static_cast<std::size_t>(k)];
  const models::State* xr = ref_.x.empty() ? nullptr : &ref_.x[static_cast<std::size_t>(k)];
  double f = 0.0;
  for (int i = 0; i < kNx; ++i) {
    double r = 0.0;
    if (xr) r = (*xr)[i];
    else if (i < 3) r = pr[i];
    else if (i == kQ) r = 1.0;
    const double e = xk[i] - r;
    f += w[i] * e * e;
    if (grad) grad[i] += 2.0 * w[i] * e;
  }
  if (ocp_.obstacle_gain > 0.0) {
    const double inv_s2 = 1.0 / (ocp_.obstacle_sigma_m * ocp_.obstacle_sigma_m);
    for (const auto& o : obstacles_) {
      const double dx = xk[kP] - o[0], dy = xk[kP + 1] - o[1];
      const double pen = ocp_.obstacle_gain * std::exp(-0.5 * (dx * dx + dy * dy) * inv_s2);
      f += pen;
      if (grad) {
        grad[kP] -= pen * inv_s2 * dx;
        grad[kP + 1] -= pen * inv_s2 * dy;
      }
    }
  }
  return f;
}

// Adds sigma × ∇²(node cost) into the node's Hessian entries. values points at the node's
// block; at() maps (r, c) lower-triangle to a position.
void OcpNlp::node_cost_hessian(int k, const double* xk, double sigma, double* values) const {
  std::array<double, kNx> w;
  node_weights(k, w);
  const bool terminal = k == N_;
  auto at = [&](int r, int c) -> double& {
    return values[terminal ? ht_at_[r][c] : hs_at_[r][c]];
  };
  for (int i = 0; i < kNx; ++i) at(i, i) += sigma * 2.0 * w[i];
  if (ocp_.obstacle_gain > 0.0) {
    const double inv_s2 = 1.0 / (ocp_.obstacle_sigma_m * ocp_.obstacle_sigma_m);
    for (const auto& o : obstacles_) {
      const double dx = xk[kP] - o[0], dy = xk[kP + 1] - o[1];
      const double pen = ocp_.obstacle_gain * std::exp(-0.5 * (dx * dx + dy * dy) * inv_s2);
      // ∇² pen = pen · (d dᵀ / σ⁴ − I / σ²)
      at(kP, kP) += sigma * pen * (dx * dx * inv_s2 * inv_s2 - inv_s2);
      at(kP + 1, kP + 1) += sigma * pen * (dy * dy * inv_s2 * inv_s2 - inv_s2);
      at(kP + 1, kP) += sigma * pen * dx * dy * inv_s2 * inv_s2;
    }
  }
}

void OcpNlp::bounds(std::vector<double>& xl, std::vector<double>& xu, std::vector<double>& gl,
                    std::vector<double>& gu) {
  xl.resize(static_cast<std::size_t>(n_));
  xu.resize(static_cast<std::size_t>(n_));
  gl.resize(static_cast<std::size_t>(m_));
  gu.resize(static_cast<std::size_t>(m_));
  get_bounds_info(n_, xl.data(), xu.data(), m_, gl.data(), gu.data());
}

bool OcpNlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = n_;
  m = m_;
  nnz_jac_g = nnz_jac_;
  nnz_h_lag = nnz_h_;
  index_style = C_STYLE;
  return true;
}

bool OcpNlp::get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) {
  const double sq = std::sin(0.5 * ocp_.tilt_max_deg * M_PI / 180.0);
  const double z0 = x_meas_[kP + 2], vz0 = x_meas_[kV + 2];
  for (int k = 0; k <= N_; ++k) {
    double* lo = x_l + xi(k);
    double* hi = x_u + xi(k);
    if (k == 0) {
      for (int i = 0; i < kNx; ++i) {
        lo[i] = equality_x0_ ? -kInf : x_meas_[i];
        hi[i] = equality_x0_ ? kInf : x_meas_[i];
      }
    } else {
      for (int i = 0; i < 3; ++i) {
        lo[kP + i] = p_lo_[i];
        hi[kP + i] = p_hi_[i];
        lo[kV + i] = -ocp_.velocity_max_mps;
        hi[kV + i] = ocp_.velocity_max_mps;
      }
      // Below the minimum altitude: only what a climb reaches by t_k (see climb_accel_mps2).
      const double t = k * ocp_.dt_s;
      const double reach = z0 + vz0 * t + 0.5 * ocp_.climb_accel_mps2 * t * t;
      if (reach < lo[kP + 2] && p_lo_.z() < p_hi_.z()) lo[kP + 2] = std::max(floor_z_, reach);
      lo[kQ + 0] = -kInf;
      hi[kQ + 0] = kInf;
      lo[kQ + 1] = lo[kQ + 2] = -sq;
      hi[kQ + 1] = hi[kQ + 2] = sq;
      lo[kQ + 3] = -kInf;
      hi[kQ + 3] = kInf;
      lo[kW + 0] = lo[kW + 1] = -ocp_.rate_max_rps;
      hi[kW + 0] = hi[kW + 1] = ocp_.rate_max_rps;
      lo[kW + 2] = -ocp_.yaw_rate_max_rps;
      hi[kW + 2] = ocp_.yaw_rate_max_rps;
    }
    if (k < N_)
      for (int i = 0; i < kNu; ++i) {
        x_l[ui(k) + i] = vp_.motor_force_min_N;
        x_u[ui(k) + i] = vp_.motor_force_max_N;
      }
  }
  for (int r = 0; r < row_ko0_; ++r) g_l[r] = g_u[r] = 0.0;
  if (equality_x0_)
    for (int i = 0; i < kNx; ++i) g_l[i] = g_u[i] = x_meas_[i];
  int r = row_ko0_;
  if (ocp_.keep_out)
    for (int k = ko_first_; k <= N_; ++k)
      for (const auto& o : obstacles_) {
        g_l[r] = o[2];
        g_u[r] = kInf;
        ++r;
      }
  return true;
}

bool OcpNlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                                bool init_lambda, Number* lambda) {
  if (init_x) std::copy(z_init_.begin(), z_init_.begin() + n, x);
  if (init_z) {
    if (!have_duals_) return false;
    std::copy(zl_init_.begin(), zl_init_.begin() + n, z_L);
    std::copy(zu_init_.begin(), zu_init_.begin() + n, z_U);
  }
  if (init_lambda) {
    if (!have_duals_) return false;
    std::copy(lam_init_.begin(), lam_init_.begin() + m, lambda);
  }
  return true;
}

bool OcpNlp::eval_f(Index, const Number* x, bool, Number& obj_value) {
  double f = 0.0;
  for (int k = 0; k <= N_; ++k) {
    f += node_cost(k, x + xi(k), nullptr);
    if (k < N_)
      for (int i = 0; i < kNu; ++i) {
        const double e = x[ui(k) + i] - input_ref(k)[i];
        f += ocp_.r_input * e * e;
      }
  }
  obj_value = f;
  return std::isfinite(f);
}

bool OcpNlp::eval_grad_f(Index n, const Number* x, bool, Number* grad_f) {
  std::fill(grad_f, grad_f + n, 0.0);
  for (int k = 0; k <= N_; ++k) {
    node_cost(k, x + xi(k), grad_f + xi(k));
    if (k < N_)
      for (int i = 0; i < kNu; ++i) grad_f[ui(k) + i] = 2.0 * ocp_.r_input * (x[ui(k) + i] - input_ref(k)[i]);
  }
  return true;
}

bool OcpNlp::eval_g(Index, const Number* x, bool, Index, Number* g) {
  if (equality_x0_)
    for (int i = 0; i < kNx; ++i) g[i] = x[i];
  for (int k = 0; k < N_; ++k) {
    const Eigen::Map<const models::State> xk(x + xi(k));
    const Eigen::Map<const models::Input> uk(x + ui(k));
    const Eigen::Map<const models::State> xk1(x + xi(k + 1));
    Eigen::Map<models::State>(g + dyn_row(k)) = models::rk4_step(vp_, models::State(xk), models::Input(uk), ocp_.dt_s) - xk1;
  }
  int r = row_ko0_;
  if (ocp_.keep_out)
    for (int k = ko_first_; k <= N_; ++k)
      for (const auto& o : obstacles_) {
        const double dx = x[xi(k) + kP] - o[0], dy = x[xi(k) + kP + 1] - o[1];
        const double vx = x[xi(k) + kV], vy = x[xi(k) + kV + 1];
        g[r++] = dx * dx + dy * dy - chord_c2_ * (vx * vx + vy * vy);
      }
  return true;
}

bool OcpNlp::eval_jac_g(Index, const Number* x, bool, Index, Index, Index* iRow, Index* jCol, Number* values) {
  const int nab = static_cast<int>(ab_.size());
  if (values == nullptr) {
    int e = 0;
    if (equality_x0_)
      for (int i = 0; i < kNx; ++i, ++e) {
        iRow[e] = i;
        jCol[e] = i;
      }
    for (int k = 0; k < N_; ++k) {
      for (const auto& rc : ab_) {
        iRow[e] = dyn_row(k) + rc[0];
        jCol[e] = xi(k) + rc[1];
        ++e;
      }
      for (int i = 0; i < kNx; ++i, ++e) {
        iRow[e] = dyn_row(k) + i;
        jCol[e] = xi(k + 1) + i;
      }
    }
    int r = row_ko0_;
    if (ocp_.keep_out)
      for (int k = ko_first_; k <= N_; ++k)
        for (std::size_t j = 0; j < obstacles_.size(); ++j, ++r) {
          iRow[e] = r;
          jCol[e] = xi(k) + kP;
          ++e;
          iRow[e] = r;
          jCol[e] = xi(k) + kP + 1;
          ++e;
          if (chord_c2_ > 0)
            for (int i = 0; i < 2; ++i, ++e) {
              iRow[e] = r;
              jCol[e] = xi(k) + kV + i;
            }
        }
    return true;
  }
  int e = 0;
  if (equality_x0_)
    for (int i = 0; i < kNx; ++i) values[e++] = 1.0;
  models::StateJacobian A;
  models::InputJacobian B;
  for (int k = 0; k < N_; ++k) {
    const models::State xk = Eigen::Map<const models::State>(x + xi(k));
    const models::Input uk = Eigen::Map<const models::Input>(x + ui(k));
    models::rk4_jacobians(vp_, xk, uk, ocp_.dt_s, A, B);
    for (int a = 0; a < nab; ++a) {
      const int r = ab_[static_cast<std::size_t>(a)][0], c = ab_[static_cast<std::size_t>(a)][1];
      values[e++] = c < kNx ? A(r, c) : B(r, c - kNx);
    }
    for (int i = 0; i < kNx; ++i) values[e++] = -1.0;
  }
  if (ocp_.keep_out)
    for (int k = ko_first_; k <= N_; ++k)
      for (const auto& o : obstacles_) {
        values[e++] = 2.0 * (x[xi(k) + kP] - o[0]);
        values[e++] = 2.0 * (x[xi(k) + kP + 1] - o[1]);
        if (chord_c2_ > 0) {
          values[e++] = -2.0 * chord_c2_ * x[xi(k) + kV];
          values[e++] = -2.0 * chord_c2_ * x[xi(k) + kV + 1];
        }
      }
  return true;
}

bool OcpNlp::eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index,
                    Index* iRow, Index* jCol, Number* values) {
  if (hess_none_) return false;
  const int nhs = static_cast<int>(hs_.size());
  if (values == nullptr) {
    int e = 0;
    for (int k = 0; k < N_; ++k)
      for (const auto& rc : hs_) {
        iRow[e] = xi(k) + rc[0];
        jCol[e] = xi(k) + rc[1];
        ++e;
      }
    for (const auto& rc : ht_) {
      iRow[e] = xi(N_) + rc[0];
      jCol[e] = xi(N_) + rc[1];
      ++e;
    }
    return true;
  }
  std::fill(values, values + nnz_h_, 0.0);
  models::Hessian H;
  for (int k = 0; k < N_; ++k) {
    double* vk = values + k * nhs;
    node_cost_hessian(k, x + xi(k), obj_factor, vk);
    for (int i = 0; i < kNu; ++i) vk[hs_at_[kNx + i][kNx + i]] += obj_factor * 2.0 * ocp_.r_input;
    if (hess_exact_) {
      const models::State xk = Eigen::Map<const models::State>(x + xi(k));
      const models::Input uk = Eigen::Map<const models::Input>(x + ui(k));
      const models::Costate lam = Eigen::Map<const models::Costate>(lambda + dyn_row(k));
      models::rk4_hessian(vp_, xk, uk, ocp_.dt_s, lam, H);
      for (int a = 0; a < nhs; ++a) {
        const auto& rc = hs_[static_cast<std::size_t>(a)];
        vk[a] += H(rc[0], rc[1]);
      }
    }
  }
  double* vt = values + N_ * nhs;
  node_cost_hessian(N_, x + xi(N_), obj_factor, vt);
  // Keep-out: ∇²(μ d²) = 2μ I on (p_x, p_y).
  int r = row_ko0_;
  if (ocp_.keep_out)
    for (int k = ko_first_; k <= N_; ++k)
      for (std::size_t j = 0; j < obstacles_.size(); ++j, ++r) {
        double* vk = k < N_ ? values + k * nhs : vt;
        const int ixx = k < N_ ? hs_at_[kP][kP] : ht_at_[kP][kP];
        const int iyy = k < N_ ? hs_at_[kP + 1][kP + 1] : ht_at_[kP + 1][kP + 1];
        vk[ixx] += 2.0 * lambda[r];
        vk[iyy] += 2.0 * lambda[r];
        if (chord_c2_ > 0) {  // −μ c² |v_xy|²
          vk[k < N_ ? hs_at_[kV][kV] : ht_at_[kV][kV]] -= 2.0 * chord_c2_ * lambda[r];
          vk[k < N_ ? hs_at_[kV + 1][kV + 1] : ht_at_[kV + 1][kV + 1]] -= 2.0 * chord_c2_ * lambda[r];
        }
      }
  return true;
}

double OcpNlp::now_s(bool wall) {
  if (wall) return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool OcpNlp::intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number,
                                   Number, Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  if (now_s(wall_clock_) > deadline_s_) {
    capped_ = true;
    return false;
  }
  return true;
}

void OcpNlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U,
                               Index m, const Number* g, const Number* lambda, Number obj_value,
                               const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  std::copy(x, x + n, z_sol_.begin());
  std::copy(z_L, z_L + n, zl_sol_.begin());
  std::copy(z_U, z_U + n, zu_sol_.begin());
  std::copy(lambda, lambda + m, lam_sol_.begin());
  obj_sol_ = obj_value;
  get_bounds_info(n_, xl_.data(), xu_.data(), m_, gl_.data(), gu_.data());
  double viol = 0.0;
  bool finite = std::isfinite(obj_value);
  for (int i = 0; i < n; ++i) {
    finite = finite && std::isfinite(x[i]);
    viol = std::max({viol, xl_[i] - x[i], x[i] - xu_[i]});
  }
  for (int i = 0; i < m; ++i) {
    finite = finite && std::isfinite(g[i]);
    viol = std::max({viol, gl_[i] - g[i], g[i] - gu_[i]});
  }
  viol_sol_ = finite ? viol : std::numeric_limits<double>::infinity();
  finalized_ = true;
}

// ---------------------------------------------------------------------------------------
// OcpSolver

struct OcpSolver::IpoptState {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<OcpNlp> nlp;
  bool optimized_once = false;
  // The accepted solution (for the warm start), in the NLP's layout.
  std::vector<double> z, zl, zu, lam;
  bool have = false;
  double t0 = 0.0;
  Plan last_iterate;
};

OcpSolver::OcpSolver(const OcpParams& ocp, const SolverParams& solver, const models::VehicleParams& vehicle)
    : ocp_(ocp), solver_(solver), vehicle_(vehicle), ipopt_(std::make_unique<IpoptState>()) {
  ipopt_->app = IpoptApplicationFactory();
  auto o = ipopt_->app->Options();
  o->SetIntegerValue("print_level", 0);
  o->SetStringValue("sb", "yes");
  if (solver_.linear_solver == "ldl") {
    ldl::register_ldl_as_ipopt_ma27();
    o->SetStringValue("linear_solver", "ma27");
    o->SetNumericValue("ma27_pivtol", solver_.ldl_pivtol);
    o->SetNumericValue("ma27_pivtolmax", std::max(1e-4, solver_.ldl_pivtol));
    o->SetNumericValue("ma27_la_init_factor", 1.0);   // kkt_ldl asks for what it needs
    o->SetNumericValue("ma27_liw_init_factor", 1.0);
  } else {
    o->SetStringValue("linear_solver", solver_.linear_solver);
  }
  o->SetIntegerValue("mumps_mem_percent", solver_.mumps_mem_percent);
  o->SetIntegerValue("mumps_permuting_scaling", solver_.mumps_permuting_scaling);
  o->SetIntegerValue("mumps_pivot_order", solver_.mumps_pivot_order);
  o->SetIntegerValue("mumps_scaling", solver_.mumps_scaling);
  o->SetStringValue("nlp_scaling_method", solver_.nlp_scaling);
  o->SetNumericValue("tol", solver_.tol);
  o->SetNumericValue("acceptable_tol", solver_.acceptable_tol);
  o->SetIntegerValue("acceptable_iter", solver_.acceptable_iter);
  o->SetNumericValue("acceptable_constr_viol_tol", solver_.acceptable_constr_viol_tol);
  o->SetNumericValue("constr_viol_tol", solver_.constr_viol_tol);
  o->SetStringValue("hessian_approximation", solver_.hessian == "limited_memory" ? "limited-memory" : "exact");
  o->SetStringValue("mu_strategy", "monotone");
  o->SetStringValue("fixed_variable_treatment", "make_parameter");
  if (ipopt_->app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("nmpc: Ipopt initialisation failed");
  ipopt_->nlp = new OcpNlp(ocp_, solver_, vehicle_);
  plan_.dt_s = ocp_.dt_s;
}

OcpSolver::~OcpSolver() = default;

int OcpSolver::num_variables() const { return ipopt_->nlp->n(); }
int OcpSolver::num_constraints() const { return ipopt_->nlp->m(); }
OcpNlp& OcpSolver::nlp() { return *ipopt_->nlp; }
const Plan& OcpSolver::last_iterate() const { return ipopt_->last_iterate; }

void OcpSolver::set_world(const OcpWorld& world) {
  ipopt_->nlp->configure(world);
  ipopt_->have = false;
  structure_dirty_ = true;
}

void OcpSolver::reset() {
  ipopt_->have = false;
  unusable_in_row_ = 0;
}

WarmStart OcpSolver::warm_start() const {
  WarmStart ws;
  ws.z = ipopt_->z;
  ws.zl = ipopt_->zl;
  ws.zu = ipopt_->zu;
  ws.lambda = ipopt_->lam;
  ws.have = ipopt_->have;
  ws.t0_s = ipopt_->t0;
  ws.plan = plan_;
  return ws;
}

void OcpSolver::set_warm_start(const WarmStart& ws) {
  ipopt_->z = ws.z;
  ipopt_->zl = ws.zl;
  ipopt_->zu = ws.zu;
  ipopt_->lam = ws.lambda;
  ipopt_->have = ws.have && static_cast<int>(ws.z.size()) == ipopt_->nlp->n() &&
                 static_cast<int>(ws.lambda.size()) == ipopt_->nlp->m();
  ipopt_->t0 = ws.t0_s;
  plan_ = ws.plan;
}

void OcpSolver::apply_options(bool warm) {
  auto o = ipopt_->app->Options();
  o->SetStringValue("warm_start_init_point", warm && solver_.warm_start_duals ? "yes" : "no");
  o->SetNumericValue("mu_init", warm ? solver_.mu_init_warm : solver_.mu_init_cold);
  o->SetIntegerValue("max_iter", warm ? solver_.max_iter : solver_.max_iter_cold);
  o->SetNumericValue("max_cpu_time", 1e6);  // see SolverParams::max_cpu_time_s
  o->SetNumericValue("warm_start_bound_push", solver_.warm_start_bound_push);
  o->SetNumericValue("warm_start_bound_frac", solver_.warm_start_bound_push);
  o->SetNumericValue("warm_start_slack_bound_push", solver_.warm_start_bound_push);
  o->SetNumericValue("warm_start_slack_bound_frac", solver_.warm_start_bound_push);
  o->SetNumericValue("warm_start_mult_bound_push", solver_.warm_start_mult_bound_push);
}

models::State Plan::state_at(double t) const {
  const double s = std::clamp((t - t0_s) / dt_s, 0.0, static_cast<double>(x.size() - 1));
  const std::size_t k = std::min(static_cast<std::size_t>(s), x.size() - 2);
  const double a = s - static_cast<double>(k);
  models::State out = (1.0 - a) * x[k] + a * x[k + 1];
  models::normalize_quaternion(out);
  return out;
}

models::Input OcpSolver::plan_input_at(double t_s) const {
  if (!plan_.valid()) return models::hover_input(vehicle_);
  const double s = (t_s - plan_.t0_s) / plan_.dt_s;
  const int N = static_cast<int>(plan_.u.size());
  const int i = std::clamp(static_cast<int>(std::floor(s)), 0, N - 1);
  return plan_.u[static_cast<std::size_t>(i)];
}

SolveResult OcpSolver::solve(double t_s, const models::State& x0, const Reference& ref) {
  OcpNlp& nlp = *ipopt_->nlp;
  const int N = nlp.N();
  const int n = nlp.n(), m = nlp.m();
  nlp.set_measured_state(x0);
  nlp.set_reference(ref);

  // Starting point: the accepted solution shifted by the elapsed time, or hover at x0.
  std::vector<double>& z = nlp.init_z();
  const bool warm = ipopt_->have;
  if (warm) {
    const double s = std::max(0.0, (t_s - ipopt_->t0) / ocp_.dt_s);
    const auto& Z = ipopt_->z;
    const auto& ZL = ipopt_->zl;
    const auto& ZU = ipopt_->zu;
    const auto& L = ipopt_->lam;
    auto& zl = nlp.init_zl();
    auto& zu = nlp.init_zu();
    auto& lam = nlp.init_lambda();
    for (int k = 0; k <= N; ++k) {
      const double src = std::min<double>(k + s, N);
      const int i0 = std::min(static_cast<int>(std::floor(src)), N);
      const int i1 = std::min(i0 + 1, N);
      const double a = src - i0;
      for (int i = 0; i < kNx; ++i) {
        const int d = OcpNlp::xi(k) + i, p0 = OcpNlp::xi(i0) + i, p1 = OcpNlp::xi(i1) + i;
        z[d] = (1 - a) * Z[p0] + a * Z[p1];
        zl[d] = (1 - a) * ZL[p0] + a * ZL[p1];
        zu[d] = (1 - a) * ZU[p0] + a * ZU[p1];
      }
      if (k < N) {
        const int j0 = std::min(i0, N - 1), j1 = std::min(i0 + 1, N - 1);
        for (int i = 0; i < kNu; ++i) {
          const int d = OcpNlp::ui(k) + i, p0 = OcpNlp::ui(j0) + i, p1 = OcpNlp::ui(j1) + i;
          z[d] = (1 - a) * Z[p0] + a * Z[p1];
          zl[d] = (1 - a) * ZL[p0] + a * ZL[p1];
          zu[d] = (1 - a) * ZU[p0] + a * ZU[p1];
        }
        for (int i = 0; i < kNx; ++i) {
          const int d = nlp.dyn_row(k) + i, p0 = nlp.dyn_row(j0) + i, p1 = nlp.dyn_row(j1) + i;
          lam[static_cast<std::size_t>(d)] = (1 - a) * L[static_cast<std::size_t>(p0)] + a * L[static_cast<std::size_t>(p1)];
        }
      }
    }
    // Keep-out rows: node-major after the dynamics rows.
    const int nko = nlp.keep_out_rows();
    const int first_row = m - nko;
    const int per_node = N - std::min(ocp_.keep_out_first_node, N) + 1;
    const int nobs = per_node > 0 ? nko / per_node : 0;
    for (int kk = 0; kk < per_node && nobs > 0; ++kk) {
      const double src = std::min<double>(kk + s, per_node - 1);
      const int i0 = static_cast<int>(std::floor(src));
      const int i1 = std::min(i0 + 1, per_node - 1);
      const double a = src - i0;
      for (int j = 0; j < nobs; ++j)
        lam[static_cast<std::size_t>(first_row + kk * nobs + j)] =
            (1 - a) * L[static_cast<std::size_t>(first_row + i0 * nobs + j)] +
            a * L[static_cast<std::size_t>(first_row + i1 * nobs + j)];
    }
    if (solver_.initial_state == "equality")
      for (int i = 0; i < kNx; ++i) lam[static_cast<std::size_t>(i)] = L[static_cast<std::size_t>(i)];
    nlp.set_have_duals(true);
  } else {
    const models::Input uh = models::hover_input(vehicle_);
    models::State xr = x0;
    xr.segment<3>(kV).setZero();
    xr.segment<3>(kW).setZero();
    for (int k = 0; k <= N; ++k) {
      Eigen::Map<models::State>(z.data() + OcpNlp::xi(k)) = k == 0 ? x0 : xr;
      if (k < N) Eigen::Map<models::Input>(z.data() + OcpNlp::ui(k)) = uh;
    }
    nlp.set_have_duals(false);
  }
  for (int i = 0; i < kNx; ++i) z[static_cast<std::size_t>(i)] = x0[i];
  (void)n;

  apply_options(warm);
  nlp.clear_finalized();
  const bool wall = solver_.time_cap_clock == "wall";
  nlp.set_deadline(OcpNlp::now_s(wall) + (warm ? solver_.max_cpu_time_s : solver_.max_cpu_time_cold_s), wall);
  const auto t_start = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus st;
  if (!ipopt_->optimized_once || structure_dirty_) {
    ipopt_->app->Options()->SetStringValue("warm_start_same_structure", "no");
    st = ipopt_->app->OptimizeTNLP(ipopt_->nlp);
    ipopt_->optimized_once = true;
    structure_dirty_ = false;
  } else {
    ipopt_->app->Options()->SetStringValue("warm_start_same_structure", solver_.same_structure ? "yes" : "no");
    st = ipopt_->app->ReOptimizeTNLP(ipopt_->nlp);
  }
  const auto t_end = std::chrono::steady_clock::now();

  SolveResult res;
  res.ipopt_status = static_cast<int>(st);
  res.solve_ms = std::chrono::duration<double, std::milli>(t_end - t_start).count();
  auto stats = ipopt_->app->Statistics();
  if (IsValid(stats)) res.iterations = stats->IterationCount();
  res.text = nlp.capped() ? "time cap" : ipopt_status_text(res.ipopt_status);
  res.converged = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  bool capped = false;
  if (nlp.finalized()) {
    res.cost = nlp.objective();
    res.max_violation = nlp.max_violation();
    capped = st == Ipopt::Maximum_Iterations_Exceeded || st == Ipopt::Maximum_CpuTime_Exceeded ||
             st == Ipopt::Feasible_Point_Found || (st == Ipopt::User_Requested_Stop && nlp.capped());
    res.usable = std::isfinite(res.max_violation) &&
                 (res.converged ? res.max_violation <= std::max(solver_.usable_violation, 10 * solver_.constr_viol_tol)
                                : capped && res.max_violation <= solver_.usable_violation);
    Plan& it = ipopt_->last_iterate;
    it.t0_s = t_s;
    it.dt_s = ocp_.dt_s;
    it.x.resize(static_cast<std::size_t>(N + 1));
    it.u.resize(static_cast<std::size_t>(N));
    const auto& zs = nlp.z();
    for (int k = 0; k <= N; ++k) {
      it.x[static_cast<std::size_t>(k)] = Eigen::Map<const models::State>(zs.data() + OcpNlp::xi(k));
      if (k < N) it.u[static_cast<std::size_t>(k)] = Eigen::Map<const models::Input>(zs.data() + OcpNlp::ui(k));
    }
  } else {
    res.cost = std::numeric_limits<double>::quiet_NaN();
    res.max_violation = std::numeric_limits<double>::infinity();
    res.usable = false;
  }
  // The next warm start: the accepted solution; or, with continue_capped, the iterate of a
  // solve the cap stopped (finite, just not feasible enough to fly), so that a problem
  // that changed a lot (a new target) converges over a few ticks instead of restarting
  // from the same stale point every tick. Only an accepted solution changes plan().
  const bool seed = res.usable || (solver_.continue_capped && capped && std::isfinite(res.max_violation));
  if (res.usable) plan_ = ipopt_->last_iterate;
  if (seed) {
    ipopt_->z = nlp.z();
    ipopt_->zl = nlp.zl();
    ipopt_->zu = nlp.zu();
    ipopt_->lam = nlp.lambda();
    ipopt_->have = true;
    ipopt_->t0 = t_s;
  }
  unusable_in_row_ = res.usable ? 0 : unusable_in_row_ + 1;
  if (solver_.cold_after_failures > 0 && unusable_in_row_ >= solver_.cold_after_failures) {
    reset();  // the next solve starts cold
    res.text += "; next solve cold";
  }
  return res;
}

double validate_plan_cvode(const models::VehicleParams& vehicle, const models::State& x0, const Plan& plan) {
  models::QuadrotorCvode cvode(vehicle);
  return validate_plan_cvode(cvode, x0, plan);
}

double validate_plan_cvode(models::QuadrotorCvode& cvode, const models::State& x0, const Plan& plan) {
  if (!plan.valid() || plan.x.size() != plan.u.size() + 1) return 0.0;
  models::State x = x0;
  double worst = 0.0;
  for (std::size_t k = 0; k < plan.u.size(); ++k) {
    if (!cvode.integrate(x, plan.u[k], plan.dt_s)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, (x.segment<3>(kP) - plan.x[k + 1].segment<3>(kP)).norm());
  }
  return worst;
}

}  // namespace vlrr::nmpc
