#include "participants/cli/bench_mission.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "models/plant.hpp"
#include "participants/cli/commands.hpp"
#include "participants/lib/autopilot/autopilot_controller.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/scene/scene.hpp"
#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"
#include "participants/lib/planner/planner.hpp"
#include "participants/lib/monitor/gated_flight.hpp"

namespace vlrr::benchmission {

namespace {

std::unique_ptr<control::Controller> make_controller(const std::string& name, const models::VehicleParams& vp) {
  if (name == "nmpc") return std::make_unique<nmpc::NmpcController>(nmpc::nmpc_preset("default"), vp);
  if (name == "nmpc-paper") return std::make_unique<nmpc::NmpcController>(nmpc::nmpc_preset("paper"), vp);
  if (name == "nmpc-fast") return std::make_unique<nmpc::NmpcController>(nmpc::nmpc_preset("fast"), vp);
  if (name == "autopilot") return std::make_unique<autopilot::AutopilotController>(autopilot::AutopilotParams{}, vp);
  throw ConfigError("bench mission: unknown controller '" + name +
                    "' (nmpc, nmpc-paper, nmpc-fast, autopilot)");
}

// The scene's physical limit (planner at thrust margin 1, no margins; vlrr plan --limit),
// in the controllers' target order (given); 0 when it cannot be planned.
double physical_limit_s(const Scene& scene) {
  const planner::PlanResult r = planner::plan(planner::problem_from_scene(scene), planner::physical_limit_params(), models::VehicleParams{});
  return r.ok() ? r.planned_s : 0.0;
}

// One flight: controller -> safety monitor -> plant (safety::fly_gated, with the options'
// link faults).
nlohmann::json fly(const Scene& scene, const std::string& name, const Options& o, std::uint64_t fault_seed) {
  safety::GatedOptions go;
  // The controllers and the monitor know the vehicle as identified (its drag); the plant is the truth.
  models::VehicleParams vp = models::identified_on(models::VehicleParams{}, go.plant);
  for (double& d : vp.drag_coeff_N_per_mps) d *= o.drag_scale;
  auto ctl = make_controller(name, vp);
  const control::Mission mission = nmpc::mission_from_scene(scene);
  safety::SafetyParams sp;
  sp.set_geofence(scene.arena.box());
  go.timeout_s = o.timeout_s;
  go.plant_seed = o.seed;
  if (o.faults == "loaded") go.faults = safety::loaded_machine_faults(fault_seed);
  const safety::GatedResult g = safety::fly_gated(*ctl, mission, nmpc::start_state(scene), vp, sp, go);
  nlohmann::json r;
  r["scene"] = scene.name;
  r["controller"] = name;
  r["faults"] = o.faults;
  r["drag_scale"] = o.drag_scale;
  r["fault_seed"] = fault_seed;
  r["perception_s"] = 0.0;
  r["completed"] = g.completed;
  r["flight_s"] = g.flight_s;
  r["total_s"] = g.flight_s;
  r["targets_reached"] = g.targets_reached;
  r["targets_total"] = g.targets_total;
  r["min_clearance_m"] = std::isfinite(g.min_clearance_m) ? g.min_clearance_m : -1.0;
  r["collisions"] = g.collisions;
  r["keep_out_entries"] = g.keep_out_entries;
  r["vetoes"] = g.vetoes;
  r["veto_reasons"] = g.veto_reasons;
  r["first_veto_s"] = g.first_veto_s;
  r["first_veto_reasons"] = g.first_veto_reasons;
  r["first_veto_p_m"] = {g.first_veto_x[0], g.first_veto_x[1], g.first_veto_x[2]};
  r["first_veto_v_mps"] = {g.first_veto_x[3], g.first_veto_x[4], g.first_veto_x[5]};
  r["brake_episodes"] = g.brake_episodes;
  r["max_brake_climb_m"] = g.max_brake_climb_m;
  r["max_z_m"] = g.max_z_m;
  r["motor_cuts"] = g.motor_cuts;
  return r;
}

}  // namespace

nlohmann::json run(const Options& o) {
  for (const auto& c : o.controllers) make_controller(c, models::VehicleParams{});  // names checked up front
  std::vector<Scene> scenes;
  for (const auto& f : o.scenes) scenes.push_back(load_scene(f));
  for (int i = 0; i < o.random; ++i) {
    Scene s = random_scene(RandomSceneOptions{}, o.seed + static_cast<std::uint64_t>(i));
    s.name = "random" + std::to_string(i);
    scenes.push_back(s);
  }
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& s : scenes) {
    const double limit = o.limit ? physical_limit_s(s) : 0.0;
    for (const auto& c : o.controllers) {
      for (int k = 0; k < std::max(1, o.repeats); ++k) {
        nlohmann::json r = fly(s, c, o, o.seed + static_cast<std::uint64_t>(k));
        r["limit_s"] = limit;
        r["ratio_to_limit"] = limit > 0 && r["completed"].get<bool>() ? r["flight_s"].get<double>() / limit : 0.0;
        if (o.progress)
          std::fprintf(stderr, "%-10s %-11s %s %6.2f s, clearance %.3f m, collisions %d, vetoes %llu, climb %.2f m %s\n",
                       s.name.c_str(), c.c_str(), r["completed"].get<bool>() ? "done" : "FAIL",
                       r["flight_s"].get<double>(), r["min_clearance_m"].get<double>(), r["collisions"].get<int>(),
                       static_cast<unsigned long long>(r["vetoes"].get<std::uint64_t>()),
                       r["max_brake_climb_m"].get<double>(), r["veto_reasons"].dump().c_str());
        rows.push_back(r);
      }
    }
  }
  // Summary per controller.
  std::map<std::string, double> auto_time;  // scene -> autopilot flight time (completed)
  for (const auto& r : rows)
    if (r["controller"] == "autopilot" && r["completed"].get<bool>()) auto_time[r["scene"]] = r["flight_s"];
  nlohmann::json summary = nlohmann::json::array();
  for (const auto& c : o.controllers) {
    int n = 0, ok = 0, col = 0, ko = 0;
    double climb = 0;
    std::uint64_t vetoes = 0;
    double t_sum = 0, clear = std::numeric_limits<double>::infinity(), ratio_sum = 0, lim_sum = 0;
    int ratio_n = 0, lim_n = 0;
    for (const auto& r : rows) {
      if (r["controller"] != c) continue;
      ++n;
      col += r["collisions"].get<int>();
      ko += r["keep_out_entries"].get<int>();
      climb = std::max(climb, r["max_brake_climb_m"].get<double>());
      vetoes += r["vetoes"].get<std::uint64_t>();
      if (r["min_clearance_m"].get<double>() >= 0) clear = std::min(clear, r["min_clearance_m"].get<double>());
      if (!r["completed"].get<bool>()) continue;
      ++ok;
      t_sum += r["flight_s"].get<double>();
      if (r["ratio_to_limit"].get<double>() > 0) lim_sum += r["ratio_to_limit"].get<double>(), ++lim_n;
      const auto it = auto_time.find(r["scene"]);
      if (it != auto_time.end()) {
        ratio_sum += r["flight_s"].get<double>() / it->second;
        ++ratio_n;
      }
    }
    nlohmann::json s;
    s["controller"] = c;
    s["flights"] = n;
    s["success_rate"] = n > 0 ? static_cast<double>(ok) / n : 0.0;
    s["mean_flight_s"] = ok > 0 ? t_sum / ok : 0.0;
    s["min_clearance_m"] = std::isfinite(clear) ? clear : -1.0;
    s["collisions"] = col;
    s["keep_out_entries"] = ko;
    s["vetoes"] = vetoes;
    s["max_brake_climb_m"] = climb;
    s["time_ratio_to_autopilot"] = ratio_n > 0 ? ratio_sum / ratio_n : 0.0;
    s["ratio_to_limit"] = lim_n > 0 ? lim_sum / lim_n : 0.0;
    summary.push_back(s);
  }
  return {{"rows", rows}, {"summary", summary}};
}

std::string table(const nlohmann::json& j) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-10s %-11s %9s %7s %6s %8s %10s %5s %5s %7s %6s\n", "scene", "controller", "flight_s",
                "limit_s", "ratio", "targets", "clearance", "coll", "keep", "vetoes", "climb");
  o << buf;
  for (const auto& r : j["rows"]) {
    std::snprintf(buf, sizeof buf, "%-10s %-11s %9.2f %7.2f %6.2f %4d/%-3d %10.3f %5d %5d %7llu %6.2f%s\n",
                  r["scene"].get<std::string>().c_str(), r["controller"].get<std::string>().c_str(),
                  r["flight_s"].get<double>(), r["limit_s"].get<double>(), r["ratio_to_limit"].get<double>(),
                  r["targets_reached"].get<int>(), r["targets_total"].get<int>(),
                  r["min_clearance_m"].get<double>(), r["collisions"].get<int>(), r["keep_out_entries"].get<int>(),
                  static_cast<unsigned long long>(r["vetoes"].get<std::uint64_t>()), r["max_brake_climb_m"].get<double>(),
                  r["completed"].get<bool>() ? "" : "  NOT COMPLETED");
    o << buf;
  }
  o << "\nsummary (acceptance 0.15 m; plant with drag, motor lag, noise; safety monitor in the loop";
  if (!j["rows"].empty() && j["rows"][0].value("faults", "none") != "none")
    o << "; faults " << j["rows"][0]["faults"].get<std::string>();
  if (!j["rows"].empty() && j["rows"][0].value("drag_scale", 1.0) != 1.0)
    o << "; the drag told to the controllers x" << j["rows"][0]["drag_scale"].get<double>();
  o << ")\n";
  std::snprintf(buf, sizeof buf, "%-11s %7s %8s %10s %10s %5s %5s %7s %9s %9s\n", "controller", "flights", "success",
                "mean_s", "clearance", "coll", "keep", "vetoes", "ratio_ap", "ratio_lim");
  o << buf;
  for (const auto& s : j["summary"]) {
    std::snprintf(buf, sizeof buf, "%-11s %7d %7.0f%% %10.2f %10.3f %5d %5d %7llu %9.2f %9.2f\n",
                  s["controller"].get<std::string>().c_str(), s["flights"].get<int>(),
                  100.0 * s["success_rate"].get<double>(), s["mean_flight_s"].get<double>(),
                  s["min_clearance_m"].get<double>(), s["collisions"].get<int>(), s["keep_out_entries"].get<int>(),
                  static_cast<unsigned long long>(s["vetoes"].get<std::uint64_t>()),
                  s["time_ratio_to_autopilot"].get<double>(), s["ratio_to_limit"].get<double>());
    o << buf;
  }
  return o.str();
}

}  // namespace vlrr::benchmission

// ---- the CLI command ----

namespace vlrr::cli {

void add_bench_mission_command(CLI::App* bench, Context& ctx) {
  auto o = std::make_shared<benchmission::Options>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = bench->add_subcommand(
      "mission", "lockstep flights of scenes: NMPC default vs NMPC paper preset vs autopilot, behind the safety monitor");
  cmd->add_option("--scene", o->scenes, "scene files (default: the paper's scenes 1 and 2)");
  cmd->add_option("--random", o->random, "plus this many random scenes");
  cmd->add_option("--seed", o->seed, "seed of the random scenes and the plant noise");
  cmd->add_option("--drag-scale", o->drag_scale,
                  "the drag the controllers and the monitor are told, x the plant's (1: exact; 0.7, 1.3: identified 30 % off)")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--timeout", o->timeout_s, "per flight [s]");
  cmd->add_option("--faults", o->faults, "none, or loaded: the late odometry, slow answers and stalls of a loaded machine")
      ->check(CLI::IsMember({"none", "loaded"}));
  cmd->add_option("--repeats", o->repeats, "flights per scene and controller (fault seeds seed, seed+1, ...)")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--controllers", o->controllers, "subset of: nmpc nmpc-paper nmpc-fast autopilot");
  cmd->add_flag("--limit,!--no-limit", o->limit, "skip the physical limit per scene (vlrr plan --limit, ~1 s a scene)");
  cmd->add_flag("--json", *json, "one JSON object on stdout");
  cmd->callback([&ctx, o, json] {
    guarded(ctx, "vlrr bench mission", [&] {
      if (o->scenes.empty() && o->random == 0) {
        const std::string src = source_dir();
        o->scenes = {src + "/scenes/scene1.yaml", src + "/scenes/scene2.yaml"};
      }
      const nlohmann::json r = benchmission::run(*o);
      if (*json)
        std::cout << r.dump() << std::endl;
      else
        std::cout << benchmission::table(r);
      return 0;
    });
  });
}

}  // namespace vlrr::cli
