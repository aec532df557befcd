// A small sparse symmetric indefinite LDLᵀ factorisation for Ipopt's KKT systems, and its
// registration as Ipopt's MA27 (SolverParams::linear_solver "ldl").
//
// Why: with MUMPS, a warm NMPC solve of N 12 spent about three quarters of its time in
// MUMPS (callgrind of the scene-1 lockstep flight): a numeric factorisation of the
// ~400-row KKT matrix cost ~3.8 M instructions, a solve ~1 M, and Ipopt 3.11 re-runs
// MUMPS's symbolic analysis (~6.7 M) on every ReOptimizeTNLP. Ipopt keeps an MA27
// analysis across ReOptimizeTNLP calls with warm_start_same_structure, and its HSL loader
// (HSLLoader.h, LSL_setMA27) accepts MA27 routines from the application; these are
// ours (no HSL code), see the contract below.
//
// Method: the matrix is assembled dense (n is a few hundred) with its sparsity tracked by
// bitsets; pivots are chosen during the numeric factorisation, minimum current degree
// first, among 1×1 pivots that pass the threshold test |a_pp| >= u·max_i |a_ip| (u = the
// pivot tolerance, Ipopt's ma27_pivtol); when none passes, a 2×2 pivot (p, q) with
// q = argmax |a_pq| is taken if its inverse is bounded by 1/u times the column size.
// Fill follows the chosen pivots; the factor stores only the nonzero columns, so the
// solve costs O(nnz(L)). Inertia: the number of negative eigenvalues of D (Sylvester).
// Pivots with |a| <= zero_tol·max|A| are treated as zero: the matrix is then reported
// rank deficient and Ipopt regularises it.
//
// MA27 contract as Ipopt 3.11's Ma27TSolverInterface uses it (Fortran conventions,
// 1-based triplets of one triangle or both, duplicates summed):
//   ma27ad(N, NZ, IRN, ICN, IW, LIW, IKEEP, IW1, NSTEPS, IFLAG, ICNTL, CNTL, INFO, OPS):
//     checks indices; INFO(1) 0 or 1 (index out of range), INFO(5)/INFO(6) the A/IW
//     sizes the factorisation needs.
//   ma27bd(N, NZ, IRN, ICN, A, LA, IW, LIW, IKEEP, NSTEPS, MAXFRT, IW1, ICNTL, CNTL, INFO):
//     A(1..NZ) holds the values on entry; the factor is left in A and IW (nothing else
//     is kept, so any number of matrices may be factorised at once). INFO(1): 0 ok,
//     3 rank deficient (INFO(2) the rank), -3/-4 IW/A too small (INFO(2) the size
//     needed); INFO(15) the number of negative eigenvalues. CNTL(1) is the pivot tolerance.
//   ma27cd(N, A, LA, IW, LIW, W, MAXFRT, RHS, IW1, NSTEPS, ...): RHS := K⁻¹ RHS.
#pragma once

#include <vector>

namespace vlrr::ldl {

// The numeric core, usable directly (tests) and through the MA27 entry points.
struct LdlResult {
  int status = 0;       // 0 ok, 3 rank deficient, -3 iw too small, -4 a too small
  int needed = 0;       // with -3/-4: the size needed
  int negative = 0;     // negative eigenvalues
  int rank = 0;
};
// Sizes of the A (doubles) and IW (ints) arrays ldl_factor needs for n and nz.
long ldl_a_size(int n, int nz);
long ldl_iw_size(int n);
// Factorises the symmetric matrix given by nz 1-based triplets (irn, jcn) with values
// a[0..nz); the factor goes to a (length la >= ldl_a_size) and iw (liw >= ldl_iw_size).
LdlResult ldl_factor(int n, int nz, const int* irn, const int* jcn, double* a, long la, int* iw, long liw,
                     double pivtol);
// Solves K x = rhs in place with a factor of ldl_factor.
void ldl_solve(const double* a, const int* iw, double* rhs);

// Makes Ipopt's "ma27" linear solver these routines (idempotent, thread-safe).
void register_ldl_as_ipopt_ma27();

}  // namespace vlrr::ldl
