// Google Benchmark of one warm NMPC solve: the solver state of a closed-loop scene-1
// flight (lockstep, plant on) is snapshotted at every 5th tick of its first 3 s (59
// ticks: cruise, obstacle passes and target switches); each benchmark iteration restores
// one snapshot and solves that tick's problem, so every solve starts from exactly the
// warm start the controller had (time caps as the preset's). Counters: mean iterations,
// share converged, and the median / p99 / max of the solve's wall time [ms].
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"

namespace {

using namespace vlrr;
using namespace vlrr::nmpc;

struct Tick {
  WarmStart ws;
  double t_s;
  models::State x;
  Reference ref;
};

struct Replay {
  NmpcParams params;
  std::unique_ptr<NmpcController> ctl;
  std::vector<Tick> ticks;
};

Replay make_replay(const std::string& preset, const std::string& overrides_yaml) {
  Replay r;
  r.params = overrides_yaml.empty() ? nmpc_preset(preset)
                                    : load_nmpc_params_string("nmpc:\n  preset: " + preset + "\n" + overrides_yaml, "bench");
  const Scene scene = load_scene(std::string(VLRR_SOURCE_DIR) + "/scenes/scene1.yaml");
  const control::Mission mission = mission_from_scene(scene);
  models::VehicleParams vehicle;
  r.ctl = std::make_unique<NmpcController>(r.params, vehicle);
  models::Plant plant(models::PlantParams{}, vehicle, 1);
  plant.set_obstacles(mission.obstacles);
  plant.reset(start_state(scene));
  r.ctl->set_mission(mission, plant.state());
  for (int i = 0; i < 300; ++i) {
    const double t = 0.01 * i;
    const WarmStart ws = r.ctl->solver().warm_start();
    const models::State x = plant.state();
    const models::Input u = r.ctl->update(t, x);
    if (i > 0 && i % 5 == 0) r.ticks.push_back({ws, t, x, r.ctl->reference()});
    plant.step(u, 0.01);
  }
  return r;
}

void warm_solve(benchmark::State& state, const std::string& preset, const std::string& overrides) {
  Replay r = make_replay(preset, overrides);
  std::size_t j = 0;
  double iters = 0, n = 0, converged = 0;
  std::vector<double> ms;
  for (auto _ : state) {
    state.PauseTiming();
    const Tick& tk = r.ticks[j++ % r.ticks.size()];
    r.ctl->solver().set_warm_start(tk.ws);
    state.ResumeTiming();
    const SolveResult res = r.ctl->solver().solve(tk.t_s, tk.x, tk.ref);
    state.PauseTiming();
    iters += res.iterations;
    converged += res.converged ? 1 : 0;
    n += 1;
    ms.push_back(res.solve_ms);
    state.ResumeTiming();
  }
  state.counters["iterations"] = n > 0 ? iters / n : 0;
  state.counters["converged"] = n > 0 ? converged / n : 0;
  // Per-solve wall time of the Ipopt call [ms] (SolveResult::solve_ms).
  state.counters["median_ms"] = percentile(ms, 0.5);
  state.counters["p99_ms"] = percentile(ms, 0.99);
  state.counters["max_ms"] = percentile(ms, 1.0);
}

BENCHMARK_CAPTURE(warm_solve, paper, std::string("paper"), std::string(""))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, default, std::string("default"), std::string(""))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, paper_gauss_newton, std::string("paper"), std::string("  solver:\n    hessian: gauss_newton\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, paper_limited_memory, std::string("paper"),
                  std::string("  solver:\n    hessian: limited_memory\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, default_gauss_newton, std::string("default"),
                  std::string("  solver:\n    hessian: gauss_newton\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, default_limited_memory, std::string("default"),
                  std::string("  solver:\n    hessian: limited_memory\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, paper_x0_equality, std::string("paper"),
                  std::string("  solver:\n    initial_state: equality\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, paper_mumps, std::string("paper"), std::string("  solver:\n    linear_solver: mumps\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, default_mumps, std::string("default"), std::string("  solver:\n    linear_solver: mumps\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, paper_mumps_mc64_off, std::string("paper"),
                  std::string("  solver:\n    linear_solver: mumps\n    mumps_permuting_scaling: 0\n"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(warm_solve, paper_primal_only, std::string("paper"),
                  std::string("  solver:\n    warm_start_duals: false\n"))
    ->Unit(benchmark::kMillisecond);

}  // namespace
