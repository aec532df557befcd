// The multi-leg minimum-time NLP (min_time_nlp.hpp) and its two models.
#include "participants/lib/planner/min_time_nlp.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include "models/quadrotor.hpp"
#include "participants/lib/ldl/kkt_ldl.hpp"

namespace vlrr::planner::detail {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kInf = 1e20;

// ---------------------------------------------------------------------------------------
// Point mass: x = (p, v), u = a (world acceleration, gravity not included), exact
// discretisation p⁺ = p + v h + a h²/2, v⁺ = v + a h; the thrust f = a + g e_z stays within
// thrust_margin · 4 · u_max / m and inside the tilt cone.
class PointMass final : public LegModel {
 public:
  PointMass(const models::VehicleParams& vp, double margin, double tilt_deg, double vmax)
      : g_(vp.gravity_mps2),
        f_max_(margin * 4.0 * vp.motor_force_max_N / vp.mass_kg),
        tan2_(std::pow(std::tan(tilt_deg * M_PI / 180.0), 2)),
        vmax_(vmax) {}
  int nx() const override { return 6; }
  int nu() const override { return 3; }
  void step(const VectorXd& x, const VectorXd& u, double h, VectorXd& xn, MatrixXd& A, MatrixXd& B,
            VectorXd& s) const override {
    xn.resize(6);
    xn.head<3>() = x.head<3>() + h * x.tail<3>() + 0.5 * h * h * u;
    xn.tail<3>() = x.tail<3>() + h * u;
    A = MatrixXd::Identity(6, 6);
    A.block<3, 3>(0, 3).diagonal().setConstant(h);
    B = MatrixXd::Zero(6, 3);
    B.block<3, 3>(0, 0).diagonal().setConstant(0.5 * h * h);
    B.block<3, 3>(3, 0).diagonal().setConstant(h);
    s.resize(6);
    s.head<3>() = x.tail<3>() + h * u;
    s.tail<3>() = u;
  }
  void step_hessian(const VectorXd& /*x*/, const VectorXd& u, double h, const VectorXd& lam, MatrixXd& H) const override {
    H = MatrixXd::Zero(10, 10);
    for (int i = 0; i < 3; ++i) {
      H(3 + i, 9) = H(9, 3 + i) = lam(i);                      // ∂²/∂v∂h of λ_pᵀ v h
      H(6 + i, 9) = H(9, 6 + i) = h * lam(i) + lam(3 + i);     // ∂²/∂a∂h
    }
    H(9, 9) = lam.head<3>().dot(u);                            // ∂²/∂h² of λ_pᵀ a h²/2
  }
  int n_stage() const override { return 2; }
  void stage(const VectorXd& u, VectorXd& c, MatrixXd& J) const override {
    const double fz = u(2) + g_;
    c.resize(2);
    c(0) = u(0) * u(0) + u(1) * u(1) + fz * fz;
    c(1) = u(0) * u(0) + u(1) * u(1) - tan2_ * fz * fz;
    J.resize(2, 3);
    J << 2 * u(0), 2 * u(1), 2 * fz, 2 * u(0), 2 * u(1), -2 * tan2_ * fz;
  }
  void stage_hessian(const VectorXd& /*u*/, const VectorXd& lam, MatrixXd& H) const override {
    H = MatrixXd::Zero(3, 3);
    H(0, 0) = H(1, 1) = 2 * lam(0) + 2 * lam(1);
    H(2, 2) = 2 * lam(0) - 2 * tan2_ * lam(1);
  }
  void stage_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(2, -kInf);
    hi.resize(2);
    hi << f_max_ * f_max_, 0.0;
  }
  void state_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(6, -vmax_);
    hi = VectorXd::Constant(6, vmax_);
  }
  void input_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(3, -f_max_);
    hi = VectorXd::Constant(3, f_max_);
    lo(2) = -g_;  // the thrust pushes up only
    hi(2) = f_max_ - g_;
  }
  void rest_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(6, -kInf);
    hi = VectorXd::Constant(6, kInf);
    lo.tail<3>().setZero();
    hi.tail<3>().setZero();
  }
  double input_scale() const override { return g_; }

 private:
  double g_, f_max_, tan2_, vmax_;
};

// ---------------------------------------------------------------------------------------
// The full 13-state model of models/quadrotor.hpp, RK4 with exact (x, u) derivatives; the
// derivative in h is the exact tangent of the four RK4 stages, and the h row/column of the
// Hessian a central difference of the exact gradient.
class Quadrotor final : public LegModel {
 public:
  Quadrotor(const models::VehicleParams& vp, double margin, double tilt_deg, double rate, double yaw_rate, double vmax)
      : vp_(vp),
        u_max_(vp.motor_force_min_N + margin * (vp.motor_force_max_N - vp.motor_force_min_N)),
        sin_half_tilt_(std::sin(tilt_deg * M_PI / 360.0)),
        rate_(rate),
        yaw_rate_(yaw_rate),
        vmax_(vmax) {}
  int nx() const override { return models::kNx; }
  int nu() const override { return models::kNu; }
  void step(const VectorXd& x, const VectorXd& u, double h, VectorXd& xn, MatrixXd& A, MatrixXd& B,
            VectorXd& s) const override {
    const models::State xs = x;
    const models::Input us = u;
    models::StateJacobian Af;
    models::InputJacobian Bf;
    models::rk4_jacobians(vp_, xs, us, h, Af, Bf);
    xn = models::rk4_step(vp_, xs, us, h);
    A = Af;
    B = Bf;
    s = d_step_dh(xs, us, h);
  }
  void step_hessian(const VectorXd& x, const VectorXd& u, double h, const VectorXd& lam, MatrixXd& H) const override {
    const models::State xs = x;
    const models::Input us = u;
    const models::Costate l = lam;
    models::Hessian Hxu;
    models::rk4_hessian(vp_, xs, us, h, l, Hxu);
    H = MatrixXd::Zero(models::kNz + 1, models::kNz + 1);
    H.topLeftCorner(models::kNz, models::kNz) = Hxu;
    const double e = 1e-4 * h;
    const Eigen::Matrix<double, models::kNz + 1, 1> col = (gradient(xs, us, h + e, l) - gradient(xs, us, h - e, l)) / (2 * e);
    H.col(models::kNz) = col;
    H.row(models::kNz) = col.transpose();
  }
  // The tilt cone: the body z axis within tilt_max of the vertical, cos(tilt) = 1 − 2(q_x² + q_y²),
  // so q_x² + q_y² <= sin²(tilt_max/2) (the per-axis bounds alone allow more on a diagonal).
  int n_node() const override { return 1; }
  std::vector<int> node_columns() const override { return {models::kQ + 1, models::kQ + 2}; }
  void node(const VectorXd& x, VectorXd& c, MatrixXd& J) const override {
    const double qx = x(models::kQ + 1), qy = x(models::kQ + 2);
    c.resize(1);
    c(0) = qx * qx + qy * qy;
    J.resize(1, 2);
    J << 2 * qx, 2 * qy;
  }
  void node_hessian(const VectorXd& /*x*/, const VectorXd& lam, MatrixXd& H) const override {
    H = MatrixXd::Identity(2, 2) * (2 * lam(0));
  }
  void node_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(1, -kInf);
    hi = VectorXd::Constant(1, sin_half_tilt_ * sin_half_tilt_);
  }
  void state_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(models::kNx, -kInf);
    hi = VectorXd::Constant(models::kNx, kInf);
    for (int i = 0; i < 3; ++i) lo(models::kV + i) = -vmax_, hi(models::kV + i) = vmax_;
    for (int i = 0; i < 4; ++i) lo(models::kQ + i) = -1.5, hi(models::kQ + i) = 1.5;
    lo(models::kW) = lo(models::kW + 1) = -rate_;
    hi(models::kW) = hi(models::kW + 1) = rate_;
    lo(models::kW + 2) = -yaw_rate_;
    hi(models::kW + 2) = yaw_rate_;
  }
  void input_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(models::kNu, vp_.motor_force_min_N);
    hi = VectorXd::Constant(models::kNu, u_max_);
  }
  void rest_bounds(VectorXd& lo, VectorXd& hi) const override {
    lo = VectorXd::Constant(models::kNx, -kInf);
    hi = VectorXd::Constant(models::kNx, kInf);
    for (int i : {models::kV, models::kV + 1, models::kV + 2, models::kQ + 1, models::kQ + 2, models::kW, models::kW + 1,
                  models::kW + 2})
      lo(i) = hi(i) = 0.0;  // at rest, level, not turning (the yaw is free)
  }
  double input_scale() const override { return vp_.motor_force_max_N; }

 private:
  models::State d_step_dh(const models::State& x, const models::Input& u, double h) const {
    const models::State k1 = models::dynamics(vp_, x, u);
    const models::State x2 = x + 0.5 * h * k1;
    const models::State k2 = models::dynamics(vp_, x2, u);
    const models::State x3 = x + 0.5 * h * k2;
    const models::State k3 = models::dynamics(vp_, x3, u);
    const models::State x4 = x + h * k3;
    const models::State k4 = models::dynamics(vp_, x4, u);
    models::StateJacobian A2, A3, A4;
    models::InputJacobian Bd;
    models::dynamics_jacobians(vp_, x2, u, A2, Bd);
    models::dynamics_jacobians(vp_, x3, u, A3, Bd);
    models::dynamics_jacobians(vp_, x4, u, A4, Bd);
    const models::State d2 = A2 * (0.5 * k1);
    const models::State d3 = A3 * (0.5 * k2 + 0.5 * h * d2);
    const models::State d4 = A4 * (k3 + h * d3);
    return (k1 + 2 * k2 + 2 * k3 + k4) / 6.0 + h / 6.0 * (2 * d2 + 2 * d3 + d4);
  }
  // (Aᵀλ, Bᵀλ, sᵀλ): the gradient of λᵀ step in (x, u, h).
  Eigen::Matrix<double, models::kNz + 1, 1> gradient(const models::State& x, const models::Input& u, double h,
                                                     const models::Costate& l) const {
    models::StateJacobian A;
    models::InputJacobian B;
    models::rk4_jacobians(vp_, x, u, h, A, B);
    Eigen::Matrix<double, models::kNz + 1, 1> g;
    g.head<models::kNx>() = A.transpose() * l;
    g.segment<models::kNu>(models::kNx) = B.transpose() * l;
    g(models::kNz) = d_step_dh(x, u, h).dot(l);
    return g;
  }
  models::VehicleParams vp_;
  double u_max_, sin_half_tilt_, rate_, yaw_rate_, vmax_;
};

// ---------------------------------------------------------------------------------------
// A sparse pattern recorded once by walking the derivatives in a fixed order; later walks
// add their values at the recorded positions (the walk never skips an entry).
class Sparse {
 public:
  void record() { recording_ = true; }
  void begin(double* values) {
    recording_ = false;
    pos_ = 0;
    values_ = values;
    std::fill(values, values + rows_.size(), 0.0);
  }
  void add(int r, int c, double v) {
    if (recording_) {
      auto [it, inserted] = index_.emplace(std::make_pair(r, c), static_cast<int>(rows_.size()));
      if (inserted) rows_.push_back(r), cols_.push_back(c);
      seq_.push_back(it->second);
    } else {
      values_[seq_[pos_++]] += v;
    }
  }
  void add_lower(int r, int c, double v) { r >= c ? add(r, c, v) : add(c, r, v); }
  int nnz() const { return static_cast<int>(rows_.size()); }
  const std::vector<int>& rows() const { return rows_; }
  const std::vector<int>& cols() const { return cols_; }
  bool recording() const { return recording_; }

 private:
  bool recording_ = true;
  std::map<std::pair<int, int>, int> index_;
  std::vector<int> rows_, cols_, seq_;
  std::size_t pos_ = 0;
  double* values_ = nullptr;
};

// The stopping point of one node, per horizontal axis: g_k = p_k + v_k·(lead + s/(2a)),
// s = |v_xy| (smoothed at rest), its velocity Jacobian and Hessians.
struct StopPoint {
  double g[2], J[2][2], H[2][2][2];
  StopPoint(const double* x, double a, double lead) {
    const double v[2] = {x[3], x[4]};
    const double s = std::sqrt(v[0] * v[0] + v[1] * v[1] + 1e-6);
    const double c = lead + s / (2 * a);
    for (int k = 0; k < 2; ++k) {
      g[k] = x[k] + v[k] * c;
      for (int j = 0; j < 2; ++j) {
        J[k][j] = (k == j ? c : 0.0) + v[k] * v[j] / (2 * a * s);
        for (int i = 0; i < 2; ++i)
          H[k][i][j] = ((k == j ? v[i] : 0.0) + (k == i ? v[j] : 0.0) + (i == j ? v[k] : 0.0)) / (2 * a * s) -
                       v[k] * v[i] * v[j] / (2 * a * s * s * s);
      }
    }
  }
};

class MinTimeNlp final : public Ipopt::TNLP {
 public:
  MinTimeNlp(const LegModel& m, const LegSetup& s)
      : m_(m), s_(s), nx_(m.nx()), nu_(m.nu()), nst_(m.n_stage()),
        L_(static_cast<int>(s.leg_targets.size()) + (s.brake ? 1 : 0)), Lt_(static_cast<int>(s.leg_targets.size())),
        N_(L_ * s.M), nobs_(static_cast<int>(s.keep_outs.size())), nstop_(s.stoppable ? 2 : 0), nnode_(m.n_node()),
        node_cols_(m.node_columns()) {
    if (static_cast<int>(s.T_guess.size()) != L_ || static_cast<int>(s.x_guess.size()) != N_ + 1 ||
        static_cast<int>(s.u_guess.size()) != N_)
      throw std::invalid_argument("planner: the initial guess does not match the legs");
    n_ = L_ + N_ * (nx_ + nu_) + nx_;
    m_rows_ = N_ * nx_ + Lt_ + N_ * nobs_ + N_ * nst_ + N_ * nstop_ + N_ * nnode_;
    z0_.resize(n_);
    for (int i = 0; i < L_; ++i) z0_[i] = s.T_guess[static_cast<std::size_t>(i)];
    for (int n = 0; n <= N_; ++n) {
      z0_.segment(xi(n), nx_) = s.x_guess[static_cast<std::size_t>(n)];
      if (n < N_) z0_.segment(ui(n), nu_) = s.u_guess[static_cast<std::size_t>(n)];
    }
    z0_.segment(xi(0), nx_) = s.x0;
    const VectorXd lam = VectorXd::Zero(m_rows_);
    jac_.record();
    jacobian_walk(z0_.data());
    hess_.record();
    hessian_walk(z0_.data(), 1.0, lam.data());
  }

  const LegSolution& solution() const { return sol_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = n_;
    m = m_rows_;
    nnz_jac = jac_.nnz();
    nnz_h = hess_.nnz();
    style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    for (int i = 0; i < L_; ++i) xl[i] = s_.T_min_s, xu[i] = s_.T_max_s;
    VectorXd slo, shi, ulo, uhi, rlo, rhi;
    m_.state_bounds(slo, shi);
    m_.input_bounds(ulo, uhi);
    m_.rest_bounds(rlo, rhi);
    for (int k = 0; k < 3; ++k) slo(k) = s_.box_lo(k), shi(k) = s_.box_hi(k);
    for (int n = 0; n <= N_; ++n) {
      for (int k = 0; k < nx_; ++k) {
        double lo = slo(k), hi = shi(k);
        if (n == 0) lo = hi = s_.x0(k);
        if (n == N_ && s_.brake) lo = std::max(lo, rlo(k)), hi = std::min(hi, rhi(k));
        if (n > 0 && k < 2 && !s_.stoppable) lo += extra(s_.fence_extra_m, n), hi -= extra(s_.fence_extra_m, n);
        xl[xi(n) + k] = lo;
        xu[xi(n) + k] = hi;
      }
      if (n < N_)
        for (int k = 0; k < nu_; ++k) xl[ui(n) + k] = ulo(k), xu[ui(n) + k] = uhi(k);
    }
    int r = 0;
    for (; r < N_ * nx_; ++r) gl[r] = gu[r] = 0.0;
    for (int i = 0; i < Lt_; ++i, ++r) gl[r] = -kInf, gu[r] = s_.pass_tolerance_m * s_.pass_tolerance_m;
    for (int n = 1; n <= N_; ++n)
      for (int j = 0; j < nobs_; ++j, ++r) {
        const double R = s_.keep_outs[static_cast<std::size_t>(j)].radius_m + extra(s_.keep_out_extra_m, n);
        gl[r] = R * R, gu[r] = kInf;
      }
    VectorXd clo, chi;
    m_.stage_bounds(clo, chi);
    for (int n = 0; n < N_; ++n)
      for (int k = 0; k < nst_; ++k, ++r) gl[r] = clo(k), gu[r] = chi(k);
    for (int n = 1; n <= N_; ++n)
      for (int k = 0; k < nstop_; ++k, ++r)
        gl[r] = s_.stop_lo(k) + extra(s_.fence_extra_m, n), gu[r] = s_.stop_hi(k) - extra(s_.fence_extra_m, n);
    VectorXd nlo, nhi;
    m_.node_bounds(nlo, nhi);
    for (int n = 1; n <= N_; ++n)
      for (int k = 0; k < nnode_; ++k, ++r) gl[r] = nlo(k), gu[r] = nhi(k);
    return true;
  }

  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) std::copy(z0_.data(), z0_.data() + n_, x);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number& f) override {
    f = 0.0;
    for (int i = 0; i < L_; ++i) f += leg_weight(i) * z[i];
    const double w = s_.smoothing / std::pow(m_.input_scale(), 2);
    for (int n = 0; n + 1 < N_; ++n)
      for (int k = 0; k < nu_; ++k) f += w * std::pow(z[ui(n + 1) + k] - z[ui(n) + k], 2);
    return true;
  }

  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number* g) override {
    std::fill(g, g + n_, 0.0);
    for (int i = 0; i < L_; ++i) g[i] = leg_weight(i);
    const double w = s_.smoothing / std::pow(m_.input_scale(), 2);
    for (int n = 0; n + 1 < N_; ++n)
      for (int k = 0; k < nu_; ++k) {
        const double d = 2 * w * (z[ui(n + 1) + k] - z[ui(n) + k]);
        g[ui(n + 1) + k] += d;
        g[ui(n) + k] -= d;
      }
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index, Ipopt::Number* g) override {
    VectorXd xn, s;
    MatrixXd A, B;
    int r = 0;
    for (int n = 0; n < N_; ++n, r += nx_) {
      xn = step_of(z, n);
      for (int k = 0; k < nx_; ++k) g[r + k] = xn(k) - z[xi(n + 1) + k];
    }
    for (int i = 0; i < Lt_; ++i, ++r) {
      const int n = (i + 1) * s_.M;
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k) d2 += std::pow(z[xi(n) + k] - s_.leg_targets[static_cast<std::size_t>(i)](k), 2);
      g[r] = d2;
    }
    for (int n = 1; n <= N_; ++n)
      for (int j = 0; j < nobs_; ++j, ++r) {
        const KeepOut& o = s_.keep_outs[static_cast<std::size_t>(j)];
        g[r] = std::pow(z[xi(n)] - o.x_m, 2) + std::pow(z[xi(n) + 1] - o.y_m, 2);
      }
    VectorXd c;
    MatrixXd J;
    for (int n = 0; n < N_; ++n) {
      m_.stage(Eigen::Map<const VectorXd>(z + ui(n), nu_), c, J);
      for (int k = 0; k < nst_; ++k, ++r) g[r] = c(k);
    }
    if (nstop_ > 0)
      for (int n = 1; n <= N_; ++n) {
        const StopPoint sp(z + xi(n), s_.stop_accel_mps2, s_.stop_lead_s);
        for (int k = 0; k < 2; ++k, ++r) g[r] = sp.g[k];
      }
    for (int n = 1; n <= N_; ++n) {
      m_.node(Eigen::Map<const VectorXd>(z + xi(n), nx_), c, J);
      for (int k = 0; k < nnode_; ++k, ++r) g[r] = c(k);
    }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (!values) {
      std::copy(jac_.rows().begin(), jac_.rows().end(), iRow);
      std::copy(jac_.cols().begin(), jac_.cols().end(), jCol);
      return true;
    }
    jac_.begin(values);
    jacobian_walk(z);
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number sigma, Ipopt::Index, const Ipopt::Number* lambda,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (!values) {
      std::copy(hess_.rows().begin(), hess_.rows().end(), iRow);
      std::copy(hess_.cols().begin(), hess_.cols().end(), jCol);
      return true;
    }
    hess_.begin(values);
    hessian_walk(z, sigma, lambda);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* z, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number* g, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    sol_.T.assign(z, z + L_);
    sol_.x.resize(static_cast<std::size_t>(N_ + 1));
    sol_.u.resize(static_cast<std::size_t>(N_));
    for (int n = 0; n <= N_; ++n) {
      sol_.x[static_cast<std::size_t>(n)] = Eigen::Map<const VectorXd>(z + xi(n), nx_);
      if (n < N_) sol_.u[static_cast<std::size_t>(n)] = Eigen::Map<const VectorXd>(z + ui(n), nu_);
    }
    std::vector<double> xl(static_cast<std::size_t>(n_)), xu(static_cast<std::size_t>(n_)),
        gl(static_cast<std::size_t>(m_rows_)), gu(static_cast<std::size_t>(m_rows_));
    get_bounds_info(n_, xl.data(), xu.data(), m_rows_, gl.data(), gu.data());
    double viol = 0.0;
    for (int r = 0; r < m_rows_; ++r) viol = std::max({viol, g[r] - gu[static_cast<std::size_t>(r)], gl[static_cast<std::size_t>(r)] - g[r]});
    for (int i = 0; i < n_; ++i) viol = std::max({viol, z[i] - xu[static_cast<std::size_t>(i)], xl[static_cast<std::size_t>(i)] - z[i]});
    sol_.max_violation = viol;
    sol_.ipopt_status = static_cast<int>(status);
  }

 private:
  static double extra(const std::vector<double>& e, int n) {
    return static_cast<std::size_t>(n) < e.size() ? e[static_cast<std::size_t>(n)] : 0.0;
  }
  int xi(int n) const { return L_ + n * (nx_ + nu_); }
  int ui(int n) const { return xi(n) + nx_; }
  int leg(int n) const { return std::min(n / s_.M, L_ - 1); }
  double leg_weight(int i) const { return (s_.brake && i == L_ - 1) ? s_.brake_weight : 1.0; }
  VectorXd step_of(const Ipopt::Number* z, int n) const {
    VectorXd xn, s;
    MatrixXd A, B;
    m_.step(Eigen::Map<const VectorXd>(z + xi(n), nx_), Eigen::Map<const VectorXd>(z + ui(n), nu_), z[leg(n)] / s_.M, xn,
            A, B, s);
    return xn;
  }

  void jacobian_walk(const Ipopt::Number* z) {
    VectorXd xn, s, c;
    MatrixXd A, B, J;
    int r = 0;
    for (int n = 0; n < N_; ++n, r += nx_) {
      const int T = leg(n);
      m_.step(Eigen::Map<const VectorXd>(z + xi(n), nx_), Eigen::Map<const VectorXd>(z + ui(n), nu_), z[T] / s_.M, xn, A,
              B, s);
      for (int i = 0; i < nx_; ++i) {
        jac_.add(r + i, T, s(i) / s_.M);
        for (int j = 0; j < nx_; ++j) jac_.add(r + i, xi(n) + j, A(i, j));
        for (int j = 0; j < nu_; ++j) jac_.add(r + i, ui(n) + j, B(i, j));
        jac_.add(r + i, xi(n + 1) + i, -1.0);
      }
    }
    for (int i = 0; i < Lt_; ++i, ++r) {
      const int n = (i + 1) * s_.M;
      for (int k = 0; k < 3; ++k)
        jac_.add(r, xi(n) + k, 2 * (z[xi(n) + k] - s_.leg_targets[static_cast<std::size_t>(i)](k)));
    }
    for (int n = 1; n <= N_; ++n)
      for (int j = 0; j < nobs_; ++j, ++r) {
        const KeepOut& o = s_.keep_outs[static_cast<std::size_t>(j)];
        jac_.add(r, xi(n), 2 * (z[xi(n)] - o.x_m));
        jac_.add(r, xi(n) + 1, 2 * (z[xi(n) + 1] - o.y_m));
      }
    for (int n = 0; n < N_; ++n) {
      m_.stage(Eigen::Map<const VectorXd>(z + ui(n), nu_), c, J);
      for (int k = 0; k < nst_; ++k, ++r)
        for (int j = 0; j < nu_; ++j) jac_.add(r, ui(n) + j, J(k, j));
    }
    if (nstop_ > 0)
      for (int n = 1; n <= N_; ++n) {
        const StopPoint sp(z + xi(n), s_.stop_accel_mps2, s_.stop_lead_s);
        for (int k = 0; k < 2; ++k, ++r) {
          jac_.add(r, xi(n) + k, 1.0);
          for (int j = 0; j < 2; ++j) jac_.add(r, xi(n) + 3 + j, sp.J[k][j]);
        }
      }
    for (int n = 1; n <= N_; ++n) {
      m_.node(Eigen::Map<const VectorXd>(z + xi(n), nx_), c, J);
      for (int k = 0; k < nnode_; ++k, ++r)
        for (std::size_t j = 0; j < node_cols_.size(); ++j) jac_.add(r, xi(n) + node_cols_[j], J(k, static_cast<int>(j)));
    }
  }

  void hessian_walk(const Ipopt::Number* z, double sigma, const Ipopt::Number* lambda) {
    MatrixXd H, Hs;
    const int nz = nx_ + nu_;
    const double w = sigma * s_.smoothing / std::pow(m_.input_scale(), 2);
    const int target_rows = N_ * nx_, keep_rows = target_rows + Lt_, stage_rows = keep_rows + N_ * nobs_;
    for (int n = 0; n < N_; ++n) {
      const int T = leg(n);
      const double h = z[T] / s_.M;
      m_.step_hessian(Eigen::Map<const VectorXd>(z + xi(n), nx_), Eigen::Map<const VectorXd>(z + ui(n), nu_), h,
                      Eigen::Map<const VectorXd>(lambda + n * nx_, nx_), H);
      for (int i = 0; i < nz; ++i) {
        for (int j = 0; j <= i; ++j) hess_.add_lower(xi(n) + i, xi(n) + j, H(i, j));
        hess_.add_lower(xi(n) + i, T, H(i, nz) / s_.M);
      }
      hess_.add_lower(T, T, H(nz, nz) / (s_.M * s_.M));
      if (nst_ > 0) {
        m_.stage_hessian(Eigen::Map<const VectorXd>(z + ui(n), nu_),
                         Eigen::Map<const VectorXd>(lambda + stage_rows + n * nst_, nst_), Hs);
        for (int i = 0; i < nu_; ++i)
          for (int j = 0; j <= i; ++j) hess_.add_lower(ui(n) + i, ui(n) + j, Hs(i, j));
      }
      if (n + 1 < N_)
        for (int k = 0; k < nu_; ++k) {
          hess_.add_lower(ui(n) + k, ui(n) + k, 2 * w);
          hess_.add_lower(ui(n + 1) + k, ui(n + 1) + k, 2 * w);
          hess_.add_lower(ui(n + 1) + k, ui(n) + k, -2 * w);
        }
    }
    for (int i = 0; i < Lt_; ++i) {
      const int n = (i + 1) * s_.M;
      for (int k = 0; k < 3; ++k) hess_.add_lower(xi(n) + k, xi(n) + k, 2 * lambda[target_rows + i]);
    }
    for (int n = 1; n <= N_; ++n)
      for (int j = 0; j < nobs_; ++j) {
        const double l = lambda[keep_rows + (n - 1) * nobs_ + j];
        hess_.add_lower(xi(n), xi(n), 2 * l);
        hess_.add_lower(xi(n) + 1, xi(n) + 1, 2 * l);
      }
    const int stop_rows = stage_rows + N_ * nst_;
    if (nstop_ > 0)
      for (int n = 1; n <= N_; ++n) {
        const StopPoint sp(z + xi(n), s_.stop_accel_mps2, s_.stop_lead_s);
        const double* l = lambda + stop_rows + (n - 1) * 2;
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j <= i; ++j)
            hess_.add_lower(xi(n) + 3 + i, xi(n) + 3 + j, l[0] * sp.H[0][i][j] + l[1] * sp.H[1][i][j]);
      }
    const int node_rows = stop_rows + N_ * nstop_;
    if (nnode_ > 0)
      for (int n = 1; n <= N_; ++n) {
        m_.node_hessian(Eigen::Map<const VectorXd>(z + xi(n), nx_),
                        Eigen::Map<const VectorXd>(lambda + node_rows + (n - 1) * nnode_, nnode_), Hs);
        for (std::size_t i = 0; i < node_cols_.size(); ++i)
          for (std::size_t j = 0; j <= i; ++j)
            hess_.add_lower(xi(n) + node_cols_[i], xi(n) + node_cols_[j],
                            Hs(static_cast<int>(i), static_cast<int>(j)));
      }
  }

  const LegModel& m_;
  const LegSetup& s_;
  int nx_, nu_, nst_, L_, Lt_, N_, nobs_, nstop_, nnode_;
  std::vector<int> node_cols_;
  int n_ = 0, m_rows_ = 0;
  VectorXd z0_;
  Sparse jac_, hess_;
  LegSolution sol_;
};

}  // namespace

std::unique_ptr<LegModel> point_mass_model(const models::VehicleParams& vp, double thrust_margin, double tilt_max_deg,
                                           double velocity_max_mps) {
  return std::make_unique<PointMass>(vp, thrust_margin, tilt_max_deg, velocity_max_mps);
}

std::unique_ptr<LegModel> quadrotor_model(const models::VehicleParams& vp, double thrust_margin, double tilt_max_deg,
                                          double rate_max_rps, double yaw_rate_max_rps, double velocity_max_mps) {
  return std::make_unique<Quadrotor>(vp, thrust_margin, tilt_max_deg, rate_max_rps, yaw_rate_max_rps, velocity_max_mps);
}

LegSolution solve_legs(const LegModel& model, const LegSetup& setup) {
  Ipopt::SmartPtr<MinTimeNlp> nlp = new MinTimeNlp(model, setup);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto o = app->Options();
  o->SetIntegerValue("print_level", std::getenv("VLRR_PLANNER_DEBUG") ? 5 : 0);
  o->SetStringValue("sb", "yes");
  if (setup.ldl) {
    ldl::register_ldl_as_ipopt_ma27();
    o->SetStringValue("linear_solver", "ma27");
    o->SetNumericValue("ma27_la_init_factor", 1.0);  // kkt_ldl asks for what it needs
    o->SetNumericValue("ma27_liw_init_factor", 1.0);
  } else {
    o->SetStringValue("linear_solver", "mumps");
  }
  if (std::getenv("VLRR_PLANNER_DEBUG")) o->SetStringValue("print_timing_statistics", "yes");
  o->SetStringValue("mu_strategy", "monotone");
  o->SetIntegerValue("max_iter", setup.max_iter);
  o->SetNumericValue("max_cpu_time", setup.max_cpu_time_s);
  o->SetNumericValue("tol", setup.tol);
  o->SetNumericValue("constr_viol_tol", 1e-7);
  o->SetNumericValue("acceptable_tol", 1e-4);
  o->SetNumericValue("acceptable_constr_viol_tol", 1e-6);
  o->SetStringValue("fixed_variable_treatment", "make_parameter");
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("planner: Ipopt initialisation failed");
  const auto t0 = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  LegSolution sol = nlp->solution();
  sol.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  sol.ipopt_status = static_cast<int>(st);
  sol.converged = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  if (auto stats = app->Statistics(); IsValid(stats)) sol.iterations = stats->IterationCount();
  return sol;
}

}  // namespace vlrr::planner::detail
