// Tests of the point-to-point NMPC: the NLP's derivatives against finite differences, the
// Ipopt solve (convergence, dynamics, bounds, warm start, keep-out, CVODE check), the
// controller's fallback and the preset/config loading. The closed-loop flight is in
// nmpc_flight_test.cpp (a separate, slower program).
//
// Determinism: the solver's time caps (CPU time of this thread) are the only input that
// depends on the machine; the solver tests raise them (uncapped()) so that a loaded
// machine gives the same iterates. No test asserts on a time.
#include <gtest/gtest.h>

#include <IpReturnCodes.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "participants/lib/base/config.hpp"
#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"
#include "participants/lib/nmpc/ocp.hpp"
#include "participants/lib/nmpc/ocp_nlp.hpp"
#include "participants/lib/nmpc/params.hpp"

namespace vlrr::nmpc {
namespace {

using models::kNu;
using models::kNx;
using models::kP;
using models::kQ;
using models::kV;
using models::kW;

// The solver options of a preset with the time caps out of the way (iteration caps kept).
NmpcParams uncapped(NmpcParams p) {
  p.solver.max_cpu_time_s = 30.0;
  p.solver.max_cpu_time_cold_s = 30.0;
  return p;
}

bool converged_status(int s) { return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level; }

// z-axis of the body in the world frame (thrust direction) of a state's quaternion.
Eigen::Vector3d thrust_axis_W(const models::State& x) {
  const double w = x[kQ], qx = x[kQ + 1], qy = x[kQ + 2], qz = x[kQ + 3];
  return {2 * (qx * qz + w * qy), 2 * (qy * qz - w * qx), 1 - 2 * (qx * qx + qy * qy)};
}

// ---------------------------------------------------------------------------------------
// Derivatives of the NLP against central finite differences.

struct DerivCase {
  std::string preset;
  std::string initial_state;  // bounds | equality
  std::string hessian;        // exact | gauss_newton
  bool drag = false;          // the vehicle's drag modelled (the fast preset's model_drag)
};

void PrintTo(const DerivCase& c, std::ostream* os) {
  *os << c.preset << "/" << c.initial_state << "/" << c.hessian << (c.drag ? "/drag" : "");
}

std::string case_name(const testing::TestParamInfo<DerivCase>& info) {
  return info.param.preset + "_" + info.param.initial_state + "_" + info.param.hessian + (info.param.drag ? "_drag" : "");
}

class NlpDerivatives : public testing::TestWithParam<DerivCase> {
 protected:
  void SetUp() override {
    const DerivCase& c = GetParam();
    params_ = nmpc_preset(c.preset);
    params_.solver.initial_state = c.initial_state;
    params_.solver.hessian = c.hessian;
    // A terminal cost in every case, so that the terminal Hessian block is not all zero.
    if (params_.ocp.terminal_factor == 0.0) params_.ocp.terminal_factor = 1.5;
    // ... and an obstacle penalty (the fast preset has none: its keep-outs are hard rows).
    if (params_.ocp.obstacle_gain == 0.0) params_.ocp.obstacle_gain = 2.0;
    if (c.drag) vehicle_.drag_coeff_N_per_mps = {0.25, 0.25, 0.35};
    // Another vehicle's NLP first, on this thread: one whose motors give no torque has fewer
    // Jacobian entries (the rates do not depend on the forces), and its sparsity must not be
    // the one this NLP is given (the model's pattern is cached per thread).
    models::VehicleParams no_torque = vehicle_;
    no_torque.l_x_m = no_torque.l_y_m = no_torque.k_t_m = 0.0;
    OcpSolver(params_.ocp, params_.solver, no_torque).nlp();
    solver_ = std::make_unique<OcpSolver>(params_.ocp, params_.solver, vehicle_);
    OcpWorld world;
    // Two obstacles near the random nodes below: penalty and keep-out rows both matter.
    world.obstacles.push_back({0.30, 0.20, 0.10, 1.8});
    world.obstacles.push_back({-0.25, -0.30, 0.10, 1.8});
    solver_->set_world(world);
    OcpNlp& nlp = solver_->nlp();
    const int N = nlp.N();

    std::mt19937_64 rng(20240607);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    models::State x_meas = models::hover_state(Eigen::Vector3d(0.1, -0.1, 1.0));
    nlp.set_measured_state(x_meas);
    Reference ref = Reference::hover_at(Eigen::Vector3d(1.0, -0.5, 1.2), N);
    for (int k = 0; k <= N; ++k) {
      ref.position_scale[static_cast<std::size_t>(k)] = 1.0 + 0.3 * k;
      ref.velocity_scale[static_cast<std::size_t>(k)] = 0.5 + 0.1 * k;
      if (k > N / 2) ref.p_W[static_cast<std::size_t>(k)] = Eigen::Vector3d(-0.8, 1.1, 1.0);
    }
    nlp.set_reference(ref);

    // A random feasible-ish point: nodes within 0.6 m of the obstacles, moderate speeds,
    // attitudes near level, motor forces inside their limits.
    z_.assign(static_cast<std::size_t>(nlp.n()), 0.0);
    for (int k = 0; k <= N; ++k) {
      double* x = z_.data() + OcpNlp::xi(k);
      x[kP + 0] = 0.6 * uni(rng);
      x[kP + 1] = 0.6 * uni(rng);
      x[kP + 2] = 1.0 + 0.2 * uni(rng);
      for (int i = 0; i < 3; ++i) x[kV + i] = 1.5 * uni(rng);
      Eigen::Vector4d q(1.0, 0.25 * uni(rng), 0.25 * uni(rng), 0.25 * uni(rng));
      q.normalize();
      for (int i = 0; i < 4; ++i) x[kQ + i] = q[i];
      for (int i = 0; i < 3; ++i) x[kW + i] = 2.0 * uni(rng);
      if (k < N)
        for (int i = 0; i < kNu; ++i)
          z_[static_cast<std::size_t>(OcpNlp::ui(k) + i)] =
              vehicle_.motor_force_max_N * (0.5 + 0.4 * uni(rng));
    }
    lambda_.assign(static_cast<std::size_t>(nlp.m()), 0.0);
    for (int r = 0; r < nlp.m(); ++r)
      lambda_[static_cast<std::size_t>(r)] = r < nlp.m() - nlp.keep_out_rows() ? uni(rng) : 0.5 * (1.0 + uni(rng));
  }

  double f(const std::vector<double>& z) {
    double v = 0.0;
    EXPECT_TRUE(solver_->nlp().eval_f(solver_->nlp().n(), z.data(), true, v));
    return v;
  }
  std::vector<double> grad(const std::vector<double>& z) {
    std::vector<double> g(z.size());
    EXPECT_TRUE(solver_->nlp().eval_grad_f(solver_->nlp().n(), z.data(), true, g.data()));
    return g;
  }
  std::vector<double> g(const std::vector<double>& z) {
    OcpNlp& nlp = solver_->nlp();
    std::vector<double> out(static_cast<std::size_t>(nlp.m()));
    EXPECT_TRUE(nlp.eval_g(nlp.n(), z.data(), true, nlp.m(), out.data()));
    return out;
  }
  // Dense m×n Jacobian (row-major) from the sparse triplets; duplicates add up.
  std::vector<double> jac(const std::vector<double>& z) {
    OcpNlp& nlp = solver_->nlp();
    const int n = nlp.n(), m = nlp.m(), nnz = nlp.nnz_jac();
    std::vector<Ipopt::Index> ir(static_cast<std::size_t>(nnz)), jc(static_cast<std::size_t>(nnz));
    std::vector<double> v(static_cast<std::size_t>(nnz));
    EXPECT_TRUE(nlp.eval_jac_g(n, nullptr, true, m, nnz, ir.data(), jc.data(), nullptr));
    EXPECT_TRUE(nlp.eval_jac_g(n, z.data(), true, m, nnz, nullptr, nullptr, v.data()));
    std::vector<double> dense(static_cast<std::size_t>(m) * static_cast<std::size_t>(n), 0.0);
    for (int e = 0; e < nnz; ++e) {
      EXPECT_GE(ir[static_cast<std::size_t>(e)], 0);
      EXPECT_LT(ir[static_cast<std::size_t>(e)], m);
      EXPECT_GE(jc[static_cast<std::size_t>(e)], 0);
      EXPECT_LT(jc[static_cast<std::size_t>(e)], n);
      dense[static_cast<std::size_t>(ir[static_cast<std::size_t>(e)]) * static_cast<std::size_t>(n) +
            static_cast<std::size_t>(jc[static_cast<std::size_t>(e)])] += v[static_cast<std::size_t>(e)];
    }
    return dense;
  }
  // σ∇f + Σ λ_r ∇g_r, with the multipliers of the dynamics rows zeroed if dyn is false.
  std::vector<double> lagrangian_grad(const std::vector<double>& z, double sigma, bool dyn) {
    OcpNlp& nlp = solver_->nlp();
    const int n = nlp.n(), m = nlp.m();
    const int first_ko = m - nlp.keep_out_rows();
    std::vector<double> out = grad(z);
    for (double& e : out) e *= sigma;
    const std::vector<double> J = jac(z);
    for (int r = 0; r < m; ++r) {
      const bool dyn_row = r < first_ko;
      const double l = dyn_row && !dyn ? 0.0 : lambda_[static_cast<std::size_t>(r)];
      if (l == 0.0) continue;
      for (int c = 0; c < n; ++c)
        out[static_cast<std::size_t>(c)] += l * J[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)];
    }
    return out;
  }
  static double step(double v) { return 1e-6 * std::max(1.0, std::abs(v)); }

  NmpcParams params_;
  models::VehicleParams vehicle_;
  std::unique_ptr<OcpSolver> solver_;
  std::vector<double> z_, lambda_;
};

TEST_P(NlpDerivatives, GivenRandomPointWithObstaclesWhenGradientEvaluatedThenMatchesCentralDifferences) {
  OcpNlp& nlp = solver_->nlp();
  ASSERT_GT(nlp.keep_out_rows(), 0);
  const std::vector<double> gr = grad(z_);
  double worst = 0.0;
  int worst_i = -1;
  for (int i = 0; i < nlp.n(); ++i) {
    std::vector<double> zp = z_, zm = z_;
    const double h = step(z_[static_cast<std::size_t>(i)]);
    zp[static_cast<std::size_t>(i)] += h;
    zm[static_cast<std::size_t>(i)] -= h;
    const double fd = (f(zp) - f(zm)) / (2 * h);
    const double err = std::abs(fd - gr[static_cast<std::size_t>(i)]) / (1.0 + std::abs(fd));
    if (err > worst) {
      worst = err;
      worst_i = i;
    }
  }
  EXPECT_LT(worst, 1e-6) << "variable " << worst_i;
  // The obstacle penalty is not negligible at this point (else its gradient went untested).
  NmpcParams no_pen = params_;
  no_pen.ocp.obstacle_gain = 0.0;
  OcpSolver other(no_pen.ocp, no_pen.solver, vehicle_);
  double f_without = 0.0;
  other.nlp().configure(OcpWorld{});
  // Same reference as the fixture so only the penalty differs.
  Reference ref = Reference::hover_at(Eigen::Vector3d(1.0, -0.5, 1.2), nlp.N());
  for (int k = 0; k <= nlp.N(); ++k) {
    ref.position_scale[static_cast<std::size_t>(k)] = 1.0 + 0.3 * k;
    ref.velocity_scale[static_cast<std::size_t>(k)] = 0.5 + 0.1 * k;
    if (k > nlp.N() / 2) ref.p_W[static_cast<std::size_t>(k)] = Eigen::Vector3d(-0.8, 1.1, 1.0);
  }
  other.nlp().set_reference(ref);
  ASSERT_TRUE(other.nlp().eval_f(other.nlp().n(), z_.data(), true, f_without));
  EXPECT_GT(f(z_) - f_without, 1.0) << "penalty contribution";
}

TEST_P(NlpDerivatives, GivenRandomPointWithObstaclesWhenJacobianEvaluatedThenMatchesCentralDifferencesAndSparsity) {
  OcpNlp& nlp = solver_->nlp();
  const int n = nlp.n(), m = nlp.m();
  ASSERT_GT(nlp.keep_out_rows(), 0);
  const std::vector<double> J = jac(z_);
  double worst = 0.0;
  int worst_r = -1, worst_c = -1;
  for (int c = 0; c < n; ++c) {
    std::vector<double> zp = z_, zm = z_;
    const double h = step(z_[static_cast<std::size_t>(c)]);
    zp[static_cast<std::size_t>(c)] += h;
    zm[static_cast<std::size_t>(c)] -= h;
    const std::vector<double> gp = g(zp), gm = g(zm);
    for (int r = 0; r < m; ++r) {
      const double fd = (gp[static_cast<std::size_t>(r)] - gm[static_cast<std::size_t>(r)]) / (2 * h);
      const double a = J[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)];
      // Also catches entries missing from the sparsity (a == 0 where fd is not).
      const double err = std::abs(fd - a) / (1.0 + std::abs(fd));
      if (err > worst) {
        worst = err;
        worst_r = r;
        worst_c = c;
      }
    }
  }
  EXPECT_LT(worst, 1e-6) << "row " << worst_r << " column " << worst_c;
  // The keep-out rows are d² − (chord factor·dt·|v_xy|)² at the nodes: check one value
  // against its definition.
  const std::vector<double> gv = g(z_);
  const int k = params_.ocp.keep_out_first_node;
  const double dx = z_[static_cast<std::size_t>(OcpNlp::xi(k) + kP)] - 0.30;
  const double dy = z_[static_cast<std::size_t>(OcpNlp::xi(k) + kP + 1)] - 0.20;
  const double vx = z_[static_cast<std::size_t>(OcpNlp::xi(k) + kV)];
  const double vy = z_[static_cast<std::size_t>(OcpNlp::xi(k) + kV + 1)];
  const double c = params_.ocp.keep_out_chord_factor * params_.ocp.dt_s;
  EXPECT_NEAR(gv[static_cast<std::size_t>(m - nlp.keep_out_rows())], dx * dx + dy * dy - c * c * (vx * vx + vy * vy),
              1e-12);
}

TEST_P(NlpDerivatives, GivenRandomPointAndMultipliersWhenHessianEvaluatedThenMatchesDifferencesOfLagrangianGradient) {
  OcpNlp& nlp = solver_->nlp();
  const int n = nlp.n(), m = nlp.m(), nnz = nlp.nnz_hess();
  const double sigma = 0.7;
  const bool exact = GetParam().hessian == "exact";
  std::vector<Ipopt::Index> ir(static_cast<std::size_t>(nnz)), jc(static_cast<std::size_t>(nnz));
  std::vector<double> v(static_cast<std::size_t>(nnz));
  ASSERT_TRUE(nlp.eval_h(n, nullptr, true, sigma, m, nullptr, true, nnz, ir.data(), jc.data(), nullptr));
  ASSERT_TRUE(nlp.eval_h(n, z_.data(), true, sigma, m, lambda_.data(), true, nnz, nullptr, nullptr, v.data()));
  std::vector<double> H(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  auto at = [&](int r, int c) -> double& {
    return H[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)];
  };
  for (int e = 0; e < nnz; ++e) {
    const int r = ir[static_cast<std::size_t>(e)], c = jc[static_cast<std::size_t>(e)];
    ASSERT_GE(r, c) << "Ipopt wants the lower triangle";
    at(r, c) += v[static_cast<std::size_t>(e)];
    if (r != c) at(c, r) += v[static_cast<std::size_t>(e)];
  }
  // Gauss-Newton: the cost and keep-out curvature only (dynamics multipliers dropped).
  double worst = 0.0, largest = 0.0;
  int worst_r = -1, worst_c = -1;
  for (int c = 0; c < n; ++c) {
    std::vector<double> zp = z_, zm = z_;
    const double h = step(z_[static_cast<std::size_t>(c)]);
    zp[static_cast<std::size_t>(c)] += h;
    zm[static_cast<std::size_t>(c)] -= h;
    const std::vector<double> lp = lagrangian_grad(zp, sigma, exact), lm = lagrangian_grad(zm, sigma, exact);
    for (int r = 0; r < n; ++r) {
      const double fd = (lp[static_cast<std::size_t>(r)] - lm[static_cast<std::size_t>(r)]) / (2 * h);
      const double err = std::abs(fd - at(r, c)) / (1.0 + std::abs(fd));
      largest = std::max(largest, std::abs(fd));
      if (err > worst) {
        worst = err;
        worst_r = r;
        worst_c = c;
      }
    }
  }
  EXPECT_LT(worst, 1e-5) << "entry (" << worst_r << ", " << worst_c << ")";
  EXPECT_GT(largest, 1.0);
  if (exact) {
    // The model's curvature is there: the exact Hessian differs from the cost-only one.
    double diff = 0.0;
    for (int c = 0; c < n; ++c) {
      std::vector<double> zp = z_, zm = z_;
      const double h = step(z_[static_cast<std::size_t>(c)]);
      zp[static_cast<std::size_t>(c)] += h;
      zm[static_cast<std::size_t>(c)] -= h;
      const std::vector<double> lp = lagrangian_grad(zp, sigma, false), lm = lagrangian_grad(zm, sigma, false);
      for (int r = 0; r < n; ++r)
        diff = std::max(diff, std::abs((lp[static_cast<std::size_t>(r)] - lm[static_cast<std::size_t>(r)]) / (2 * h) - at(r, c)));
    }
    EXPECT_GT(diff, 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, NlpDerivatives,
                         testing::Values(DerivCase{"paper", "bounds", "exact"}, DerivCase{"default", "bounds", "exact"},
                                         DerivCase{"paper", "equality", "exact"},
                                         DerivCase{"default", "bounds", "gauss_newton"},
                                         DerivCase{"fast", "bounds", "exact", true}),
                         case_name);

// GIVEN each preset WHEN made real-time (the DDS node) THEN it plans on a worker and no solve
// may take longer than a warm one's cap: a cold solve of 0.5 s stalled the loop over DDS.
TEST(NmpcParams, GivenPresetWhenMadeRealtimeThenPlansAsyncAndColdSolvesCappedAsWarm) {
  for (const auto& name : nmpc_preset_names()) {
    const NmpcParams lockstep = nmpc_preset(name);
    const NmpcParams rt = realtime_params(lockstep);
    EXPECT_TRUE(rt.reference.plan_async) << name;
    EXPECT_LE(rt.solver.max_cpu_time_cold_s, rt.solver.max_cpu_time_s) << name;
    EXPECT_EQ(rt.solver.max_cpu_time_s, lockstep.solver.max_cpu_time_s) << name;
    EXPECT_FALSE(lockstep.reference.plan_async) << name << ": lockstep flights plan synchronously";
  }
}

TEST(Nlp, GivenLimitedMemoryHessianWhenSizedThenNoHessianEntries) {
  NmpcParams p = nmpc_preset("paper");
  p.solver.hessian = "limited_memory";
  const models::VehicleParams vp;
  OcpSolver s(p.ocp, p.solver, vp);
  EXPECT_EQ(s.nlp().nnz_hess(), 0);
  EXPECT_EQ(s.num_variables(), 17 * p.ocp.N + 13);
  EXPECT_EQ(s.num_constraints(), 13 * p.ocp.N);
}

TEST(Nlp, GivenObstaclesWhenConfiguredThenOneKeepOutRowPerObstacleAndNode) {
  NmpcParams p = nmpc_preset("default");
  const models::VehicleParams vp;
  OcpSolver s(p.ocp, p.solver, vp);
  OcpWorld w;
  w.obstacles.push_back({0.0, 0.0, 0.1, 1.8});
  w.obstacles.push_back({1.0, 0.0, 0.1, 1.8});
  w.obstacles.push_back({0.0, 1.0, 0.1, 1.8});
  s.set_world(w);
  EXPECT_EQ(s.nlp().keep_out_rows(), 3 * (p.ocp.N - p.ocp.keep_out_first_node + 1));
  std::vector<double> xl, xu, gl, gu;
  s.nlp().bounds(xl, xu, gl, gu);
  const double r = 0.1 + vp.radius_m + p.ocp.keep_out_margin_m;
  EXPECT_NEAR(gl.back(), r * r, 1e-12);
  EXPECT_GE(gu.back(), 1e19);
}

// ---------------------------------------------------------------------------------------
// Solves.

struct Solved {
  NmpcParams params;
  models::VehicleParams vehicle;
  std::unique_ptr<OcpSolver> solver;
  models::State x0;
  Reference ref;
  SolveResult cold;
};

// A cold solve from hover at (0, 0, 1) to a target 1 m away (diagonal in the plane).
Solved solve_hover_to(const std::string& preset, const OcpWorld& world = {}) {
  Solved s;
  s.params = uncapped(nmpc_preset(preset));
  s.solver = std::make_unique<OcpSolver>(s.params.ocp, s.params.solver, s.vehicle);
  s.solver->set_world(world);
  s.x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
  s.ref = Reference::hover_at(Eigen::Vector3d(0.6, 0.8, 1.0), s.params.ocp.N);
  s.cold = s.solver->solve(0.0, s.x0, s.ref);
  return s;
}

class PresetSolve : public testing::TestWithParam<std::string> {};

TEST_P(PresetSolve, GivenHover1mFromTargetWhenSolvedThenConvergesTowardTargetOnDynamicsAndBounds) {
  Solved s = solve_hover_to(GetParam());
  const SolveResult& r = s.cold;
  EXPECT_TRUE(converged_status(r.ipopt_status)) << r.text << " (" << r.ipopt_status << ")";
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.usable);
  EXPECT_GT(r.iterations, 0);
  const Plan& plan = s.solver->plan();
  const int N = s.params.ocp.N;
  ASSERT_EQ(plan.x.size(), static_cast<std::size_t>(N + 1));
  ASSERT_EQ(plan.u.size(), static_cast<std::size_t>(N));
  EXPECT_DOUBLE_EQ(plan.dt_s, s.params.ocp.dt_s);
  EXPECT_LT((plan.x[0] - s.x0).cwiseAbs().maxCoeff(), 1e-9) << "node 0 is the measured state";

  // The first input tilts the thrust toward the target (and the plan ends closer).
  const Eigen::Vector3d to_target = (s.ref.p_W[0] - s.x0.segment<3>(kP)).normalized();
  const models::State x1 = models::rk4_step(s.vehicle, s.x0, plan.u[0], plan.dt_s);
  const Eigen::Vector3d tilt = thrust_axis_W(x1) - Eigen::Vector3d::UnitZ();
  ASSERT_GT(tilt.norm(), 1e-4);
  EXPECT_GT(tilt.normalized().dot(to_target), 0.9) << tilt.transpose();
  EXPECT_GT(plan.x[3].segment<3>(kV).dot(to_target), 0.1);
  EXPECT_LT((plan.x[static_cast<std::size_t>(N)].segment<3>(kP) - s.ref.p_W[0]).norm(), 0.5);

  // The plan is a trajectory of the RK4 model, and the forces respect the motor limits.
  double dyn = 0.0;
  for (int k = 0; k < N; ++k) {
    const models::State pred = models::rk4_step(s.vehicle, plan.x[static_cast<std::size_t>(k)],
                                                plan.u[static_cast<std::size_t>(k)], plan.dt_s);
    dyn = std::max(dyn, (pred - plan.x[static_cast<std::size_t>(k + 1)]).cwiseAbs().maxCoeff());
    for (int i = 0; i < kNu; ++i) {
      EXPECT_GE(plan.u[static_cast<std::size_t>(k)][i], s.vehicle.motor_force_min_N - 1e-8);
      EXPECT_LE(plan.u[static_cast<std::size_t>(k)][i], s.vehicle.motor_force_max_N + 1e-8);
    }
  }
  EXPECT_LT(dyn, 1e-4);
  EXPECT_LE(r.max_violation, 1e-4);
}

TEST_P(PresetSolve, GivenConvergedSolveWhenSolvedAgainOneTickLaterThenWarmStartNeedsFewerIterations) {
  Solved s = solve_hover_to(GetParam());
  ASSERT_TRUE(s.cold.converged) << s.cold.text;
  const double tick = 0.01;
  const models::State x_next = models::rk4_step(s.vehicle, s.x0, s.solver->plan().u[0], tick);
  const WarmStart after_cold = s.solver->warm_start();
  const SolveResult warm = s.solver->solve(tick, x_next, s.ref);
  EXPECT_TRUE(warm.converged) << warm.text;
  EXPECT_LT(warm.iterations, s.cold.iterations) << "cold " << s.cold.iterations << ", warm " << warm.iterations;
  RecordProperty("cold_iterations", s.cold.iterations);
  RecordProperty("warm_iterations", warm.iterations);
  EXPECT_DOUBLE_EQ(s.solver->plan().t0_s, tick);
  // Restoring the cold solve's warm start (as bench-nmpc does) replays the same warm solve.
  const WarmStart after_warm = s.solver->warm_start();
  EXPECT_TRUE(after_warm.have);
  s.solver->set_warm_start(after_cold);
  const SolveResult again = s.solver->solve(tick, x_next, s.ref);
  EXPECT_EQ(again.iterations, warm.iterations);
  EXPECT_EQ(s.solver->plan().u[0], after_warm.plan.u[0]);
}

TEST_P(PresetSolve, GivenConvergedPlanWhenCheckedWithCvodeThenWithinFewCentimetres) {
  Solved s = solve_hover_to(GetParam());
  ASSERT_TRUE(s.cold.converged) << s.cold.text;
  const double dev = validate_plan_cvode(s.vehicle, s.x0, s.solver->plan());
  EXPECT_TRUE(std::isfinite(dev));
  EXPECT_LT(dev, 0.01) << "RK4 plan vs CVODE, m";
  RecordProperty("cvode_deviation_mm", std::to_string(1e3 * dev));
}

TEST_P(PresetSolve, GivenTargetBehindObstacleWhenSolvedThenPlanStaysOutOfKeepOut) {
  // With the preset's penalty, and with the hard keep-out alone (penalty gain 0).
  for (const bool penalty : {true, false}) {
    SCOPED_TRACE(penalty ? "with penalty" : "keep-out constraint only");
    OcpWorld world;
    // On the straight line from the start to the target, slightly off it (no tie to break).
    const world::Obstacle ob{0.60, 0.03, 0.10, 1.8};
    world.obstacles.push_back(ob);
    NmpcParams p = uncapped(nmpc_preset(GetParam()));
    if (!penalty) p.ocp.obstacle_gain = 0.0;
    const models::VehicleParams vehicle;
    OcpSolver solver(p.ocp, p.solver, vehicle);
    solver.set_world(world);
    models::State x = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
    const Reference ref = Reference::hover_at(Eigen::Vector3d(1.3, 0.0, 1.0), p.ocp.N);
    const double keep_out = ob.radius_m + vehicle.radius_m;  // without the margin
    auto dist = [&](const models::State& s) { return std::hypot(s[kP] - ob.x_m, s[kP + 1] - ob.y_m); };
    double t = 0.0;
    double closest_plan = std::numeric_limits<double>::infinity();
    double closest_flown = std::numeric_limits<double>::infinity();
    int accepted = 0;
    // Solves every 0.1 s along the way, flying the accepted plan on the model in between
    // (as the controller would: a solve that is not usable leaves the previous plan), so
    // that the plans near and beside the obstacle are checked too.
    const int solves = 25;
    for (int i = 0; i < solves; ++i) {
      const SolveResult r = solver.solve(t, x, ref);
      if (i == 0) {
        ASSERT_TRUE(r.converged) << r.text;
      }
      if (r.usable) {
        ++accepted;
        const Plan& plan = solver.plan();
        // Every node, and the RK4 path between nodes (10 sub-steps), outside the keep-out.
        double closest = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < plan.u.size(); ++k) {
          models::State xs = plan.x[k];
          for (int j = 0; j <= 10; ++j) {
            closest = std::min(closest, dist(xs));
            xs = models::rk4_step(vehicle, xs, plan.u[k], plan.dt_s / 10);
          }
        }
        EXPECT_GT(closest, keep_out - 0.01) << "solve " << i;
        closest_plan = std::min(closest_plan, closest);
      }
      for (int j = 0; j < 10; ++j) {
        x = models::rk4_step(vehicle, x, solver.plan_input_at(t), 0.01);
        t += 0.01;
        closest_flown = std::min(closest_flown, dist(x));
      }
    }
    EXPECT_GE(accepted, solves - 3);
    EXPECT_GT(closest_flown, keep_out - 0.01);
    // It does get past the obstacle toward the target, around it.
    EXPECT_GT(x[kP], ob.x_m + 0.3) << x.segment<3>(kP).transpose();
    RecordProperty(penalty ? "closest_m" : "closest_no_penalty_m", std::to_string(closest_plan));
    RecordProperty(penalty ? "accepted" : "accepted_no_penalty", accepted);
  }
}

INSTANTIATE_TEST_SUITE_P(Nmpc, PresetSolve, testing::Values("paper", "default"),
                         [](const testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(OcpSolver, GivenNonFiniteMeasuredStateWhenSolvedThenNotUsableAndPlanKept) {
  Solved s = solve_hover_to("paper");
  ASSERT_TRUE(s.cold.usable);
  const Plan before = s.solver->plan();
  models::State bad = s.x0;
  bad[kV] = std::numeric_limits<double>::quiet_NaN();
  const SolveResult r = s.solver->solve(0.01, bad, s.ref);
  EXPECT_FALSE(r.usable);
  EXPECT_FALSE(r.converged);
  EXPECT_DOUBLE_EQ(s.solver->plan().t0_s, before.t0_s);
  EXPECT_EQ(s.solver->plan().u[0], before.u[0]);
}

// After a target switch, solves capped at 2 iterations: continued from the capped iterate
// they converge within a few ticks; restarted from the accepted solution every time, the
// same 2 iterations repeat and none converges.
TEST(OcpSolver, GivenCappedSolvesAfterTargetSwitchWhenContinuedThenConvergeOverTicks) {
  for (const bool cont : {true, false}) {
    SCOPED_TRACE(cont ? "continue_capped" : "restart from accepted");
    NmpcParams p = uncapped(nmpc_preset("paper"));
    p.solver.max_iter = 2;
    p.solver.continue_capped = cont;
    const models::VehicleParams vp;
    OcpSolver solver(p.ocp, p.solver, vp);
    const models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1));
    ASSERT_TRUE(solver.solve(0.0, x0, Reference::hover_at(Eigen::Vector3d(0.3, 0, 1), p.ocp.N)).converged);
    const Plan first = solver.plan();
    const Reference far = Reference::hover_at(Eigen::Vector3d(-1.5, 1.5, 1.2), p.ocp.N);
    int converged_at = -1;
    for (int i = 0; i < 15 && converged_at < 0; ++i) {
      const SolveResult r = solver.solve(0.0, x0, far);
      if (r.converged) converged_at = i;
      else EXPECT_EQ(r.ipopt_status, Ipopt::Maximum_Iterations_Exceeded) << r.text;
    }
    if (cont) {
      EXPECT_GE(converged_at, 1);
      // The accepted plan now flies toward the new target.
      EXPECT_LT(solver.plan().x.back()[kP], -0.2);
    } else {
      EXPECT_EQ(converged_at, -1);
      EXPECT_EQ(solver.plan().u[0], first.u[0]) << "only usable solves change the plan";
    }
    RecordProperty(cont ? "converged_at_continued" : "converged_at_restarted", converged_at);
  }
}

TEST(OcpSolver, GivenWarmStartWhenAcceptableIterIsOneThenFewerIterationsAndAsFeasible) {
  // The same warm solve (a tick after a converged cold solve) with acceptable_iter 1 (the
  // presets) and 15 (Ipopt's default): the first stops once the iterate is acceptable
  // instead of lowering mu for one more iteration; its plan is as feasible and nearly the same.
  NmpcParams p = uncapped(nmpc_preset("paper"));
  const models::VehicleParams vp;
  ASSERT_EQ(p.solver.acceptable_iter, 1);
  OcpSolver early(p.ocp, p.solver, vp);
  p.solver.acceptable_iter = 15;
  OcpSolver strict(p.ocp, p.solver, vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1));
  const Reference ref = Reference::hover_at(Eigen::Vector3d(0.6, 0.8, 1.0), p.ocp.N);
  ASSERT_TRUE(early.solve(0.0, x0, ref).converged);
  strict.set_warm_start(early.warm_start());
  const models::State x1 = models::rk4_step(vp, x0, early.plan().u[0], 0.01);
  const SolveResult a = early.solve(0.01, x1, ref);
  const SolveResult b = strict.solve(0.01, x1, ref);
  ASSERT_TRUE(a.converged) << a.text;
  ASSERT_TRUE(b.converged) << b.text;
  EXPECT_LT(a.iterations, b.iterations);
  EXPECT_LE(a.max_violation, p.solver.acceptable_constr_viol_tol);
  EXPECT_LT((early.plan().u[0] - strict.plan().u[0]).cwiseAbs().maxCoeff(), 0.05) << "[N]";
  RecordProperty("iterations_acceptable_1", a.iterations);
  RecordProperty("iterations_acceptable_15", b.iterations);
}

TEST(OcpSolver, GivenVehicleCommittedIntoKeepOutMarginWhenSolvedThenFeasibleFromNodeTwo) {
  // 1 cm outside the keep-out radius, flying at 0.6 m/s straight at the obstacle: node 1 is
  // inside whatever the inputs do. Constraining nodes 2..N (the presets) leaves a feasible
  // NLP that brakes and turns away; constraining node 1 too makes it infeasible.
  const models::VehicleParams vp;
  OcpWorld world;
  world.obstacles.push_back({0.0, 0.0, 0.10, 1.8});
  NmpcParams p = uncapped(nmpc_preset("paper"));
  ASSERT_EQ(p.ocp.keep_out_first_node, 2);
  const double r = 0.10 + vp.radius_m + p.ocp.keep_out_margin_m;
  models::State x0 = models::hover_state(Eigen::Vector3d(-(r + 0.01), 0.0, 1.0));
  x0[models::kV] = 0.6;
  const Reference ref = Reference::hover_at(Eigen::Vector3d(-(r + 0.01), 1.5, 1.0), p.ocp.N);
  auto dist = [](const models::State& x) { return std::hypot(x[kP], x[kP + 1]); };
  {
    OcpSolver s(p.ocp, p.solver, vp);
    s.set_world(world);
    const SolveResult res = s.solve(0.0, x0, ref);
    ASSERT_TRUE(res.converged) << res.text;
    const Plan& plan = s.plan();
    EXPECT_LT(dist(plan.x[1]), r - 0.03) << "node 1 is committed inside the band";
    for (std::size_t k = 2; k < plan.x.size(); ++k) EXPECT_GE(dist(plan.x[k]), r - 1e-4) << "node " << k;
  }
  {
    p.ocp.keep_out_first_node = 1;
    OcpSolver s(p.ocp, p.solver, vp);
    s.set_world(world);
    const SolveResult res = s.solve(0.0, x0, ref);
    EXPECT_FALSE(res.usable) << res.text;
  }
}

TEST(OcpSolver, GivenVehicleOnTheFloorWhenSolvedThenClimbBoundIsReachableAndPlanTakesOff) {
  // On the floor at rest (a lab's take-off, or a vehicle the motors' cut brought down):
  // one dt of full thrust lifts it ~0.1 m, so a flat 0.25 m bound on node 1 is infeasible
  // and the vehicle could never leave the floor. Below the minimum altitude the bound is
  // the climb of OcpParams::climb_accel_mps2 from the measured height and velocity.
  const models::VehicleParams vp;
  for (const std::string preset : {"paper", "default"}) {
    SCOPED_TRACE(preset);
    NmpcParams p = uncapped(nmpc_preset(preset));
    OcpSolver s(p.ocp, p.solver, vp);
    s.set_world(OcpWorld{});
    const models::State x0 = models::hover_state(Eigen::Vector3d(0.3, -0.2, 0.0));
    const Reference ref = Reference::hover_at(Eigen::Vector3d(0.3, -0.2, 1.0), p.ocp.N);
    const SolveResult res = s.solve(0.0, x0, ref);
    ASSERT_TRUE(res.usable) << res.text << " (violation " << res.max_violation << ")";
    const Plan& plan = s.plan();
    EXPECT_GT(plan.u.front().sum(), vp.weight_N()) << "the first input lifts";
    for (std::size_t k = 1; k < plan.x.size(); ++k) {
      const double t = static_cast<double>(k) * p.ocp.dt_s;
      const double bound = std::min(p.ocp.min_altitude_m, 0.5 * p.ocp.climb_accel_mps2 * t * t);
      EXPECT_GE(plan.x[k][kP + 2], bound - 1e-4) << "node " << k;
    }
    EXPECT_GE(plan.x.back()[kP + 2], p.ocp.min_altitude_m - 1e-4) << "the bound is the minimum altitude once reachable";
    {  // A climb faster than the motors can fly: the flat bound from node 1, infeasible.
      NmpcParams flat = p;
      flat.ocp.climb_accel_mps2 = 1000.0;
      OcpSolver sf(flat.ocp, flat.solver, vp);
      sf.set_world(OcpWorld{});
      EXPECT_FALSE(sf.solve(0.0, x0, ref).usable);
    }
    // Falling toward the floor from 0.3 m at 1.5 m/s: the bound follows what a climb from
    // there still reaches (never below the floor), so the NLP stays feasible and brakes.
    models::State xf = models::hover_state(Eigen::Vector3d(0.0, 0.0, 0.3));
    xf[kV + 2] = -1.5;
    OcpSolver f(p.ocp, p.solver, vp);
    f.set_world(OcpWorld{});
    const SolveResult rf = f.solve(0.0, xf, ref);
    ASSERT_TRUE(rf.usable) << rf.text << " (violation " << rf.max_violation << ")";
    EXPECT_GT(f.plan().u.front().sum(), vp.weight_N()) << "brakes the fall";
    for (const auto& x : f.plan().x) EXPECT_GE(x[kP + 2], -1e-4);
  }
}

TEST(OcpSolver, GivenWarmStartStuckWhenUnusableForCountThenNextSolveIsColdAndUsable) {
  // A warm start far from the measured state (the plan of a vehicle that has since been
  // carried 2 m away), one iteration per warm solve, capped iterates not continued: every
  // warm solve fails the same way. After cold_after_failures of them the next is cold.
  const models::VehicleParams vp;
  for (const int after : {3, 0}) {
    SCOPED_TRACE(after);
    NmpcParams p = uncapped(nmpc_preset("paper"));
    p.solver.max_iter = 1;
    p.solver.continue_capped = false;
    p.solver.cold_after_failures = after;
    OcpSolver s(p.ocp, p.solver, vp);
    s.set_world(OcpWorld{});
    const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
    const Reference ref = Reference::hover_at(Eigen::Vector3d(0.5, 0.0, 1.0), p.ocp.N);
    ASSERT_TRUE(s.solve(0.0, x0, ref).usable);
    WarmStart stuck = s.warm_start();
    for (int k = 0; k <= p.ocp.N; ++k) stuck.z[static_cast<std::size_t>(k * (models::kNx + models::kNu))] += 2.0;
    s.set_warm_start(stuck);
    const models::State far = models::hover_state(Eigen::Vector3d(-1.5, 0.5, 1.2));
    for (int i = 0; i < 3; ++i) {
      const SolveResult r = s.solve(0.01 * (i + 1), far, ref);
      EXPECT_FALSE(r.usable) << "warm solve " << i << ": " << r.text;
      EXPECT_EQ(r.text.find("next solve cold") != std::string::npos, after > 0 && i == 2) << r.text;
    }
    const SolveResult next = s.solve(0.04, far, ref);
    EXPECT_EQ(next.usable, after > 0) << next.text << " (" << next.iterations << " iterations)";
    if (after > 0) {
      EXPECT_GT(next.iterations, 1) << "a cold solve (max_iter_cold), not the one-iteration warm one";
    }
  }
}

TEST(OcpSolver, GivenPlanWhenInputQueriedThenHeldPiecewiseConstant) {
  Solved s = solve_hover_to("paper");
  const Plan& p = s.solver->plan();
  EXPECT_EQ(s.solver->plan_input_at(0.0), p.u[0]);
  EXPECT_EQ(s.solver->plan_input_at(0.5 * p.dt_s), p.u[0]);
  EXPECT_EQ(s.solver->plan_input_at(1.5 * p.dt_s), p.u[1]);
  EXPECT_EQ(s.solver->plan_input_at(1e3), p.u.back());
  EXPECT_EQ(s.solver->plan_input_at(-1.0), p.u[0]);
}

// ---------------------------------------------------------------------------------------
// Controller: fallback and limits.

control::Mission one_target_mission() {
  control::Mission m;
  m.request_id = "test";
  m.targets_W.emplace_back(1.0, 0.5, 1.0);
  m.obstacles.push_back({0.5, -0.6, 0.1, 1.8});
  return m;
}

void expect_within_limits(const models::Input& u, const models::VehicleParams& vp) {
  for (int i = 0; i < kNu; ++i) {
    EXPECT_TRUE(std::isfinite(u[i]));
    EXPECT_GE(u[i], vp.motor_force_min_N);
    EXPECT_LE(u[i], vp.motor_force_max_N);
  }
}

TEST(Controller, GivenNoPlanWhenStateIsNaNThenHoverForcesAndFallbackStatus) {
  const models::VehicleParams vp;
  NmpcController ctl(uncapped(nmpc_preset("paper")), vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1));
  ctl.set_mission(one_target_mission(), x0);
  models::State bad = x0;
  bad[kP] = std::numeric_limits<double>::quiet_NaN();
  const models::Input u = ctl.update(0.0, bad);
  expect_within_limits(u, vp);
  EXPECT_EQ(u, models::hover_input(vp));
  EXPECT_TRUE(ctl.status().fallback_used);
  EXPECT_EQ(ctl.status().text.rfind("fallback", 0), 0u) << ctl.status().text;
  EXPECT_NE(ctl.status().text.find("non-finite"), std::string::npos) << ctl.status().text;
  EXPECT_EQ(ctl.fallbacks(), 1);
  EXPECT_EQ(ctl.solves(), 0);
}

TEST(Controller, GivenPlanWhenStateIsNaNThenShiftedPreviousPlanInput) {
  const models::VehicleParams vp;
  NmpcController ctl(uncapped(nmpc_preset("default")), vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1));
  ctl.set_mission(one_target_mission(), x0);
  const models::Input u0 = ctl.update(0.0, x0);
  ASSERT_FALSE(ctl.status().fallback_used) << ctl.status().text;
  expect_within_limits(u0, vp);
  models::State bad = x0;
  bad[kQ] = std::numeric_limits<double>::infinity();
  const double t = 0.07;
  const models::Input u = ctl.update(t, bad);
  expect_within_limits(u, vp);
  EXPECT_EQ(u, ctl.solver().plan_input_at(t));
  EXPECT_TRUE(ctl.status().fallback_used);
  EXPECT_NE(ctl.status().text.find("shifted previous plan"), std::string::npos) << ctl.status().text;
  // The next good state solves again.
  ctl.update(t + 0.01, x0);
  EXPECT_FALSE(ctl.status().fallback_used) << ctl.status().text;
}

TEST(Controller, GivenSolveCappedAtOneIterationWhenNotUsableThenFallbackWithinLimits) {
  const models::VehicleParams vp;
  NmpcParams p = uncapped(nmpc_preset("paper"));
  p.solver.max_iter = 1;
  p.solver.max_iter_cold = 1;
  p.solver.usable_violation = 1e-14;
  NmpcController ctl(p, vp);
  // Moving fast and tilted: the cold starting point (nodes at rest) is far from feasible.
  models::State x0 = models::hover_state(Eigen::Vector3d(0, 0, 1));
  x0.segment<3>(kV) = Eigen::Vector3d(2.0, -1.0, 0.5);
  x0.segment<4>(kQ) = Eigen::Vector4d(0.98, 0.15, -0.1, 0.05).normalized();
  ctl.set_mission(one_target_mission(), x0);
  for (int i = 0; i < 3; ++i) {
    const models::Input u = ctl.update(0.01 * i, x0);
    ASSERT_FALSE(ctl.last_solve().usable) << ctl.last_solve().text << " violation " << ctl.last_solve().max_violation;
    EXPECT_FALSE(ctl.last_solve().converged);
    expect_within_limits(u, vp);
    EXPECT_TRUE(ctl.status().fallback_used);
    EXPECT_EQ(ctl.status().text.rfind("fallback", 0), 0u) << ctl.status().text;
    EXPECT_EQ(ctl.status().iterations, 1);
  }
  EXPECT_EQ(ctl.fallbacks(), 3);
  EXPECT_EQ(ctl.solves(), 3);
  EXPECT_FALSE(ctl.solver().plan().valid()) << "an unusable solve is never accepted";
}

TEST(Controller, GivenNoTargetsWhenUpdatedThenHoldsPosition) {
  const models::VehicleParams vp;
  NmpcController ctl(uncapped(nmpc_preset("default")), vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.3, -0.2, 1.1));
  ctl.set_mission(control::Mission{}, x0);
  const models::Input u = ctl.update(0.0, x0);
  EXPECT_FALSE(ctl.status().fallback_used) << ctl.status().text;
  EXPECT_LT((u - models::hover_input(vp)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((ctl.reference().p_W.back() - x0.segment<3>(kP)).norm(), 1e-12);
}

TEST(OcpSolver, GivenFullStateAndInputReferencesWhenSolvedThenThePlanFollowsThemNotHover) {
  const models::VehicleParams vp;
  const NmpcParams p = uncapped(nmpc_preset("fast"));
  OcpSolver hover(p.ocp, p.solver, vp), track(p.ocp, p.solver, vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
  const Reference at_rest = Reference::hover_at(x0.segment<3>(kP), p.ocp.N);
  Reference moving = at_rest;  // the same positions, a velocity of 1 m/s along x, more thrust
  models::State xr = x0;
  xr(models::kV) = 1.0;
  moving.x.assign(static_cast<std::size_t>(p.ocp.N + 1), xr);
  moving.u.assign(static_cast<std::size_t>(p.ocp.N), models::hover_input(vp) * 1.2);
  ASSERT_TRUE(hover.solve(0.0, x0, at_rest).converged);
  ASSERT_TRUE(track.solve(0.0, x0, moving).converged);
  const int mid = p.ocp.N / 2;
  EXPECT_LT(std::abs(hover.plan().x[static_cast<std::size_t>(mid)](models::kV)), 0.05);
  EXPECT_GT(track.plan().x[static_cast<std::size_t>(mid)](models::kV), 0.1);
  EXPECT_GT(track.plan().u.back().sum(), hover.plan().u.back().sum());
}

TEST(Controller, GivenTrajectoryModeWhenMissionSetThenTheReferenceIsThePlannedTrajectoryInTime) {
  const models::VehicleParams vp;
  NmpcController ctl(uncapped(nmpc_preset("fast")), vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
  ctl.set_mission(one_target_mission(), x0);
  const models::Input u = ctl.update(0.0, x0);
  expect_within_limits(u, vp);
  ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
  const int N = ctl.params().ocp.N;
  const double dt = ctl.params().ocp.dt_s;
  const planner::Trajectory& t = ctl.planned().full;
  ASSERT_EQ(ctl.reference().x.size(), static_cast<std::size_t>(N + 1));
  for (int k : {0, N / 2, N}) {
    models::State want = t.state_at(k * dt);
    models::normalize_quaternion(want);
    EXPECT_LT((ctl.reference().x[static_cast<std::size_t>(k)] - want).norm(), 1e-9) << "node " << k;
  }
  double fastest = 0.0;  // under way within the horizon
  for (const auto& x : ctl.reference().x) fastest = std::max(fastest, x.segment<3>(models::kV).norm());
  EXPECT_GT(fastest, 0.5);
  // Re-timed: a vehicle that has not moved keeps the reference at the trajectory's start
  // (it is not pulled along a reference running away from it) ...
  ctl.update(0.05, x0);
  EXPECT_LT((ctl.reference().x.front().segment<3>(kP) - x0.segment<3>(kP)).norm(), 1e-3);
  // ... and without re-timing the clock alone indexes the trajectory.
  NmpcParams clock = uncapped(nmpc_preset("fast"));
  clock.reference.retime = false;
  NmpcController by_clock(clock, vp);
  by_clock.set_mission(one_target_mission(), x0);
  by_clock.update(0.0, x0);
  by_clock.update(0.05, x0);
  models::State want = by_clock.planned().full.state_at(0.05);
  models::normalize_quaternion(want);
  EXPECT_LT((by_clock.reference().x.front() - want).norm(), 1e-9);
}

// GIVEN a re-timed trajectory whose time is held back by a vehicle that does not follow
// it WHEN the clock passes the trajectory's end (plus the grace) with the target not
// reached THEN it is planned again from where the vehicle is (over DDS a vehicle that had
// missed a target hovered beside the end of the brake leg for 20 s, off no reference).
TEST(Controller, GivenRetimingHeldShortOfTheEndWhenTheClockPassesItThenItPlansAgain) {
  const models::VehicleParams vp;
  NmpcController ctl(uncapped(nmpc_preset("fast")), vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
  ctl.set_mission(one_target_mission(), x0);
  ctl.update(0.0, x0);
  ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
  const double d = ctl.planned().full.duration_s();
  ctl.update(d, x0);
  EXPECT_EQ(ctl.replans(), 0) << "re-timed at its start: not over by its own time, and within the grace";
  ctl.update(d + 0.6, x0);
  EXPECT_EQ(ctl.replans(), 1) << "over by the clock";
  ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
  EXPECT_LT((ctl.planned().full.state_at(0.0).segment<3>(kP) - x0.segment<3>(kP)).norm(), 1e-6)
      << "planned from where the vehicle is";
}

// GIVEN reference.pass_weight WHEN a target's pass is within the horizon THEN the node
// nearest it weighs pass_weight times q_position, and every other node once.
TEST(Controller, GivenPassWeightWhenATargetPassIsInTheHorizonThenThatNodeWeighsMore) {
  const models::VehicleParams vp;
  for (const double w : {1.0, 5.0}) {
    NmpcParams p = uncapped(nmpc_preset("fast"));
    p.reference.pass_weight = w;
    NmpcController ctl(p, vp);
    const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
    ctl.set_mission(one_target_mission(), x0);
    ctl.update(0.0, x0);
    ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
    ASSERT_EQ(ctl.planned().full.pass_t_s.size(), 1u);
    const int N = p.ocp.N;
    const int gate = static_cast<int>(std::lround(ctl.planned().full.pass_t_s[0] / p.ocp.dt_s));
    ASSERT_GE(gate, 1);
    ASSERT_LE(gate, N) << "the pass is within the horizon";
    for (int k = 0; k <= N; ++k)
      EXPECT_DOUBLE_EQ(ctl.reference().position_scale[static_cast<std::size_t>(k)], k == gate ? w : 1.0)
          << "node " << k << ", pass weight " << w;
  }
}

// GIVEN async planning with replan_lead_s WHEN the vehicle, flying, is off its reference and
// a replan starts THEN the new plan starts at the OCP's prediction lead_s ahead and is not
// flown before then, even when it is ready sooner.
TEST(Controller, GivenReplanLeadWhenReplanningInFlightThenPlannedFromThePredictionAndFlownFromThen) {
  const models::VehicleParams vp;
  NmpcParams p = uncapped(nmpc_preset("fast"));
  p.reference.plan_async = true;
  p.reference.replan_lead_s = 0.6;
  NmpcController ctl(p, vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
  ctl.set_mission(one_target_mission(), x0);
  double t = 0.0;
  ctl.update(t, x0);
  for (int i = 0; i < 3000 && ctl.planned().full.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ctl.update(t += 0.001, x0);  // the vehicle hovers: the first plan is flown when ready
  }
  ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
  const auto first = ctl.planned_trajectory();
  // 0.6 s later, flying at 2 m/s 0.4 m off the reference (no replan yet: the OCP's
  // prediction starts there), then 0.55 m off: a replan.
  models::State off = x0;
  off.segment<3>(kP) += Eigen::Vector3d(-0.4, 0.0, 0.0);
  off.segment<3>(models::kV) = Eigen::Vector3d(0.0, 2.0, 0.0);
  const int replans = ctl.replans();
  t += 0.6;
  for (int i = 0; i < 5; ++i) ctl.update(t += 0.01, off);
  ASSERT_EQ(ctl.replans(), replans) << ctl.status().text;
  ASSERT_TRUE(ctl.last_solve().usable) << ctl.last_solve().text;
  const Plan ocp = ctl.solver().plan();  // the prediction it plans from
  off.segment<3>(kP) += Eigen::Vector3d(-0.15, 0.0, 0.0);
  ctl.update(t += 0.01, off);
  ASSERT_EQ(ctl.replans(), replans + 1) << ctl.status().text;
  const double t_req = t;
  const double s = (t_req + 0.6 - ocp.t0_s) / ocp.dt_s;
  const std::size_t k = static_cast<std::size_t>(s);
  ASSERT_LT(k + 1, ocp.x.size());
  const Eigen::Vector3d predicted = (1 - (s - k)) * ocp.x[k].segment<3>(kP) + (s - k) * ocp.x[k + 1].segment<3>(kP);
  // The loop's clock runs slowly against the worker's wall time: the plan is ready long
  // before the controller's t_req + 0.6.
  while (ctl.planned_trajectory() == first && t < t_req + 5.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ctl.update(t += 0.002, off);
    if (ctl.planned_trajectory() == first) continue;
    EXPECT_GE(t, t_req + 0.6 - 1e-9) << "flown before the time it was planned for";
  }
  ASSERT_NE(ctl.planned_trajectory(), first) << "no new plan";
  ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
  EXPECT_LT((ctl.planned().full.x.front().segment<3>(kP) - predicted).norm(), 1e-6);
  EXPECT_GT((ctl.planned().full.x.front().segment<3>(kP) - off.segment<3>(kP)).norm(), 0.1)
      << "planned from the prediction, not from the state of the request";
  EXPECT_NEAR(ctl.planned_trajectory()->latency_s, t - t_req, 1e-9);
  EXPECT_NE(ctl.planned_trajectory()->why.find("cm off the reference"), std::string::npos)
      << ctl.planned_trajectory()->why;
}

// A real-time node plans on a worker thread: the control loop answers at once (a hover
// where the plan was asked for, status "planning"), flies the planner's point mass as soon as
// it is solved (point_mass_first), then the full model's plan when that is ready, re-timed to
// the vehicle; without point_mass_first it hovers until the full plan.
TEST(Controller, GivenAsyncPlanningWhenMissionSetThenItHoversFliesThePointMassThenTheFullPlan) {
  const models::VehicleParams vp;
  for (const bool point_mass_first : {true, false}) {
    SCOPED_TRACE(point_mass_first ? "point mass first" : "full plan only");
    NmpcParams p = uncapped(nmpc_preset("fast"));
    p.reference.plan_async = true;
    p.reference.point_mass_first = point_mass_first;
    NmpcController ctl(p, vp);
    const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
    ctl.set_mission(one_target_mission(), x0);
    const models::Input u0 = ctl.update(0.0, x0);
    expect_within_limits(u0, vp);
    EXPECT_TRUE(ctl.planned().full.empty());  // not waited for
    EXPECT_NE(ctl.status().text.find("planning"), std::string::npos) << ctl.status().text;
    EXPECT_LT((ctl.reference().p_W.back() - x0.segment<3>(kP)).norm(), 1e-12);  // hovers where it was
    double t = 0.0;
    bool saw_point_mass = false;
    // Wall time for the worker; the clock for the loop. The vehicle stays at x0, so the
    // full plan is swapped in at its start.
    while ((ctl.planned().full.empty() || ctl.flying_point_mass()) && t < 60.0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      t += 0.01;
      ctl.update(t, x0);
      if (ctl.flying_point_mass()) {
        saw_point_mass = true;
        EXPECT_NE(ctl.status().text.find("flying the point mass"), std::string::npos) << ctl.status().text;
        EXPECT_EQ(ctl.planned().full.x.size(), ctl.planned().point_mass.x.size());
      }
    }
    EXPECT_EQ(saw_point_mass, point_mass_first);  // the point mass takes ~0.2 s, the full model > 1 s
    ASSERT_TRUE(ctl.planned().ok()) << ctl.planned().reason;
    EXPECT_FALSE(ctl.flying_point_mass());
    EXPECT_GT(ctl.planned().planned_s, 0.0);  // the full model's plan (a point mass leaves it 0)
    EXPECT_EQ(ctl.status().text.find("planning"), std::string::npos) << ctl.status().text;
    double fastest = 0.0;  // the reference is the trajectory now
    for (const auto& x : ctl.reference().x) fastest = std::max(fastest, x.segment<3>(models::kV).norm());
    EXPECT_GT(fastest, 0.5);
    // A new mission while nothing is in flight plans again; the old plan is not kept.
    ctl.set_mission(one_target_mission(), x0);
    ctl.update(t + 0.01, x0);
    EXPECT_TRUE(ctl.planned().full.empty());
    EXPECT_FALSE(ctl.flying_point_mass());
  }
}

TEST(Controller, GivenTrajectoryModeWhenATargetIsInsideAKeepOutThenItHoldsAndSaysWhy) {
  const models::VehicleParams vp;
  NmpcController ctl(uncapped(nmpc_preset("fast")), vp);
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.2, 0.1, 1.0));
  control::Mission m = one_target_mission();
  m.targets_W = {Eigen::Vector3d(m.obstacles[0].x_m, m.obstacles[0].y_m + 0.05, 1.0)};
  ctl.set_mission(m, x0);
  const models::Input u = ctl.update(0.0, x0);
  expect_within_limits(u, vp);
  EXPECT_EQ(ctl.planned().status, planner::PlanStatus::kTargetInKeepOut);
  EXPECT_NE(ctl.status().text.find("cannot be flown"), std::string::npos) << ctl.status().text;
  EXPECT_LT((ctl.reference().p_W.back() - x0.segment<3>(kP)).norm(), 1e-12);  // holds where it was
}

// ---------------------------------------------------------------------------------------
// Presets and configuration.

void expect_same(const NmpcParams& a, const NmpcParams& b) { EXPECT_EQ(dump_config(a), dump_config(b)); }

TEST(Params, GivenPaperPresetWhenLoadedThenAuthorsSettings) {
  const NmpcParams p = load_nmpc_params_string("nmpc:\n  preset: paper\n", "t.yaml");
  EXPECT_EQ(p.preset, "paper");
  EXPECT_EQ(p.ocp.N, 12);
  EXPECT_DOUBLE_EQ(p.ocp.dt_s, 0.1);
  EXPECT_DOUBLE_EQ(p.ocp.q_position, 25.0);
  EXPECT_DOUBLE_EQ(p.ocp.q_velocity, 5.0);
  EXPECT_DOUBLE_EQ(p.ocp.q_attitude, 25.0);
  EXPECT_DOUBLE_EQ(p.ocp.q_rate, 5.0);
  EXPECT_DOUBLE_EQ(p.ocp.r_input, 0.1);
  EXPECT_DOUBLE_EQ(p.ocp.obstacle_gain, 10.0);
  EXPECT_DOUBLE_EQ(p.ocp.terminal_factor, 0.0);
  EXPECT_FALSE(p.reference.pass_through);
  expect_same(p, nmpc_preset("paper"));
}

TEST(Params, GivenNoPresetKeyOrNoSectionWhenLoadedThenDefaultPreset) {
  expect_same(load_nmpc_params_string("nmpc:\n  validate_every: 10\n", "t.yaml"), nmpc_preset("default"));
  expect_same(load_nmpc_params_string("other: 1\n", "t.yaml"), nmpc_preset("default"));
  expect_same(load_nmpc_params_string("", "t.yaml"), nmpc_preset("default"));
  EXPECT_NE(dump_config(nmpc_preset("paper")), dump_config(nmpc_preset("default")));
  EXPECT_EQ(nmpc_preset_names(), (std::vector<std::string>{"paper", "default", "fast"}));
}

TEST(Params, GivenOverrideWhenLoadedThenOnlyThatKeyChanges) {
  const NmpcParams p = load_nmpc_params_string("nmpc:\n  preset: paper\n  ocp:\n    N: 15\n", "t.yaml");
  NmpcParams expected = nmpc_preset("paper");
  expected.ocp.N = 15;
  expect_same(p, expected);
  const NmpcParams d = load_nmpc_params_string("nmpc:\n  solver: {hessian: gauss_newton}\n", "t.yaml");
  NmpcParams expected_d = nmpc_preset("default");
  expected_d.solver.hessian = "gauss_newton";
  expect_same(d, expected_d);
}

void expect_config_error(const std::string& yaml, const std::string& names) {
  try {
    load_nmpc_params_string(yaml, "bad.yaml");
    ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(Params, GivenUnknownKeyOrOutOfRangeValueWhenLoadedThenConfigErrorNamingKey) {
  expect_config_error("nmpc:\n  ocp:\n    horizon_length: 3\n", "horizon_length");
  expect_config_error("nmpc:\n  bogus: true\n", "bogus");
  expect_config_error("nmpc:\n  preset: paper\n  ocp:\n    N: 1\n", "nmpc.ocp.N");
  expect_config_error("nmpc:\n  ocp:\n    dt_s: -0.1\n", "nmpc.ocp.dt_s");
  expect_config_error("nmpc:\n  ocp:\n    q_position: .nan\n", "nmpc.ocp.q_position");
  expect_config_error("nmpc:\n  solver:\n    hessian: newton\n", "nmpc.solver.hessian");
  expect_config_error("nmpc:\n  preset: fastest\n", "preset");
  expect_config_error("nmpc:\n  ocp:\n    N: 5\n    keep_out_first_node: 6\n", "keep_out_first_node");
  EXPECT_THROW(nmpc_preset("fastest"), ConfigError);
}

// A participant's config with NmpcParams as a member, loaded by the generic loader.
struct HostConfig {
  int rate_hz = 100;
  NmpcParams nmpc = nmpc_preset("default");
  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, in_range(1, 1000));
    v("nmpc", nmpc);
  }
};

HostConfig load_host(const std::string& yaml) { return load_config<HostConfig>(load_yaml_string(yaml, "host.yaml"), "host.yaml"); }

TEST(Params, GivenNmpcMemberOfConfigWhenLoadedThenPresetIsTheBaseOfTheOverrides) {
  {
    const HostConfig c = load_host("rate_hz: 50\nnmpc:\n  preset: paper\n  ocp:\n    N: 15\n");
    EXPECT_EQ(c.rate_hz, 50);
    NmpcParams expected = nmpc_preset("paper");
    expected.ocp.N = 15;
    expect_same(c.nmpc, expected);
  }
  {
    // The YAML order does not matter: the preset is read first.
    const HostConfig c = load_host("nmpc:\n  ocp: {N: 15}\n  preset: paper\n");
    NmpcParams expected = nmpc_preset("paper");
    expected.ocp.N = 15;
    expect_same(c.nmpc, expected);
  }
  {
    // Without a preset key the member's own preset ("default") is the base.
    const HostConfig c = load_host("nmpc:\n  ocp: {q_position: 40}\n");
    NmpcParams expected = nmpc_preset("default");
    expected.ocp.q_position = 40;
    expect_same(c.nmpc, expected);
  }
  {
    const HostConfig c = load_host("nmpc:\n  preset: paper\n");
    expect_same(c.nmpc, nmpc_preset("paper"));
    const HostConfig d = load_host("rate_hz: 10\n");
    expect_same(d.nmpc, nmpc_preset("default"));
  }
  try {
    load_host("nmpc:\n  preset: paper\n  solver:\n    max_iter: 0\n");
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nmpc.solver.max_iter"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_host("nmpc:\n  preset: quick\n"), ConfigError);
  // Dumped and loaded again: the same values.
  const HostConfig c = load_host("nmpc:\n  preset: paper\n  ocp:\n    N: 15\n");
  const HostConfig again = load_host(dump_config(c));
  expect_same(again.nmpc, c.nmpc);
}

}  // namespace
}  // namespace vlrr::nmpc

namespace vlrr::nmpc {
namespace {

// The start-up check of the NMPC node (issue 18): a configuration that cannot solve within
// its period is refused with the measured figures; the presets pass. The check estimates an
// idle core's solve from iteration counts (deterministic) and the cheapest iterations, so a
// loaded machine does not decide it.
TEST(SolveFit, GivenThePresetsWhenProbedThenEachFitsTheTenMillisecondPeriod) {
  for (const char* preset : {"paper", "default", "fast"}) {
    const SolveFit f = probe_solve_fit(nmpc_preset(preset), models::VehicleParams{}, 100.0);
    EXPECT_TRUE(f.fits) << preset << ": " << f.reason;
    EXPECT_GE(f.solves, 70) << preset;
    EXPECT_GT(f.iteration_ms, 0.0) << preset;
    EXPECT_LE(f.estimate_p90_ms, f.period_ms) << preset << ": " << f.summary();
  }
}

TEST(SolveFit, GivenAHorizonOfFortyEightWhenProbedThenRefusedNamingTheCapAndTheFigures) {
  NmpcParams p = nmpc_preset("default");
  p.ocp.N = 48;
  const SolveFit f = probe_solve_fit(p, models::VehicleParams{}, 100.0);
  EXPECT_FALSE(f.fits) << f.summary();
  EXPECT_GT(f.estimate_p90_ms, f.period_ms);
  EXPECT_NE(f.reason.find("N 48"), std::string::npos) << f.reason;
  EXPECT_NE(f.reason.find("more than the 10.0 ms control period"), std::string::npos) << f.reason;
  EXPECT_NE(f.reason.find("iterations x"), std::string::npos) << f.reason;
}

TEST(SolveFit, GivenACapLiftedAboveThePeriodThenItFitsWithAWarning) {
  NmpcParams p = nmpc_preset("paper");
  p.solver.max_cpu_time_s = 0.5;  // recorded playback: solves capped by iterations only
  const SolveFit f = probe_solve_fit(p, models::VehicleParams{}, 100.0);
  EXPECT_TRUE(f.fits) << f.reason;
  EXPECT_NE(f.warning.find("not below the control period 10.0 ms"), std::string::npos) << f.warning;
}

}  // namespace
}  // namespace vlrr::nmpc
