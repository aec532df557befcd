// Lockstep closed-loop flights (faster than real time, in process) and the NMPC
// benchmark of `vlrr bench nmpc` (no DDS in here).
//
// A flight: the plant (models/plant.hpp: drag, motor lag, thrust noise, floor, collisions
// as configured) starts hovering at the scene's start; every control period the
// controller gets the plant's true state and its command is held for one period; the
// flight ends when every target has been reached (controller's sequencer) or at timeout.
// Deterministic for a given controller, plant seed and mission (solve times aside).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/plant.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/scene/scene.hpp"
#include "participants/lib/nmpc/params.hpp"

namespace vlrr::nmpc {

struct LockstepOptions {
  double control_rate_hz = 100.0;
  double timeout_s = 20.0;         // [s] plant time
  double hold_after_s = 0.0;       // [s] keep flying after completion (e.g. to check the hover)
  std::uint64_t seed = 1;          // plant noise
  models::PlantParams plant;       // drag, lag, noise on by default
  bool record_trajectory = true;
};

struct LockstepSample {
  double t_s = 0.0;
  models::State x;
  models::Input u;
};

struct LockstepResult {
  bool completed = false;
  double flight_time_s = 0.0;   // [s] start to the last target reached (timeout if not completed)
  int targets_reached = 0;
  int targets_total = 0;
  double min_clearance_m = 0.0; // [m] plant's smallest clearance (+inf without obstacles)
  int collisions = 0;
  int fallbacks = 0;            // ticks whose status said fallback
  int clamps = 0;               // ticks whose status text said clamped
  int plant_failures = 0;
  std::string first_fallback;   // status text of the first fallback tick (empty: none)
  std::vector<double> solve_ms;  // per tick
  std::vector<int> iterations;   // per tick
  std::vector<double> update_cpu_ms;  // per tick: CPU time of the controller's update (this thread)
  std::vector<double> reached_at_s;  // [s] time each target was reached
  std::vector<LockstepSample> trajectory;
  double max_keep_out_violation_m = 0.0;  // [m] deepest entry into radius+vehicle radius+0 (>0: entered)
};

// The controller's view of a scene: targets at the flight altitude, obstacles, arena.
control::Mission mission_from_scene(const Scene& scene);
// Hovering at the scene's start.
models::State start_state(const Scene& scene);

LockstepResult fly_lockstep(control::Controller& controller, const control::Mission& mission,
                            const models::State& x0, const models::VehicleParams& vehicle,
                            const LockstepOptions& options = {});

// Whether a configuration's solves fit its control period, measured at start (issue 18): a
// 0.8 s lockstep flight (on a thread at nice +10) of a probe mission (hovering at (0, 0, 1) toward a target 2.2 m off
// past two obstacles, the arena ±2.5 m) with the parameters' horizon, weights and iteration
// cap, point to point (a trajectory preset tracks its reference with an NLP of the same
// size; the planner runs on its own thread), the CPU-time cap lifted to 10x so every solve
// shows the iterations it needs. The estimate of a solve on an idle core is its iterations
// times the cost of one iteration (the 10th percentile over the probe's solves of CPU time
// per iteration: what a solve costs when nothing else runs). Iterations are deterministic
// and the cheapest iterations are not slowed by load, so a busy machine (the launcher starts
// every participant at once) does not turn a fitting configuration away. It fits when the
// 90th percentile of the estimate is within the period; an estimate above the cap or 80 % of
// the period (solves will often stop there) and a cap not below the period are warnings.
struct SolveFit {
  bool fits = false;
  int solves = 0;             // warm solves measured (the first few, cold, left out)
  double iterations_p90 = 0;  // Ipopt iterations per solve, 90th percentile
  double iteration_ms = 0;    // [ms] CPU time of one iteration (10th percentile)
  double estimate_p90_ms = 0; // [ms] estimated CPU time per solve on an idle core, 90th percentile
  double median_ms = 0;       // [ms] CPU time per solve measured (load included)
  double cap_ms = 0;          // [ms] the warm solves' CPU-time cap
  double period_ms = 0;       // [ms] the control period
  std::string reason;         // why not, with the figures (empty when it fits)
  std::string warning;        // fits, but the estimate is above the CPU-time cap
  std::string summary() const;  // one line with the figures, for the log
};
SolveFit probe_solve_fit(const NmpcParams& params, const models::VehicleParams& vehicle, double rate_hz);

// Median / percentile helpers (q in [0, 1], nearest rank on the sorted copy).
double percentile(std::vector<double> v, double q);

// `vlrr bench nmpc`: a closed-loop lockstep flight of the scene with the named preset.
// JSON: preset, N, dt, solves, solve_ms {median, p99, max}, iterations {median, max},
// and flight {completed, flight_s, targets_reached, targets_total, min_clearance_m,
// collisions, fallbacks}. Throws ConfigError for an unknown preset or a bad scene file.
nlohmann::json bench_nmpc(const std::string& preset, const std::string& scene_path);
// The same flight with these parameters (any N, obstacles as given by the mission).
nlohmann::json bench_nmpc_flight(const NmpcParams& params, const Scene& scene, const control::Mission& mission);

// `vlrr bench nmpc --sweep`: the preset's solve time (median, p99, max) against the horizon
// length N (10, 20, 40, 80 at the preset's dt, the scene's obstacles) and against the
// obstacle count (0, 2, 8, 32 at the preset's N: the scene's first obstacles, then ones on a
// ring outside the arena that never bind, so only their rows cost). JSON: {"preset",
// "scene", "horizon": [row...], "obstacles": [row...]}, each row the object of
// bench_nmpc_flight plus "obstacles".
nlohmann::json bench_nmpc_sweep(const std::string& preset, const std::string& scene_path);
std::string bench_nmpc_sweep_table(const nlohmann::json& result);
// The same JSON as a human table.
std::string bench_nmpc_table(const nlohmann::json& result);

}  // namespace vlrr::nmpc
