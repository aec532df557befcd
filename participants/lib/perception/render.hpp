// Synthetic top-down photo of a scene (SCENES.md), by perspective projection of 3-D objects.
//
// Inputs:  a Scene (ground truth points, camera), RenderOptions, a seed.
// Outputs: a BGR CV_8UC3 photo of the scene camera's size (1280x960 for the paper) and,
//          optionally, the randomized object geometry drawn (RenderTruth).
// Invariants: the same (scene, options, seed) gives the same image bit for bit. Objects
//          are drawn in painter's order by height (higher parts cover lower ones), so
//          elevated parts appear displaced away from the nadir as in a real photo.
// Objects: targets are yellow boxes (side 0.25-0.40 m, height = target height_m, any yaw)
//          with a black X corner to corner on the top face (stroke 2-4 cm); obstacles are
//          red tripods (three feet 0.25-0.40 m from the obstacle point, 100-140 deg apart,
//          legs up to a hub 0.5-0.8 m above the point, a mast from the hub to height_m).
#pragma once

#include "participants/lib/base/config.hpp"
#include "participants/lib/scene/scene.hpp"
#include "participants/lib/perception/camera.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vlrr::perception {

struct RenderOptions {
  // floor
  double floor_beige = 0.5;        // 0: grey, 1: beige
  double floor_brightness = 0.68;  // albedo, fraction of full scale
  double floor_texture = 0.07;     // relative amplitude of the floor's mottling
  bool floor_seams = true;         // dark seams of floor mats every metre
  // lighting
  double exposure = 1.0;         // overall gain
  double light_gradient = 0.25;  // relative brightness change across the photo
  double light_vignette = 0.20;  // relative darkening at the corners
  int light_spots = 1;           // bright spots (lamps)
  // sensor
  double noise_sigma = 3.0;    // [grey levels] Gaussian noise per channel
  double blur_sigma_px = 0.7;  // [px] Gaussian blur (0: none)
  // distractors (neither targets nor obstacles)
  int distractor_boxes = 3;
  int tape_marks = 4;
  int cables = 2;
  std::vector<std::string> distractor_colors{"blue", "green", "white", "orange", "purple", "grey"};
  // object shapes (ranges of SCENES.md)
  double box_side_min_m = 0.25, box_side_max_m = 0.40;
  double stroke_min_m = 0.02, stroke_max_m = 0.04;
  double foot_radius_min_m = 0.25, foot_radius_max_m = 0.40;
  double foot_gap_min_deg = 100.0, foot_gap_max_deg = 140.0;
  double hub_height_min_m = 0.5, hub_height_max_m = 0.8;
  double leg_width_m = 0.025;
  double mast_width_m = 0.03;
  std::string target_color = "yellow";
  std::string marking_color = "black";
  std::string tripod_color = "red";
  std::string mast_color = "grey";  // the telescopic mast (aluminium); "red" for an all-red stand

  template <class V>
  void visit(V& v) {
    v("floor_beige", floor_beige, in_range(0.0, 1.0));
    v("floor_brightness", floor_brightness, in_range(0.05, 1.0));
    v("floor_texture", floor_texture, in_range(0.0, 0.5));
    v("floor_seams", floor_seams);
    v("exposure", exposure, in_range(0.1, 3.0));
    v("light_gradient", light_gradient, in_range(0.0, 1.0));
    v("light_vignette", light_vignette, in_range(0.0, 0.9));
    v("light_spots", light_spots, in_range(0, 10));
    v("noise_sigma", noise_sigma, in_range(0.0, 50.0));
    v("blur_sigma_px", blur_sigma_px, in_range(0.0, 10.0));
    v("distractor_boxes", distractor_boxes, in_range(0, 50));
    v("tape_marks", tape_marks, in_range(0, 50));
    v("cables", cables, in_range(0, 20));
    v("distractor_colors", distractor_colors);
    v("box_side_min_m", box_side_min_m, greater_than(0.0));
    v("box_side_max_m", box_side_max_m, greater_than(0.0));
    v("stroke_min_m", stroke_min_m, greater_than(0.0));
    v("stroke_max_m", stroke_max_m, greater_than(0.0));
    v("foot_radius_min_m", foot_radius_min_m, greater_than(0.0));
    v("foot_radius_max_m", foot_radius_max_m, greater_than(0.0));
    v("foot_gap_min_deg", foot_gap_min_deg, in_range(60.0, 120.0));
    v("foot_gap_max_deg", foot_gap_max_deg, in_range(120.0, 180.0));
    v("hub_height_min_m", hub_height_min_m, greater_than(0.0));
    v("hub_height_max_m", hub_height_max_m, greater_than(0.0));
    v("leg_width_m", leg_width_m, greater_than(0.0));
    v("mast_width_m", mast_width_m, greater_than(0.0));
    v("target_color", target_color);
    v("marking_color", marking_color);
    v("tripod_color", tripod_color);
    v("mast_color", mast_color);
  }
  void validate(const ConfigPath& at) const;
};

// Renders nothing but the objects: no distractors, even light, no noise, no blur.
RenderOptions clean_render_options();
// Harder conditions: strong uneven light, more noise and blur, many distractors.
RenderOptions hard_render_options();

struct RenderedTarget {
  Eigen::Vector2d p_W;  // [m] box centre (the target point)
  double side_m = 0, height_m = 0, yaw_rad = 0, stroke_m = 0;
};
struct RenderedTripod {
  Eigen::Vector2d p_W;  // [m] obstacle point (centre of the feet)
  std::array<Eigen::Vector2d, 3> feet_W;
  double foot_radius_m = 0, hub_height_m = 0, mast_top_m = 0;
};
struct RenderTruth {
  std::vector<RenderedTarget> targets;
  std::vector<RenderedTripod> tripods;
  std::vector<Eigen::Vector2d> distractors_W;  // [m] centres of distractor boxes and tapes
};

// The scene's photo seen by the scene's camera.
cv::Mat render_scene(const Scene& scene, const RenderOptions& options, std::uint64_t seed,
                     RenderTruth* truth = nullptr);
// The same seen by any camera (e.g. with intrinsics or lens distortion).
cv::Mat render_scene(const Scene& scene, const PinholeCamera& camera, const RenderOptions& options,
                     std::uint64_t seed, RenderTruth* truth = nullptr);

}  // namespace vlrr::perception
