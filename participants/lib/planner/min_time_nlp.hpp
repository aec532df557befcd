// The multi-leg minimum-time NLP behind the planner (planner.hpp), for any model with a
// discrete step and its derivatives: the point mass and the full quadrotor share it.
// Internal to participants/lib/planner. VLRR_PLANNER_DEBUG=1 in the environment prints
// Ipopt's iterations and timing statistics of every solve (for tuning; off by default).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "models/params.hpp"
#include "models/world/world.hpp"

namespace vlrr::planner::detail {

// One model of the multiple-shooting problem: x⁺ = step(x, u, h) with h the interval length.
class LegModel {
 public:
  virtual ~LegModel() = default;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  // x⁺ and its derivatives: A = ∂x⁺/∂x, B = ∂x⁺/∂u, s = ∂x⁺/∂h.
  virtual void step(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double h, Eigen::VectorXd& x_next,
                    Eigen::MatrixXd& A, Eigen::MatrixXd& B, Eigen::VectorXd& s) const = 0;
  // H = ∇²_(x, u, h) λᵀ step(x, u, h), (nx + nu + 1)², symmetric.
  virtual void step_hessian(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double h, const Eigen::VectorXd& lambda,
                            Eigen::MatrixXd& H) const = 0;
  // Constraints on one interval's input alone: lo <= c(u) <= hi (none by default).
  virtual int n_stage() const { return 0; }
  virtual void stage(const Eigen::VectorXd& /*u*/, Eigen::VectorXd& /*c*/, Eigen::MatrixXd& /*J*/) const {}
  virtual void stage_hessian(const Eigen::VectorXd& /*u*/, const Eigen::VectorXd& /*lambda*/, Eigen::MatrixXd& /*H*/) const {}
  virtual void stage_bounds(Eigen::VectorXd& /*lo*/, Eigen::VectorXd& /*hi*/) const {}
  // Constraints on one node's state alone, nodes 1..N: lo <= c(x) <= hi (none by default).
  // They depend on the state entries node_columns() only: J is n_node × those, H their square.
  virtual int n_node() const { return 0; }
  virtual std::vector<int> node_columns() const { return {}; }
  virtual void node(const Eigen::VectorXd& /*x*/, Eigen::VectorXd& /*c*/, Eigen::MatrixXd& /*J*/) const {}
  virtual void node_hessian(const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*lambda*/, Eigen::MatrixXd& /*H*/) const {}
  virtual void node_bounds(Eigen::VectorXd& /*lo*/, Eigen::VectorXd& /*hi*/) const {}
  // Bounds of nodes 1..N (positions: the NLP's box overrides), of inputs, and of the brake
  // leg's last node (at rest; intersected with the state bounds).
  virtual void state_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const = 0;
  virtual void input_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const = 0;
  virtual void rest_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const = 0;
  virtual double input_scale() const = 0;  // u_scale of the smoothing term
};

std::unique_ptr<LegModel> point_mass_model(const models::VehicleParams& vp, double thrust_margin, double tilt_max_deg,
                                           double velocity_max_mps);
std::unique_ptr<LegModel> quadrotor_model(const models::VehicleParams& vp, double thrust_margin, double tilt_max_deg,
                                          double rate_max_rps, double yaw_rate_max_rps, double velocity_max_mps);

struct KeepOut {
  double x_m, y_m, radius_m;  // the axis and the full keep-out radius
};

// What one solve needs. Variables z = (T_0 .. T_{L−1}, x_0, u_0, ..., x_{N−1}, u_{N−1}, x_N),
// N = L·M; legs 0..targets−1 end at their target, a last brake leg (if any) ends at rest.
struct LegSetup {
  int M = 40;                                // intervals per leg
  std::vector<Eigen::Vector3d> leg_targets;  // one per target leg
  bool brake = false;
  double brake_weight = 0.1;
  double smoothing = 1e-3;
  double pass_tolerance_m = 0.1;
  std::vector<KeepOut> keep_outs;
  Eigen::Vector3d box_lo{-1e3, -1e3, -1e3}, box_hi{1e3, 1e3, 1e3};  // position box of nodes 1..N
  // Stoppable nodes: p_k + v_k·(lead + s/(2a)),
  // s = |v_xy|, inside [stop_lo, stop_hi] for k = x, y on nodes 1..N. Positions at x[0..2]
  // and velocities at x[3..5] in both models.
  bool stoppable = false;
  double stop_accel_mps2 = 10.0, stop_lead_s = 0.3;
  Eigen::Vector2d stop_lo{-1e3, -1e3}, stop_hi{1e3, 1e3};
  // Per node (0..N, or empty): extra keep-out radius, and extra horizontal inset of the
  // stopping point (stoppable) or else of the position box [m].
  std::vector<double> keep_out_extra_m, fence_extra_m;
  Eigen::VectorXd x0;
  double T_min_s = 0.02, T_max_s = 30.0;
  std::vector<double> T_guess;               // L leg times
  std::vector<Eigen::VectorXd> x_guess;      // N+1
  std::vector<Eigen::VectorXd> u_guess;      // N
  int max_iter = 1000;
  double max_cpu_time_s = 20.0;
  double tol = 1e-6;
  bool ldl = true;  // the in-house LDLᵀ (participants/lib/ldl) as Ipopt's MA27; else MUMPS
};

struct LegSolution {
  std::vector<double> T;
  std::vector<Eigen::VectorXd> x, u;
  int ipopt_status = 0;
  int iterations = 0;
  bool converged = false;
  double max_violation = 0.0;
  double solve_ms = 0.0;
};

// Solves with Ipopt (MUMPS, exact Hessian). Throws std::runtime_error if Ipopt cannot start.
LegSolution solve_legs(const LegModel& model, const LegSetup& setup);

}  // namespace vlrr::planner::detail
