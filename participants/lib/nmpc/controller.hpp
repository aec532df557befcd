// The paper's point-to-point NMPC as a control::Controller (no DDS in here).
//
// Inputs : the mission (targets, obstacles, arena) and, at every control tick (100 Hz,
//          independent of the horizon's dt), the measured state x and the time t_s.
// Outputs: motor forces u_0 of the solved plan [N]; the predicted path; a status with
//          solve time, iterations, Ipopt status, cost, fallback flag and CVODE check.
// Invariants: update() never throws and always returns finite forces within the motor
//   limits. A failed or unusable solve (or a non-finite state) uses the previous accepted
//   plan at the current time ("fallback: ..." in the status); clamping is only a last
//   safety net and is flagged ("clamped" in the status text).
#pragma once

#include <future>
#include <memory>
#include <string>
#include <vector>

#include "models/cvode.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/nmpc/ocp.hpp"
#include "participants/lib/nmpc/params.hpp"

namespace vlrr::nmpc {

class NmpcController : public control::Controller {
 public:
  NmpcController(const NmpcParams& params, const models::VehicleParams& vehicle);
  ~NmpcController() override;

  std::string name() const override { return "nmpc"; }
  void set_mission(const control::Mission& mission, const models::State& x) override;
  models::Input update(double t_s, const models::State& x) override;
  const control::TargetSequencer& sequencer() const override { return sequencer_; }
  control::ControllerStatus status() const override { return status_; }
  std::vector<control::PathPoint> predicted_path() const override { return path_; }
  std::shared_ptr<const control::PlannedTrajectory> planned_trajectory() const override { return shared_plan_; }

  const NmpcParams& params() const { return params_; }
  const OcpSolver& solver() const { return *solver_; }
  OcpSolver& solver() { return *solver_; }
  const SolveResult& last_solve() const { return last_; }
  const Reference& reference() const { return ref_; }
  long solves() const { return solves_; }
  long fallbacks() const { return fallbacks_; }
  long clamps() const { return clamps_; }

 private:
  void build_reference(double t_s, const models::State& x);
  // reference.mode trajectory: plans from x through the targets not reached yet (the
  // vehicle holds where it is when the mission cannot be flown), and fills ref_ from it.
  // False when it could not start (a plan in flight).
  bool plan_trajectory(double t_s, const models::State& x);
  // plan_async: the plan in flight is adopted when ready (false while it is still running).
  bool adopt_plan(double t_s, const models::State& x);
  void use_plan(planner::PlanResult result, double t_req_s, const models::State& x_req);
  // point_mass_first: the full plan in place of the point mass being flown, re-timed to the
  // point closest to the vehicle (false: too far off it; the point mass stays).
  bool swap_in_full(planner::PlanResult& result, const models::State& x);
  void trajectory_reference(double t_s, const models::State& x);
  void hold_reference();  // every node at hold_W_, no trajectory terms
  void share_plan();      // shared_plan_ from planned_ (a new id)
  models::Input fallback(double t_s, const std::string& why);
  models::Input safety_net(const models::Input& u);
  void update_path();

  NmpcParams params_;
  models::VehicleParams vehicle_;
  std::unique_ptr<OcpSolver> solver_;
  std::unique_ptr<models::QuadrotorCvode> cvode_;
  control::TargetSequencer sequencer_;
  Eigen::Vector3d hold_W_{0, 0, 1};  // where to hover without targets
  Reference ref_;
  SolveResult last_;
  control::ControllerStatus status_;
  std::vector<control::PathPoint> path_;
  long solves_ = 0, fallbacks_ = 0, clamps_ = 0;
  // reference.mode trajectory
  control::Mission mission_;
  planner::PlanResult planned_;
  double traj_t0_s_ = 0.0;     // controller time of the trajectory's t = 0
  double tau_s_ = 0.0;         // the trajectory time the reference starts at (re-timed)
  double last_t_s_ = 0.0;      // controller time of the last reference
  bool plan_pending_ = false;  // plan at the next update (the first state after set_mission)
  bool hold_only_ = false;     // the mission cannot be flown: hover where it was set
  std::string hold_text_;      // ... and why (in every status while holding)
  int replans_ = 0;
  std::string plan_why_;       // why the plan in flight (or last adopted) was asked for
  double plan_latency_s_ = 0;  // controller time from that request to its adoption
  double plan_lead_s_ = 0;     // replan_lead_s of the plan in flight (0: from the request's state)
  std::shared_ptr<const control::PlannedTrajectory> shared_plan_;  // planned_, sampled every 10 ms
  std::uint32_t plan_ids_ = 0;
  // plan_async: at most one plan in flight, asked for at plan_t_req_s_ from plan_x_req_;
  // a result for an earlier mission (generation) is dropped.
  std::future<planner::PlanResult> plan_future_;
  // point_mass_first: the worker's point mass (the planner's warm start, ready in a few
  // hundred ms), flown as the reference until the full model's plan replaces it.
  std::future<planner::PlanResult> point_mass_future_;
  bool interim_ = false;  // planned_.full is the point mass of the plan in flight
  double plan_t_req_s_ = 0.0;
  models::State plan_x_req_ = models::hover_state();
  int plan_generation_ = 0, plan_future_generation_ = -1;

 public:
  const planner::PlanResult& planned() const { return planned_; }
  int replans() const { return replans_; }
  // The reference is the point mass of the plan in flight (point_mass_first).
  bool flying_point_mass() const { return interim_; }
};

}  // namespace vlrr::nmpc
