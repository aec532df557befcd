// Development tool: nmpc-fly PRESET SCENE [OVERRIDES.yaml] [--traj FILE.csv]
// Flies the scene in lockstep and prints the bench JSON (plus per-target times).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"

int main(int argc, char** argv) {
  using namespace vlrr;
  using namespace vlrr::nmpc;
  if (argc < 3) {
    std::fprintf(stderr, "usage: nmpc-fly PRESET SCENE [OVERRIDES.yaml] [--traj FILE]\n");
    return 2;
  }
  try {
    std::string preset = argv[1], scene_path = argv[2], overrides, traj;
    double timeout = 20.0;
    for (int i = 3; i < argc; ++i) {
      std::string a = argv[i];
      if (a == "--traj" && i + 1 < argc) traj = argv[++i];
      else if (a == "--timeout" && i + 1 < argc) timeout = std::stod(argv[++i]);
      else overrides = a;
    }
    NmpcParams p = nmpc_preset(preset);
    if (!overrides.empty()) {
      std::ifstream f(overrides);
      std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      text = "nmpc:\n  preset: " + preset + "\n" + [&] {
        std::string out, line;
        std::istringstream is(text);
        while (std::getline(is, line)) out += "  " + line + "\n";
        return out;
      }();
      p = load_nmpc_params_string(text, overrides);
    }
    const Scene scene = load_scene(scene_path);
    models::VehicleParams vehicle;
    NmpcController ctl(p, vehicle);
    LockstepOptions opt;
    opt.timeout_s = timeout;
    const LockstepResult r = fly_lockstep(ctl, mission_from_scene(scene), start_state(scene), vehicle, opt);
    std::vector<double> it(r.iterations.begin(), r.iterations.end());
    nlohmann::json j;
    j["N"] = p.ocp.N;
    j["solve_ms"] = {percentile(r.solve_ms, 0.5), percentile(r.solve_ms, 0.99), percentile(r.solve_ms, 1.0)};
    j["iters"] = {percentile(it, 0.5), percentile(it, 1.0)};
    j["completed"] = r.completed;
    j["flight_s"] = r.flight_time_s;
    j["reached_at"] = r.reached_at_s;
    j["min_clear"] = r.min_clearance_m;
    j["collisions"] = r.collisions;
    j["fallbacks"] = r.fallbacks;
    j["clamps"] = r.clamps;
    j["first_fallback"] = r.first_fallback;
    j["keep_out_violation"] = r.max_keep_out_violation_m;
    std::cout << j.dump() << "\n";
    if (!traj.empty()) {
      std::ofstream f(traj);
      f << "t,x,y,z,vx,vy,vz,u1,u2,u3,u4\n";
      for (const auto& s : r.trajectory)
        f << s.t_s << "," << s.x[0] << "," << s.x[1] << "," << s.x[2] << "," << s.x[3] << "," << s.x[4] << ","
          << s.x[5] << "," << s.u[0] << "," << s.u[1] << "," << s.u[2] << "," << s.u[3] << "\n";
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nmpc-fly: %s\n", e.what());
    return 1;
  }
  return 0;
}
