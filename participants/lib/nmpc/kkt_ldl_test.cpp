// Tests of the sparse LDLᵀ of kkt_ldl.hpp against dense Eigen: solutions, inertia, rank
// deficiency, duplicate and one-triangle input, workspace sizes; and of its use as Ipopt's
// MA27 on the NMPC problem (same optimum as MUMPS).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>
#include <vector>

#include "participants/lib/ldl/kkt_ldl.hpp"
#include "participants/lib/nmpc/ocp.hpp"

namespace vlrr::nmpc {
using namespace vlrr::ldl;  // the factorisation moved to participants/lib/ldl (shared with the planner)
namespace {

struct Triplets {
  int n = 0;
  std::vector<int> irn, jcn;
  std::vector<double> val;
  void add(int i, int j, double v) {  // 0-based in, 1-based stored
    irn.push_back(i + 1);
    jcn.push_back(j + 1);
    val.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t e = 0; e < val.size(); ++e) {
      const int i = irn[e] - 1, j = jcn[e] - 1;
      K(i, j) += val[e];
      if (i != j) K(j, i) += val[e];
    }
    return K;
  }
};

// An interior-point-like KKT matrix: [H + Σ, Jᵀ; J, 0] with an indefinite sparse H
// (banded, as stage blocks), a positive barrier diagonal on some variables, J with a
// -I block (dynamics-like) plus random entries. Lower triangle, some duplicates.
Triplets random_kkt(int nx, int m, std::uint64_t seed, bool indefinite) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Triplets t;
  t.n = nx + m;
  for (int i = 0; i < nx; ++i) {
    t.add(i, i, (indefinite ? 0.5 * uni(rng) : 1.0 + std::abs(uni(rng))));
    if (i % 3 == 0) t.add(i, i, 10.0 * std::abs(uni(rng)));  // barrier term, duplicate of the diagonal
    for (int j = std::max(0, i - 4); j < i; ++j)
      if (uni(rng) > 0.3) t.add(i, j, 0.3 * uni(rng));
  }
  for (int r = 0; r < m; ++r) {
    const int row = nx + r;
    t.add(row, std::min(nx - 1, r + 5), -1.0);
    for (int j = std::max(0, r - 3); j < std::min(nx, r + 3); ++j)
      if (uni(rng) > 0.2) t.add(row, j, uni(rng));
    t.add(row, row, 0.0);  // structural zero diagonal, as Ipopt passes it
  }
  return t;
}

struct Factor {
  std::vector<double> a;
  std::vector<int> iw;
  LdlResult r;
};

Factor factor(const Triplets& t, double pivtol = 1e-8) {
  Factor f;
  const int nz = static_cast<int>(t.val.size());
  f.a.assign(static_cast<std::size_t>(ldl_a_size(t.n, nz)), 0.0);
  f.iw.assign(static_cast<std::size_t>(ldl_iw_size(t.n)), 0);
  std::copy(t.val.begin(), t.val.end(), f.a.begin());
  f.r = ldl_factor(t.n, nz, t.irn.data(), t.jcn.data(), f.a.data(), static_cast<long>(f.a.size()), f.iw.data(),
                   static_cast<long>(f.iw.size()), pivtol);
  return f;
}

int negative_eigenvalues(const Eigen::MatrixXd& K) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  int neg = 0;
  for (int i = 0; i < K.rows(); ++i) neg += es.eigenvalues()[i] < 0 ? 1 : 0;
  return neg;
}

TEST(KktLdl, GivenRandomKktMatricesWhenFactoredThenSolveMatchesDenseAndInertiaIsExact) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const bool indefinite = seed % 2 == 0;
    const Triplets t = random_kkt(30 + static_cast<int>(seed % 7), 12 + static_cast<int>(seed % 5), seed, indefinite);
    const Eigen::MatrixXd K = t.dense();
    Factor f = factor(t);
    ASSERT_EQ(f.r.status, 0) << "seed " << seed;
    EXPECT_EQ(f.r.negative, negative_eigenvalues(K)) << "seed " << seed;
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    Eigen::VectorXd b(t.n);
    for (int i = 0; i < t.n; ++i) b[i] = uni(rng);
    Eigen::VectorXd x = b;
    ldl_solve(f.a.data(), f.iw.data(), x.data());
    const double rel = (K * x - b).norm() / b.norm();
    EXPECT_LT(rel, 1e-9) << "seed " << seed;
  }
}

TEST(KktLdl, GivenZeroDiagonalPairWhenFactoredThenTwoByTwoPivotGivesOneNegativeEigenvalue) {
  // [[0, 2], [2, 0]] plus a decoupled positive entry: no 1×1 pivot is possible at first.
  Triplets t;
  t.n = 3;
  t.add(1, 0, 2.0);
  t.add(0, 0, 0.0);
  t.add(1, 1, 0.0);
  t.add(2, 2, 5.0);
  Factor f = factor(t);
  ASSERT_EQ(f.r.status, 0);
  EXPECT_EQ(f.r.negative, 1);
  std::vector<double> x = {2.0, 4.0, 10.0};
  ldl_solve(f.a.data(), f.iw.data(), x.data());
  EXPECT_NEAR(x[0], 2.0, 1e-14);  // 2 x1 = 4
  EXPECT_NEAR(x[1], 1.0, 1e-14);  // 2 x0 = 2
  EXPECT_NEAR(x[2], 2.0, 1e-14);
}

TEST(KktLdl, GivenRankDeficientJacobianWhenFactoredThenStatusRankDeficientWithRank) {
  // Two identical constraint rows on one variable: the KKT matrix has rank 2 of 3.
  Triplets t;
  t.n = 3;
  t.add(0, 0, 1.0);
  t.add(1, 0, 1.0);
  t.add(2, 0, 1.0);
  t.add(1, 1, 0.0);
  t.add(2, 2, 0.0);
  Factor f = factor(t);
  EXPECT_EQ(f.r.status, 3);
  EXPECT_EQ(f.r.rank, 2);
}

TEST(KktLdl, GivenTooSmallWorkspacesWhenFactoredThenSizeErrorsNameTheSizeNeeded) {
  const Triplets t = random_kkt(10, 4, 7, false);
  const int nz = static_cast<int>(t.val.size());
  std::vector<double> a(t.val.begin(), t.val.end());
  std::vector<int> iw(static_cast<std::size_t>(ldl_iw_size(t.n)));
  LdlResult r = ldl_factor(t.n, nz, t.irn.data(), t.jcn.data(), a.data(), static_cast<long>(a.size()), iw.data(),
                           static_cast<long>(iw.size()), 1e-8);
  EXPECT_EQ(r.status, -4);
  EXPECT_EQ(r.needed, ldl_a_size(t.n, nz));
  a.resize(static_cast<std::size_t>(ldl_a_size(t.n, nz)));
  r = ldl_factor(t.n, nz, t.irn.data(), t.jcn.data(), a.data(), static_cast<long>(a.size()), iw.data(), 10, 1e-8);
  EXPECT_EQ(r.status, -3);
  EXPECT_EQ(r.needed, ldl_iw_size(t.n));
}

TEST(KktLdl, GivenNmpcProblemWhenSolvedWithLdlAndWithMumpsThenSameOptimum) {
  NmpcParams p = nmpc_preset("paper");
  p.solver.max_cpu_time_s = p.solver.max_cpu_time_cold_s = 30.0;
  OcpWorld world;
  world.obstacles.push_back(world::Obstacle{0.60, 0.03, 0.10, 1.8});  // beside the straight line
  const models::VehicleParams vehicle;
  const models::State x0 = models::hover_state(Eigen::Vector3d(0.0, 0.0, 1.0));
  const Reference ref = Reference::hover_at(Eigen::Vector3d(1.3, 0.0, 1.0), p.ocp.N);
  std::vector<double> costs;
  std::vector<models::Input> u0;
  for (const char* ls : {"mumps", "ldl"}) {
    p.solver.linear_solver = ls;
    OcpSolver solver(p.ocp, p.solver, vehicle);
    solver.set_world(world);
    SolveResult r = solver.solve(0.0, x0, ref);
    ASSERT_TRUE(r.converged) << ls << ": " << r.text;
    r = solver.solve(0.01, x0, ref);  // a warm ReOptimizeTNLP too
    ASSERT_TRUE(r.converged) << ls << ": " << r.text;
    costs.push_back(r.cost);
    u0.push_back(solver.plan().u.front());
  }
  EXPECT_NEAR(costs[1], costs[0], 1e-4 * std::abs(costs[0]));
  EXPECT_LT((u0[0] - u0[1]).norm(), 1e-3);
}

}  // namespace
}  // namespace vlrr::nmpc
