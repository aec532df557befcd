// Perception evaluation: the paper's Tables I and II for any scene.
//
// Inputs:  scenes (ground truth), render options and seed, detector parameters.
// Outputs: per object the ground truth, the detection matched to it and the error; per
//          scene the largest error, the share within 25 cm and the latency (command
//          interpretation + detection, not rendering); as JSON (keys of ARCHITECTURE.md)
//          and as a human table.
// Sweeps: the same scene rendered under several seeds, optionally with the conditions
//          (floor, lighting, noise, blur, distractors) varied per seed; the worst render and
//          the latency spread are reported.
// Matching: per kind (target / obstacle), the globally nearest pairs first, within
//          `match_radius_m`; a detection left over is a false detection (an entry with
//          gt null), an object left over is missed (detected null).
#pragma once

#include "participants/lib/scene/scene.hpp"
#include "participants/lib/perception/detect.hpp"
#include "participants/lib/perception/render.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vlrr::perception {

struct EvalOptions {
  RenderOptions render;
  std::uint64_t seed = 1;
  DetectorParams detector;
  bool detector_height_from_scene = true;  // box-top (mast) height = the scene's mean target (obstacle) height
  double match_radius_m = 0.5;
  double accurate_within_m = 0.25;         // the paper's criterion
};

struct EvalObject {
  std::string kind;                       // "target" or "obstacle"
  std::optional<Eigen::Vector2d> gt;      // nullopt: a false detection
  std::optional<Eigen::Vector2d> detected;  // nullopt: missed
  std::optional<double> error_m;
  double confidence = 0;
};

struct SceneEval {
  std::string name;
  std::vector<EvalObject> objects;
  double max_error_m = 0;  // over matched objects; +inf if any object was missed
  double within_25cm = 0;  // share of ground-truth objects detected within accurate_within_m
  double latency_ms = 0;   // command + detection
  int missed = 0;
  int false_detections = 0;
  std::string error;       // command or detection failure, empty on success
};

// Matches detections (of one photo) to the scene's ground truth.
SceneEval match_detections(const Scene& scene, const std::vector<Detection>& detections, double match_radius_m = 0.5,
                           double accurate_within_m = 0.25);

// Renders the scene, interprets its command, detects, matches. `image_out` / `detections_out`
// receive the photo and the detections when given.
SceneEval evaluate_scene(const Scene& scene, const EvalOptions& options, cv::Mat* image_out = nullptr,
                         std::vector<Detection>* detections_out = nullptr);

// Render conditions drawn from `seed` (deterministic): floor colour, brightness and texture,
// exposure, light gradient, vignette and spots, noise, blur and the distractor counts, each
// between the clean and a little beyond the hard_render_options() values; the object shapes
// and colours stay those of `base`.
RenderOptions varied_render_options(const RenderOptions& base, std::uint64_t seed);

struct SweepOptions {
  int seeds = 20;            // renders per scene: seeds first_seed .. first_seed + seeds - 1
  std::uint64_t first_seed = 1;
  bool vary_conditions = true;  // varied_render_options() per seed, else EvalOptions::render
};

struct SceneSweep {
  std::string name;
  int renders = 0;
  SceneEval worst;             // the render with the largest error (a miss or a false detection first)
  std::uint64_t worst_seed = 0;
  double max_error_m = 0;      // over all renders; +inf if any object was missed
  double mean_error_m = 0;     // over all matched objects of all renders
  double within_25cm = 1;      // the smallest share over the renders
  int missed = 0;              // summed over the renders
  int false_detections = 0;
  int failed = 0;              // renders whose command or detection failed
  double latency_p50_ms = 0, latency_max_ms = 0;
};

SceneSweep sweep_scene(const Scene& scene, const EvalOptions& options, const SweepOptions& sweep);

// {"scenes": [{name, objects: [{kind, gt: [x,y]|null, detected: [x,y]|null, error_m|null}],
//   max_error_m, within_25cm, latency_ms}]}
nlohmann::json eval_to_json(const std::vector<SceneEval>& scenes);
// The paper's table layout: object, ground truth, detected, error [cm], then a summary line per scene.
std::string eval_table(const std::vector<SceneEval>& scenes);
// Sweeps: {"scenes": [{name, objects (of the worst render), max_error_m, within_25cm, latency_ms (p50),
//   renders, worst_seed, mean_error_m, missed, false_detections, latency_max_ms}]}
nlohmann::json sweep_to_json(const std::vector<SceneSweep>& scenes);
std::string sweep_table(const std::vector<SceneSweep>& scenes);

}  // namespace vlrr::perception
