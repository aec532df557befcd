// What every controller (the NMPC, the autopilot baseline, the safety monitor's fallback)
// shares: the mission as a controller sees it, target sequencing, and one interface so
// that the DDS node, the lockstep benchmark and the tests drive any controller alike.
// No DDS in here.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "models/quadrotor.hpp"
#include "models/world/world.hpp"
#include "participants/lib/base/config.hpp"

namespace vlrr::control {

struct Mission {
  std::string request_id;
  std::vector<Eigen::Vector3d> targets_W;  // [m] world, z = flight altitude; in the plan's order
  std::vector<world::Obstacle> obstacles;
  world::ArenaBox arena;  // [m] geofence
};

struct SequencerParams {
  double acceptance_radius_m = 0.15;  // [m] a target counts as reached within this distance
  std::string order = "given";        // "given" (plan order) or "shortest" (shortest tour from the start)
  template <class V>
  void visit(V& v) {
    v("acceptance_radius_m", acceptance_radius_m, greater_than(0.0));
    v("order", order, one_of({"given", "shortest"}));
  }
};

// Visits the targets one after the other, then holds over the last.
class TargetSequencer {
 public:
  explicit TargetSequencer(SequencerParams p = {}) : params_(std::move(p)) {}
  // Orders the targets (shortest: exact over permutations up to 8 targets, else
  // nearest neighbour improved by 2-opt) from start_W and starts at the first.
  void set_mission(const std::vector<Eigen::Vector3d>& targets_W, const Eigen::Vector3d& start_W);
  // Advances past every target within the acceptance radius of p_W, in order; true if it advanced.
  bool update(const Eigen::Vector3d& p_W);

  int total() const { return static_cast<int>(ordered_.size()); }
  int reached() const { return reached_; }
  bool complete() const { return total() > 0 && reached_ >= total(); }
  // The target being flown to (the last one once complete); nullptr without targets.
  const Eigen::Vector3d* current() const;
  // The one after the current; nullptr if none.
  const Eigen::Vector3d* next() const;
  // Index of the current target in the mission's own list (-1 without targets).
  int current_index() const;
  const std::vector<Eigen::Vector3d>& ordered() const { return ordered_; }
  const SequencerParams& params() const { return params_; }

 private:
  SequencerParams params_;
  std::vector<Eigen::Vector3d> ordered_;
  std::vector<int> order_;  // ordered_[i] = targets[order_[i]]
  int reached_ = 0;
};

// Length of the tour start -> targets in `order`.
double tour_length(const Eigen::Vector3d& start_W, const std::vector<Eigen::Vector3d>& targets_W,
                   const std::vector<int>& order);
// The order of the shortest tour from start_W through every target (open path).
std::vector<int> shortest_order(const Eigen::Vector3d& start_W, const std::vector<Eigen::Vector3d>& targets_W);

struct PathPoint {
  double t_s = 0.0;            // [s] time of the point (controller clock)
  Eigen::Vector3d p_W{0, 0, 0};  // [m]
  Eigen::Vector4d q_WB{1, 0, 0, 0};  // (w, x, y, z)
};

struct ControllerStatus {
  double solve_time_ms = 0.0;
  int iterations = 0;
  int solver_status = 0;    // Ipopt ApplicationReturnStatus for the NMPC; 0 otherwise
  std::string text;         // "solved", "fallback: ...", ...
  bool fallback_used = false;
  double cost = 0.0;
  double validation_error_m = 0.0;  // [m] CVODE vs RK4 over the plan (NMPC); 0 if not computed
};

// A controller's planned trajectory (the time-optimal plan it tracks), sampled: states and
// the inputs held from each sample to the next, at increasing plan times from 0. Ends at
// rest (the planner's brake leg). `id` increases by one per plan of a controller; `ok`
// false with `status` naming the target and the reason when the mission cannot be flown
// (then empty: the vehicle holds).
struct PlannedTrajectory {
  std::uint32_t id = 0;
  bool ok = true;
  std::string status;
  double planned_s = 0.0;  // [s] plan time the last target is passed at
  double latency_s = 0.0;  // [s] controller time from asking for the plan to flying it
  std::string why;         // why it was planned ("mission", "replan: 0.62 m off", ...)
  std::vector<double> t_s;
  std::vector<models::State> x;
  std::vector<models::Input> u;
};

// A controller: one call per control tick. Implementations never throw from update()
// and never return a non-finite or out-of-limit force.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;  // "nmpc", "autopilot"
  // A new mission, given the vehicle's state now.
  virtual void set_mission(const Mission& mission, const models::State& x) = 0;
  // Motor forces [N] for the measured state x at controller time t_s.
  virtual models::Input update(double t_s, const models::State& x) = 0;
  virtual const TargetSequencer& sequencer() const = 0;
  virtual ControllerStatus status() const = 0;
  // The controller's own prediction of where the vehicle goes (empty if it has none).
  virtual std::vector<PathPoint> predicted_path() const { return {}; }
  // The trajectory it flies (null if it plans none); a new pointer for each new plan.
  virtual std::shared_ptr<const PlannedTrajectory> planned_trajectory() const { return nullptr; }
};

}  // namespace vlrr::control
