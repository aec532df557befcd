// The paper's NMPC optimal control problem and its Ipopt solver (no DDS in here).
//
// OCP (multiple shooting, RK4 model of models/quadrotor.hpp):
//   variables  z = (x_0, u_0, x_1, u_1, ..., x_{N−1}, u_{N−1}, x_N), interleaved so the
//              Hessian is block diagonal with one 17×17 block per stage;
//   min  Σ_{k<N} ||x_k − x_r,k||²_{Q_k} + ||u_k − u_hover||²_R + Σ_j gain·exp(−d_kj²/(2σ²))
//        + ||x_N − x_r,N||²_{factor·Q_N}
//   s.t. rk4(x_k, u_k, dt) − x_{k+1} = 0                       (13 N rows)
//        x_0 = x_measured                 (equal bounds, or 13 equality rows)
//        d_kj² >= (r_j + r_vehicle + margin)²   k >= first node  (keep-out, optional)
//        motor forces in [min, max]; on nodes 1..N: arena box shrunk by the vehicle radius,
//        z >= min altitude (below it: a reachable climb, OcpParams::climb_accel_mps2),
//        |q_x|, |q_y| <= sin(tilt/2), body-rate and velocity limits.
//   d_kj is the horizontal distance of node k to obstacle j's axis.
// Derivatives: exact and sparse. The sparsity of [A B] and of the RK4 Hessian is probed
// once from models' exact derivatives at generic points (structurally zero entries are
// exactly zero there), so it follows the model if the model changes.
//
// Solver: one IpoptApplication for the life of the OcpSolver; the structure is fixed
// until the obstacle count changes (then one cold OptimizeTNLP, afterwards ReOptimizeTNLP).
// Every solve after the first is warm-started from the previous accepted solution (or,
// with SolverParams::continue_capped, from the iterate of a capped solve after it),
// primal and dual, shifted in time by the elapsed time. No allocation in the callbacks.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/cvode.hpp"
#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/nmpc/params.hpp"

namespace vlrr::nmpc {

// Per-node reference of the cost (nodes 0..N): position and weight scales; the velocity,
// attitude and rate references are those of hover (zero, identity, zero).
struct Reference {
  std::vector<Eigen::Vector3d> p_W;     // [m] N+1 positions
  std::vector<double> position_scale;   // N+1 multipliers of q_position
  std::vector<double> velocity_scale;   // N+1 multipliers of q_velocity
  // Trajectory tracking (optional): when x is not empty, node k's whole state reference is
  // x[k] (position, velocity, attitude, rates; p_W then only names the positions for the
  // path), and when u is not empty, interval k's input reference is u[k] (else hover).
  std::vector<models::State> x;         // N+1 (shorter: the last one repeated)
  std::vector<models::Input> u;         // N
  // Every node at one hovering target, scales 1.
  static Reference hover_at(const Eigen::Vector3d& p_W, int N);
};

// An optimal (or fallback) plan: states at t0 + k·dt (k = 0..N), inputs held over each interval.
struct Plan {
  double t0_s = 0.0;
  double dt_s = 0.1;
  std::vector<models::State> x;  // N+1
  std::vector<models::Input> u;  // N
  bool valid() const { return !u.empty(); }
  double end_s() const { return t0_s + dt_s * static_cast<double>(u.size()); }  // the last node's time
  // The state at time t: linear between nodes (quaternion normalised), held outside
  // [t0_s, end_s()]. Only for a plan with x.size() == u.size() + 1 >= 2.
  models::State state_at(double t) const;
};

struct SolveResult {
  int ipopt_status = 0;        // Ipopt::ApplicationReturnStatus
  int iterations = 0;
  double solve_ms = 0.0;       // [ms] wall clock of the Ipopt call
  double cost = 0.0;           // objective at the returned point
  double max_violation = 0.0;  // largest dynamics / keep-out / bound violation there
  bool converged = false;      // Solve_Succeeded or Solved_To_Acceptable_Level
  bool usable = false;         // converged, or capped with max_violation <= usable_violation
  std::string text;            // Ipopt status as words
};

// The world the OCP sees: obstacles and arena (changing the obstacle count changes the
// NLP's structure).
struct OcpWorld {
  std::vector<world::Obstacle> obstacles;
  world::ArenaBox arena;
};

class OcpNlp;  // the Ipopt TNLP (ocp.cpp)

// The warm start the next solve would use (for benchmarks: replay one solve many times).
struct WarmStart {
  std::vector<double> z, zl, zu, lambda;  // in the NLP's layout
  bool have = false;
  double t0_s = 0.0;
  Plan plan;
};

class OcpSolver {
 public:
  // Throws std::runtime_error if Ipopt cannot be initialised with the options.
  OcpSolver(const OcpParams& ocp, const SolverParams& solver, const models::VehicleParams& vehicle);
  ~OcpSolver();
  OcpSolver(const OcpSolver&) = delete;
  OcpSolver& operator=(const OcpSolver&) = delete;

  void set_world(const OcpWorld& world);
  // Solves from the measured state x0 at time t_s, warm-started from the last accepted
  // solution (or capped iterate, see continue_capped) shifted to t_s (cold on the first
  // solve or after reset()). The accepted plan (plan()) changes only when the result is usable.
  SolveResult solve(double t_s, const models::State& x0, const Reference& ref);
  // Forget the warm start (the next solve is cold).
  void reset();
  WarmStart warm_start() const;
  void set_warm_start(const WarmStart& ws);  // must come from this solver's current structure

  const Plan& plan() const { return plan_; }       // last accepted plan
  const Plan& last_iterate() const;                // Ipopt's last point, usable or not
  // Input of the accepted plan at time t_s (held piecewise constant; the last input past
  // the end); hover if there is no plan.
  models::Input plan_input_at(double t_s) const;

  const OcpParams& ocp_params() const { return ocp_; }
  const SolverParams& solver_params() const { return solver_; }
  const models::VehicleParams& vehicle() const { return vehicle_; }

  // For the derivative tests: the NLP as Ipopt sees it, at the current data.
  int num_variables() const;
  int num_constraints() const;
  OcpNlp& nlp();

 private:
  void apply_options(bool warm);
  OcpParams ocp_;
  SolverParams solver_;
  models::VehicleParams vehicle_;
  struct IpoptState;
  std::unique_ptr<IpoptState> ipopt_;
  Plan plan_;
  int unusable_in_row_ = 0;  // see SolverParams::cold_after_failures
  bool structure_dirty_ = true;
};

// Largest position deviation [m] between a CVODE integration of plan.u from x0 and the
// RK4-predicted states plan.x (models/cvode.hpp, default tolerances).
double validate_plan_cvode(const models::VehicleParams& vehicle, const models::State& x0, const Plan& plan);
// The same with a caller-owned integrator (no set-up per call). +infinity if CVODE fails.
double validate_plan_cvode(models::QuadrotorCvode& cvode, const models::State& x0, const Plan& plan);

}  // namespace vlrr::nmpc
