#include "participants/lib/perception/detect.hpp"

#include "participants/lib/perception/colors.hpp"
#include "participants/lib/perception/eval.hpp"
#include "participants/lib/perception/render.hpp"
#include "participants/lib/perception/test_util.hpp"

#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace vlrr::perception {
namespace {

using testing::paper_scene;

const char* kPaperCommand =
    "Fly around each of the center of the X on yellow objects. Avoid three legs of red tripod stands.";

// Every object found within `tol`, nothing else.
void expect_accurate(const Scene& s, const RenderOptions& ro, std::uint64_t seed, double tol) {
  EvalOptions o;
  o.render = ro;
  o.seed = seed;
  const SceneEval e = evaluate_scene(s, o);
  EXPECT_TRUE(e.error.empty()) << e.error;
  EXPECT_EQ(e.missed, 0) << s.name << " seed " << seed << "\n" << eval_table({e});
  EXPECT_EQ(e.false_detections, 0) << s.name << " seed " << seed << "\n" << eval_table({e});
  EXPECT_LE(e.max_error_m, tol) << s.name << " seed " << seed << "\n" << eval_table({e});
  EXPECT_DOUBLE_EQ(e.within_25cm, 1.0);
}

TEST(Detect, GivenPaperScene1RenderedWithDefaultsThenEveryObjectWithin5cm) {
  // Seed 1: obstacle 2's third foot hides under its mast, the two others lie nearly
  // symmetric about the hub's line of sight, and its mast top is outside the photo: the
  // point is open along that line (see the ridge test below), under 1 cm off.
  expect_accurate(paper_scene(1), RenderOptions{}, 1, 0.05);
}

// The error of obstacle `which` (0-based, scene order) of one render; -1: the largest.
double obstacle_error(const Scene& s, std::uint64_t seed, const DetectorParams& dp, int which = -1) {
  EvalOptions o;
  o.seed = seed;
  o.detector = dp;
  const SceneEval e = evaluate_scene(s, o);
  EXPECT_EQ(e.missed + e.false_detections, 0) << eval_table({e});
  double worst = 0;
  int k = 0;
  for (const auto& ob : e.objects)
    if (ob.kind == "obstacle" && ob.gt && (which < 0 || k++ == which))
      worst = std::max(worst, ob.error_m ? *ob.error_m : 1e9);
  return worst;
}

TEST(Detect, GivenHiddenFootAndMastTopInViewThenPointFromTheTopWithin2cm) {
  // Scene 2, seeds 20 and 112, obstacle 1: one foot hidden under the mast, two feet leave
  // the point open along the hub's line of sight (4-5 cm off without the mast top); the
  // mast's top cap at the mast height fixes it. The control turns the stands'
  // specification off as well: the ridge middle alone gets these within 2 cm too.
  DetectorParams no_top;
  no_top.mast_height_m = 0.0;
  no_top.stand_foot_radius_min_m = 10.0;
  for (std::uint64_t seed : {20, 112}) {
    EXPECT_LE(obstacle_error(paper_scene(2), seed, DetectorParams{}, 0), 0.02) << "seed " << seed;
    EXPECT_GT(obstacle_error(paper_scene(2), seed, no_top, 0), 0.04) << "seed " << seed << ": the case is no longer a hidden foot";
  }
}

TEST(Detect, GivenTwoFeetAndNoMastTopThenMiddleOfWhatTheStandSpecificationAllows) {
  // Scene 1, seed 1, obstacle 2: central angles 103-141 degrees with hubs at 0.50-0.80 m
  // all put the hub on its pixel (11 cm of centres along the line of sight). The stands'
  // foot radius (at most 0.40 m) and angles (at most 140 degrees) leave 125-140 degrees;
  // the hub where the legs' lines meet and the third foot hidden under the mast narrow it
  // further (3.2 cm off with the stretch's middle alone, 0.8 cm now); without the
  // specification the hub-height prior alone picks an end of the ridge, 8 cm off.
  DetectorParams no_spec;
  no_spec.stand_foot_radius_min_m = 10.0;  // no point of the ridge meets it: the prior decides
  const double with = obstacle_error(paper_scene(1), 1, DetectorParams{}, 1);
  const double without = obstacle_error(paper_scene(1), 1, no_spec, 1);
  EXPECT_LE(with, 0.02);
  EXPECT_GT(without, 0.06) << "the case is no longer open along the line of sight";
  RecordProperty("error_cm", std::to_string(100 * with));
}

TEST(Detect, GivenThirdLegTowardTheNadirThenTwoFeetAndThatLegGiveThePoint) {
  // Scene 1, seed 83, obstacle 2, and scene 4, seed 7, obstacle 4: the third foot lies
  // between the hub and the nadir in the photo, so its short leg shows inside the other
  // two legs' hull and leaves no hull tip; a hull corner of the hub passed for the third
  // foot (7.9 and 5.8 cm off). The hub where the two legs' lines meet, and the third leg
  // that explains the red they leave, give the point.
  const Scene s4 = load_scene(testing::source_dir() + "/scenes/scene4_clutter.yaml");
  EXPECT_LE(obstacle_error(paper_scene(1), 83, DetectorParams{}, 1), 0.02);
  EXPECT_LE(obstacle_error(s4, 7, DetectorParams{}, 3), 0.02);
}

TEST(Detect, GivenClutterSceneStandAtThePhotosEdgeThenWithin5cm) {
  // Scene 4's stand at (-2.05, 0.65) sits at the photo's edge with its mast top outside;
  // these seeds put it 5.0-6.3 cm off before the legs' lines and the third leg's fit.
  const Scene s = load_scene(testing::source_dir() + "/scenes/scene4_clutter.yaml");
  for (std::uint64_t seed : {24, 35, 53, 61}) expect_accurate(s, RenderOptions{}, seed, 0.05);
}

TEST(Detect, GivenMastTopBesideABoxThenFoundAndPointWithin2cm) {
  // Scene 3, seed 11, obstacle 2: two feet; the mast's cap is in view, beside a target
  // box. The approximate (3x3) distance transform read the cap's radius 12 % short, so the
  // roundness test took it for a merged dark region and the point fell back on the feet
  // (5.3 cm off). With the exact transform the cap is found.
  const Scene s = load_scene(testing::source_dir() + "/scenes/scene3_rotated_camera.yaml");
  EXPECT_LE(obstacle_error(s, 11, DetectorParams{}, 1), 0.02);
}

TEST(Detect, GivenMastCapOverABoxSideThenXFitNotPulled) {
  // Scene 4, seed 19, target 2: a mast's black cap lies over the box's side face, inside
  // the box's hull; taken as marking it pulled a stroke's fit (7.0 cm off). Dark regions
  // thicker than any stroke are occluders now.
  const Scene s = load_scene(testing::source_dir() + "/scenes/scene4_clutter.yaml");
  EvalOptions o;
  o.seed = 19;
  const SceneEval e = evaluate_scene(s, o);
  EXPECT_EQ(e.missed + e.false_detections, 0) << eval_table({e});
  ASSERT_GE(e.objects.size(), 2u);
  ASSERT_EQ(e.objects[1].kind, "target");
  ASSERT_TRUE(e.objects[1].error_m.has_value()) << eval_table({e});
  EXPECT_LE(*e.objects[1].error_m, 0.02) << eval_table({e});
}

TEST(Detect, GivenDarkBoxSideTouchingTheMastTopThenTopNotPulled) {
  // Scene 5, seed 10: a shaded green box side touches the mast's cap; a good three-foot fit
  // must not be pulled toward the merged dark region.
  EXPECT_LE(obstacle_error(load_scene(testing::source_dir() + "/scenes/scene5_single.yaml"), 10, DetectorParams{}), 0.015);
}

TEST(Detect, GivenPaperScene2RenderedWithDefaultsThenEveryObjectWithin5cm) {
  expect_accurate(paper_scene(2), RenderOptions{}, 1, 0.05);
}

TEST(Detect, GivenOtherSeedsWhenPaperScenesRenderedThenEveryObjectWithin5cm) {
  for (std::uint64_t seed : {2, 3, 4, 5}) {
    expect_accurate(paper_scene(1), RenderOptions{}, seed, 0.05);
    expect_accurate(paper_scene(2), RenderOptions{}, seed, 0.05);
  }
}

TEST(Detect, GivenHardLightNoiseAndDistractorsThenStillEveryObject) {
  for (std::uint64_t seed : {2, 7, 11}) expect_accurate(paper_scene(2), hard_render_options(), seed, 0.05);
}

TEST(Detect, GivenDimLightWhenABoxSideFallsBelowTheColoursBrightnessThenStillFound) {
  // Scene 1, varied conditions of seed 24: dark grey floor, dim light; the box's shaded
  // side reads as yellow's hue and saturation but below its brightness floor, and the
  // box's solidity fell to 0.70 (target 3 missed). The box's colour in shade counts.
  expect_accurate(paper_scene(1), varied_render_options(RenderOptions{}, 24), 24, 0.05);
}

TEST(Detect, GivenOverexposedOrangeBoxWithAnXThenNotTakenForYellow) {
  // Scene 4, varied conditions of seed 32: an orange distractor box with an X under a
  // lamp; its clipped red channel moves its pixels' hue into yellow's range (a false
  // target). Its median hue (21) is below a yellow box's (25-30).
  const Scene s = load_scene(testing::source_dir() + "/scenes/scene4_clutter.yaml");
  expect_accurate(s, varied_render_options(RenderOptions{}, 32), 32, 0.05);
  ASSERT_TRUE(median_hue_range("yellow").has_value());
  EXPECT_EQ(median_hue_range("yellow")->first, 23);
  EXPECT_FALSE(median_hue_range("red").has_value());  // wraps around 0: no median test
  EXPECT_THROW(median_hue_range("mauve"), std::invalid_argument);
}

TEST(Detect, GivenRedMastAndGreyFloorThenStillEveryObject) {
  RenderOptions o;
  o.mast_color = "red";
  o.floor_beige = 0.0;
  expect_accurate(paper_scene(1), o, 4, 0.05);
}

TEST(Detect, GivenRotatedTiltedCameraSceneThenEveryObject) {
  expect_accurate(load_scene(testing::source_dir() + "/scenes/scene3_rotated_camera.yaml"), RenderOptions{}, 1, 0.05);
}

TEST(Detect, GivenClutterSceneWithManyDistractorsThenEveryObject) {
  expect_accurate(load_scene(testing::source_dir() + "/scenes/scene4_clutter.yaml"), hard_render_options(), 3, 0.05);
}

TEST(Detect, GivenBoxesOfDifferentHeightsThenEachHeightMeasuredAndPointWithin5cm) {
  // Scene 4's boxes are 0.10-0.30 m tall, 2.6 m off the nadir: assuming their mean height
  // put the 0.10 m box 6.6 cm off; the height measured from its sides puts it within 5 cm.
  const Scene s = load_scene(testing::source_dir() + "/scenes/scene4_clutter.yaml");
  for (std::uint64_t seed : {1, 2, 3}) expect_accurate(s, RenderOptions{}, seed, 0.05);
  const PinholeCamera cam(camera_from_scene(s.camera));
  RenderTruth truth;
  const cv::Mat img = render_scene(s, cam, RenderOptions{}, 1, &truth);
  const auto dets = detect(img, cam, interpret_command(s.command));
  int far_boxes = 0;
  for (const auto& t : truth.targets) {
    if (t.p_W.norm() < 2.0) continue;  // near the nadir the sides hardly show: the assumed height stays
    ++far_boxes;
    const Detection* best = nullptr;
    for (const auto& d : dets)
      if (d.role == "target" && (!best || (d.p_W - t.p_W).norm() < (best->p_W - t.p_W).norm())) best = &d;
    ASSERT_NE(best, nullptr);
    EXPECT_NEAR(best->z_m, t.height_m, 0.04) << "box at " << t.p_W.transpose();
  }
  EXPECT_EQ(far_boxes, 3);  // the boxes 0.15, 0.25 and 0.10 m tall, 2.6 m out
}

TEST(Detect, GivenRandomScenesThenEveryObjectWithin25cm) {
  RandomSceneOptions ro;
  ro.targets = 4;
  ro.obstacles = 3;
  for (std::uint64_t seed : {100, 101, 102}) expect_accurate(random_scene(ro, seed), RenderOptions{}, seed, 0.05);
}

TEST(Detect, GivenLensDistortionWhenRenderedAndDetectedWithSameModelThenAccurate) {
  const Scene s = paper_scene(1);
  CameraParams cp = camera_from_scene(s.camera);
  cp.distortion = {-0.08, 0.01, 0.0, 0.0, 0.0};
  const PinholeCamera cam(cp);
  const cv::Mat img = render_scene(s, cam, RenderOptions{}, 2);
  const auto dets = detect(img, cam, interpret_command(kPaperCommand));
  const SceneEval e = match_detections(s, dets);
  EXPECT_EQ(e.missed, 0) << eval_table({e});
  EXPECT_EQ(e.false_detections, 0) << eval_table({e});
  EXPECT_LE(e.max_error_m, 0.05) << eval_table({e});
}

TEST(Detect, GivenDetectionsThenPixelsWorldLabelsAndConfidence) {
  const Scene s = paper_scene(1);
  const PinholeCamera cam(camera_from_scene(s.camera));
  const cv::Mat img = render_scene(s, RenderOptions{}, 1);
  const auto dets = detect(img, cam, interpret_command(kPaperCommand));
  ASSERT_EQ(dets.size(), 5u);
  for (const auto& d : dets) {
    EXPECT_GT(d.confidence, 0.5);
    EXPECT_LE(d.confidence, 1.0);
    const auto back = cam.pixel_to_world(d.uv_px, d.z_m);
    ASSERT_TRUE(back);
    EXPECT_NEAR((back->head<2>() - d.p_W).norm(), 0.0, 1e-6);  // the pixel is the point seen
    if (d.role == "target") {
      EXPECT_EQ(d.label, "yellow object with X");
      EXPECT_EQ(d.point, kPointXCenter);
      EXPECT_NEAR(d.z_m, 0.20, 0.04);  // measured from the box's sides (all 0.20 m here)
    } else {
      EXPECT_EQ(d.label, "red tripod");
      EXPECT_EQ(d.point, kPointFeetCenter);
      EXPECT_DOUBLE_EQ(d.z_m, 0.0);
    }
  }
}

TEST(Detect, GivenEmptyFloorOrOnlyDistractorsThenNothingDetected) {
  Scene s = paper_scene(1);
  s.targets.clear();
  s.obstacles.clear();
  RenderOptions o = hard_render_options();
  o.distractor_boxes = 12;
  const PinholeCamera cam(camera_from_scene(s.camera));
  for (std::uint64_t seed : {1, 2}) {
    const auto dets = detect(render_scene(s, cam, o, seed), cam, interpret_command(kPaperCommand));
    EXPECT_TRUE(dets.empty()) << dets.size();
  }
}

TEST(Detect, GivenPlainColourQueryThenBlobCentres) {
  Scene s = paper_scene(1);
  RenderOptions o = clean_render_options();
  const PinholeCamera cam(camera_from_scene(s.camera));
  const auto dets = detect(render_scene(s, cam, o, 1), cam, interpret_command("Visit the yellow boxes."));
  EXPECT_EQ(dets.size(), 3u);  // the boxes, found by colour alone
}

TEST(Detect, GivenBadImagesThenImageErrorNotCrash) {
  const PinholeCamera cam(CameraParams{});
  const TaskSpec t = interpret_command(kPaperCommand);
  EXPECT_THROW(detect(cv::Mat(), cam, t), ImageError);
  EXPECT_THROW(detect(cv::Mat(960, 1280, CV_8UC1, cv::Scalar(0)), cam, t), ImageError);
  EXPECT_THROW(detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), cam, t), ImageError);
  EXPECT_TRUE(detect(cv::Mat(960, 1280, CV_8UC3, cv::Scalar(0, 0, 0)), cam, t).empty());
  EXPECT_TRUE(detect(cv::Mat(960, 1280, CV_8UC3, cv::Scalar(30, 205, 235)), cam, t).empty());  // all yellow
  const std::string empty = ::testing::TempDir() + "vlrr_empty.png", junk = ::testing::TempDir() + "vlrr_junk.png";
  { std::ofstream(empty, std::ios::binary); }
  { std::ofstream(junk, std::ios::binary) << "\x89PNG\r\n\x1a\n this is not really a png"; }
  EXPECT_THROW(load_image(empty), ImageError);
  EXPECT_THROW(load_image(junk), ImageError);
  EXPECT_THROW(load_image("/nonexistent/photo.png"), ImageError);
  std::remove(empty.c_str());
  std::remove(junk.c_str());
}

TEST(Detect, GivenWrittenPhotoWhenLoadedThenSameDetections) {
  const Scene s = paper_scene(2);
  const cv::Mat img = render_scene(s, RenderOptions{}, 9);
  const std::string f = ::testing::TempDir() + "vlrr_scene2.png";
  ASSERT_TRUE(cv::imwrite(f, img));
  const PinholeCamera cam(camera_from_scene(s.camera));
  const auto a = detect(img, cam, interpret_command(kPaperCommand));
  const auto b = detect(load_image(f), cam, interpret_command(kPaperCommand));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].p_W, b[i].p_W);
  std::remove(f.c_str());
}

TEST(Detect, GivenDetectionsWhenAnnotatedThenCopyDrawnOriginalUntouched) {
  const Scene s = paper_scene(1);
  const cv::Mat img = render_scene(s, RenderOptions{}, 1);
  const cv::Mat before = img.clone();
  const auto dets = detect(img, PinholeCamera(camera_from_scene(s.camera)), interpret_command(kPaperCommand));
  const cv::Mat an = annotate(img, dets);
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(an, img, cv::NORM_L1), 1000.0);
  EXPECT_THROW(annotate(cv::Mat(), dets), ImageError);
}

TEST(Detect, GivenParamsFromYamlWhenOutOfRangeThenConfigError) {
  EXPECT_THROW(load_config<DetectorParams>(load_yaml_string("min_solidity: 2", "d.yaml"), "d.yaml"), ConfigError);
  EXPECT_THROW(load_config<DetectorParams>(load_yaml_string("target_hieght_m: 0.2", "d.yaml"), "d.yaml"), ConfigError);
}

}  // namespace
}  // namespace vlrr::perception
