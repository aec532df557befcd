// `vlrr bench mission`: lockstep flights (faster than real time, one process) of scenes
// by the NMPC default preset, the NMPC paper preset and the autopilot baseline, each
// behind the safety monitor library (the same gate as over DDS), on the simulator plant
// with drag, motor lag and thrust noise. Targets and obstacles are the scene's ground truth
// (perception is benchmarked by `vlrr perception eval`).
//
// JSON: {"rows": [{scene, controller, perception_s (0), flight_s, total_s, completed,
//   targets_reached, targets_total, min_clearance_m, collisions, keep_out_entries, vetoes}],
//   "summary": [{controller, flights, success_rate, mean_flight_s, min_clearance_m,
//   collisions, keep_out_entries, vetoes, time_ratio_to_autopilot}]}
// time_ratio_to_autopilot: mean over the scenes both completed of flight_s / autopilot's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vlrr::benchmission {

struct Options {
  std::vector<std::string> scenes;  // scene files
  int random = 0;                   // plus this many random scenes
  std::uint64_t seed = 1;           // of the random scenes and the plant noise
  double timeout_s = 30.0;          // [s] per flight
  std::vector<std::string> controllers{"nmpc", "nmpc-paper", "autopilot"};
  bool progress = true;             // a line per flight on stderr
  std::string faults = "none";      // none | loaded (safety::loaded_machine_faults)
  int repeats = 1;                  // flights per scene and controller, fault seeds seed, seed+1, ...
  bool limit = true;                // each scene's physical limit (the planner) and the ratios to it
  // The drag the controllers and the monitor are told, as a multiple of the plant's (1: the
  // exact identification; 0.7 / 1.3: a lab's identification 30 % off).
  double drag_scale = 1.0;
};

// Throws ConfigError for a bad scene file or an unknown controller name.
nlohmann::json run(const Options& options);
std::string table(const nlohmann::json& result);

}  // namespace vlrr::benchmission
