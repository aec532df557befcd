#include "participants/lib/nmpc/lockstep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <sstream>
#include <thread>

#include "participants/lib/base/process.hpp"
#include "participants/lib/nmpc/controller.hpp"

namespace vlrr::nmpc {

control::Mission mission_from_scene(const Scene& scene) {
  control::Mission m;
  m.request_id = scene.name;
  for (const auto& t : scene.targets) m.targets_W.emplace_back(t.x, t.y, scene.flight_altitude_m);
  m.obstacles = scene.world_obstacles();
  m.arena = scene.arena.box();
  return m;
}

models::State start_state(const Scene& scene) {
  return models::hover_state(Eigen::Vector3d(scene.start[0], scene.start[1], scene.start[2]));
}

namespace {
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::lround(pos))];
}

LockstepResult fly_lockstep(control::Controller& controller, const control::Mission& mission,
                            const models::State& x0, const models::VehicleParams& vehicle,
                            const LockstepOptions& options) {
  models::Plant plant(options.plant, vehicle, options.seed);
  plant.set_obstacles(mission.obstacles);
  plant.reset(x0);
  controller.set_mission(mission, plant.state());
  LockstepResult res;
  res.targets_total = static_cast<int>(mission.targets_W.size());
  const double period = 1.0 / options.control_rate_hz;
  const auto n_ticks = static_cast<long>(std::ceil(options.timeout_s / period));
  res.solve_ms.reserve(static_cast<std::size_t>(n_ticks));
  res.iterations.reserve(static_cast<std::size_t>(n_ticks));
  double done_at = -1.0;
  int reached = 0;
  for (long i = 0; i < n_ticks; ++i) {
    const double t = static_cast<double>(i) * period;
    const models::State x = plant.state();
    const double cpu0 = thread_cpu_ms();
    const models::Input u = controller.update(t, x);
    res.update_cpu_ms.push_back(thread_cpu_ms() - cpu0);
    const control::ControllerStatus st = controller.status();
    res.solve_ms.push_back(st.solve_time_ms);
    res.iterations.push_back(st.iterations);
    if (st.fallback_used && res.fallbacks++ == 0) res.first_fallback = st.text;
    if (st.text.find("clamped") != std::string::npos) ++res.clamps;
    if (options.record_trajectory) res.trajectory.push_back({t, x, u});
    const int r = controller.sequencer().reached();
    while (reached < r) {
      res.reached_at_s.push_back(t);
      ++reached;
    }
    const Eigen::Vector3d p = x.segment<3>(models::kP);
    for (const auto& o : mission.obstacles)  // below the top: how far inside the keep-out (no margin)
      if (p.z() < o.height_m)
        res.max_keep_out_violation_m = std::max(res.max_keep_out_violation_m, -world::clearance_m(o, p, vehicle.radius_m));
    if (controller.sequencer().complete() && done_at < 0) done_at = t;
    if (done_at >= 0 && t - done_at >= options.hold_after_s) break;
    if (!plant.step(u, period)) ++res.plant_failures;
  }
  res.targets_reached = controller.sequencer().reached();
  res.completed = done_at >= 0;
  res.flight_time_s = res.completed ? done_at : options.timeout_s;
  res.min_clearance_m = plant.min_clearance_m();
  res.collisions = plant.collisions();
  return res;
}

nlohmann::json bench_nmpc(const std::string& preset, const std::string& scene_path) {
  const Scene scene = load_scene(scene_path);
  return bench_nmpc_flight(nmpc_preset(preset), scene, mission_from_scene(scene));
}

nlohmann::json bench_nmpc_flight(const NmpcParams& params, const Scene& scene, const control::Mission& mission) {
  const models::VehicleParams vehicle;
  NmpcController ctl(params, vehicle);
  LockstepOptions opt;
  opt.record_trajectory = false;
  const LockstepResult r = fly_lockstep(ctl, mission, start_state(scene), vehicle, opt);
  std::vector<double> it(r.iterations.begin(), r.iterations.end());
  nlohmann::json j;
  j["preset"] = params.preset;
  j["obstacles"] = mission.obstacles.size();
  j["scene"] = scene.name;
  j["N"] = params.ocp.N;
  j["dt"] = params.ocp.dt_s;
  j["hessian"] = params.solver.hessian;
  j["solves"] = r.solve_ms.size();
  j["solve_ms"] = {{"median", percentile(r.solve_ms, 0.5)},
                   {"p99", percentile(r.solve_ms, 0.99)},
                   {"max", r.solve_ms.empty() ? 0.0 : *std::max_element(r.solve_ms.begin(), r.solve_ms.end())}};
  j["iterations"] = {{"median", percentile(it, 0.5)}, {"max", it.empty() ? 0.0 : *std::max_element(it.begin(), it.end())}};
  j["flight"] = {{"completed", r.completed},
                 {"flight_s", r.flight_time_s},
                 {"acceptance_radius_m", params.sequencer.acceptance_radius_m},
                 {"targets_reached", r.targets_reached},
                 {"targets_total", r.targets_total},
                 {"min_clearance_m", std::isfinite(r.min_clearance_m) ? r.min_clearance_m : -1.0},
                 {"collisions", r.collisions},
                 {"fallbacks", r.fallbacks}};
  return j;
}

SolveFit probe_solve_fit(const NmpcParams& params, const models::VehicleParams& vehicle, double rate_hz) {
  // Above this share of the period a solve leaves too little for odometry, publishing and
  // the monitor's latency budget: a warning. Above the whole period: refused.
  constexpr double kSolveBudgetFraction = 0.8;
  SolveFit f;
  f.cap_ms = 1e3 * params.solver.max_cpu_time_s;
  f.period_ms = 1e3 / rate_hz;
  char buf[400];
  NmpcParams p = params;
  p.reference.mode = "target";
  p.reference.certify = false;
  p.reference.plan_async = false;
  p.solver.max_cpu_time_s = 10.0 * std::min(params.solver.max_cpu_time_s, 1e-3 * f.period_ms);  // a hopeless N still ends soon
  p.solver.time_cap_clock = "cpu";
  control::Mission m;
  m.arena = world::arena_box({-2.5, -2.5, 0.0}, {2.5, 2.5, 2.5});
  m.targets_W = {Eigen::Vector3d(2.0, 0.9, 1.0)};
  m.obstacles = {{0.9, 0.45, 0.10, 1.8}, {1.4, -0.2, 0.10, 1.8}};
  models::State x0 = models::State::Zero();
  x0[models::kP + 2] = 1.0;
  x0[models::kQ] = 1.0;  // level: q = (1, 0, 0, 0)
  NmpcController ctl(p, vehicle);
  LockstepOptions opt;
  opt.control_rate_hz = rate_hz;
  opt.timeout_s = 0.8;
  opt.record_trajectory = false;
  opt.plant.thrust_noise_enabled = false;
  // On a thread of its own at nice +10: at a node's start the other participants' loops
  // (the simulator's, the monitor's) keep the cores; the estimate counts CPU time only.
  LockstepResult r;
  std::thread probe([&] {
    lower_thread_priority(10);
    r = fly_lockstep(ctl, m, x0, vehicle, opt);
  });
  probe.join();
  constexpr std::size_t kCold = 3;  // the first solves start cold
  std::vector<double> its, per_it, cpu;
  for (std::size_t i = kCold; i < r.iterations.size() && i < r.update_cpu_ms.size(); ++i) {
    const double n = std::max(1, r.iterations[i]);
    its.push_back(n);
    per_it.push_back(r.update_cpu_ms[i] / n);
    cpu.push_back(r.update_cpu_ms[i]);
  }
  f.solves = static_cast<int>(its.size());
  f.iterations_p90 = percentile(its, 0.9);
  f.iteration_ms = percentile(per_it, 0.1);
  std::vector<double> est;
  for (double n : its) est.push_back(n * f.iteration_ms);
  f.estimate_p90_ms = percentile(est, 0.9);
  f.median_ms = percentile(cpu, 0.5);
  const double budget_ms = kSolveBudgetFraction * f.period_ms;
  if (f.solves == 0 || f.estimate_p90_ms > f.period_ms) {
    std::snprintf(buf, sizeof buf,
                  "N %d: a solve needs about %.1f ms of CPU on an idle core (90th percentile of %d probe solves: "
                  "%.0f iterations x %.2f ms), more than the %.1f ms control period; shorten the horizon (ocp.N) "
                  "or use a preset",
                  p.ocp.N, f.estimate_p90_ms, f.solves, f.iterations_p90, f.iteration_ms, f.period_ms);
    f.reason = buf;
  } else if (f.cap_ms >= f.period_ms) {
    // Lifted on purpose (e.g. recorded playback, where solves are capped by iterations only).
    std::snprintf(buf, sizeof buf,
                  "the solver's CPU-time cap (solver.max_cpu_time_s) %.1f ms is not below the control period %.1f ms: "
                  "a slow solve overruns the period",
                  f.cap_ms, f.period_ms);
    f.warning = buf;
  } else if (f.estimate_p90_ms > std::min(f.cap_ms, budget_ms)) {
    std::snprintf(buf, sizeof buf,
                  "N %d: a solve needs about %.1f ms on an idle core (90th percentile), above the %.1f ms CPU-time cap "
                  "or %.0f %% of the period: solves will often stop at the cap (raise solver.max_cpu_time_s or shorten "
                  "ocp.N)",
                  p.ocp.N, f.estimate_p90_ms, f.cap_ms, 100 * kSolveBudgetFraction);
    f.warning = buf;
  }
  f.fits = f.reason.empty();
  return f;
}

std::string SolveFit::summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%d probe solves: p90 %.0f iterations x %.2f ms = %.2f ms on an idle core (cap %.1f ms, period %.1f "
                "ms); measured median %.2f ms",
                solves, iterations_p90, iteration_ms, estimate_p90_ms, cap_ms, period_ms, median_ms);
  return buf;
}

nlohmann::json bench_nmpc_sweep(const std::string& preset, const std::string& scene_path) {
  const Scene scene = load_scene(scene_path);
  const control::Mission base = mission_from_scene(scene);
  nlohmann::json out;
  out["preset"] = preset;
  out["scene"] = scene.name;
  out["horizon"] = nlohmann::json::array();
  for (int N : {10, 20, 40, 80}) {
    NmpcParams p = nmpc_preset(preset);
    p.ocp.N = N;
    out["horizon"].push_back(bench_nmpc_flight(p, scene, base));
  }
  out["obstacles"] = nlohmann::json::array();
  for (int count : {0, 2, 8, 32}) {
    control::Mission m = base;
    m.obstacles.resize(std::min(m.obstacles.size(), static_cast<std::size_t>(count)));
    // The rest on a ring 1 m outside the arena: evaluated on every node, never binding.
    const Eigen::Vector3d c = 0.5 * (m.arena.min_W + m.arena.max_W);
    const double R = 0.5 * (m.arena.max_W - m.arena.min_W).head<2>().norm() + 1.0;
    for (int k = static_cast<int>(m.obstacles.size()); k < count; ++k) {
      const double a = 2.0 * M_PI * k / count;
      m.obstacles.push_back({c.x() + R * std::cos(a), c.y() + R * std::sin(a), 0.10, 1.8});
    }
    out["obstacles"].push_back(bench_nmpc_flight(nmpc_preset(preset), scene, m));
  }
  return out;
}

std::string bench_nmpc_sweep_table(const nlohmann::json& j) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "NMPC solve-time sweep: preset %s, scene %s (one core, lockstep flights)\n",
                j.value("preset", "").c_str(), j.value("scene", "").c_str());
  o << buf;
  std::snprintf(buf, sizeof buf, "  %-9s %5s %9s %9s %9s %9s %7s %9s %s\n", "sweep", "N", "obstacles", "median", "p99",
                "max [ms]", "solves", "flight", "");
  o << buf;
  for (const char* part : {"horizon", "obstacles"})
    for (const auto& r : j.at(part)) {
      const auto& s = r.at("solve_ms");
      const auto& f = r.at("flight");
      std::snprintf(buf, sizeof buf, "  %-9s %5d %9d %9.3f %9.3f %9.3f %7d %8.2fs %s\n", part, r.value("N", 0),
                    r.value("obstacles", 0), s.value("median", 0.0), s.value("p99", 0.0), s.value("max", 0.0),
                    r.value("solves", 0), f.value("flight_s", 0.0), f.value("completed", false) ? "" : "NOT completed");
      o << buf;
    }
  return o.str();
}

std::string bench_nmpc_table(const nlohmann::json& j) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "NMPC bench: preset %s, scene %s, N %d, dt %.3f s, hessian %s\n",
                j.value("preset", "").c_str(), j.value("scene", "").c_str(), j.value("N", 0), j.value("dt", 0.0),
                j.value("hessian", "").c_str());
  o << buf;
  std::snprintf(buf, sizeof buf, "  %-22s %10s %10s %10s\n", "", "median", "p99", "max");
  o << buf;
  const auto& s = j["solve_ms"];
  std::snprintf(buf, sizeof buf, "  %-22s %10.3f %10.3f %10.3f\n", "solve time [ms]", s.value("median", 0.0),
                s.value("p99", 0.0), s.value("max", 0.0));
  o << buf;
  const auto& it = j["iterations"];
  std::snprintf(buf, sizeof buf, "  %-22s %10.0f %10s %10.0f\n", "iterations", it.value("median", 0.0), "",
                it.value("max", 0.0));
  o << buf;
  const auto& f = j["flight"];
  std::snprintf(buf, sizeof buf,
                "  solves %d; flight %s in %.2f s (acceptance %.2f m), targets %d/%d, min clearance %.3f m, "
                "collisions %d, fallbacks %d\n",
                j.value("solves", 0), f.value("completed", false) ? "completed" : "NOT completed",
                f.value("flight_s", 0.0), f.value("acceptance_radius_m", 0.0), f.value("targets_reached", 0),
                f.value("targets_total", 0), f.value("min_clearance_m", 0.0), f.value("collisions", 0),
                f.value("fallbacks", 0));
  o << buf;
  return o.str();
}

}  // namespace vlrr::nmpc
