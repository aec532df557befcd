#include "participants/lib/perception/render.hpp"

#include "participants/lib/perception/colors.hpp"
#include "participants/lib/perception/test_util.hpp"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

namespace vlrr::perception {
namespace {

using testing::paper_scene;

TEST(Render, GivenPaperSceneWhenRenderedThenBgr1280x960) {
  const cv::Mat img = render_scene(paper_scene(1), RenderOptions{}, 1);
  EXPECT_EQ(img.cols, 1280);
  EXPECT_EQ(img.rows, 960);
  EXPECT_EQ(img.type(), CV_8UC3);
}

TEST(Render, GivenSameSeedThenIdenticalAndOtherSeedThenDifferent) {
  const Scene s = paper_scene(2);
  const cv::Mat a = render_scene(s, RenderOptions{}, 5), b = render_scene(s, RenderOptions{}, 5);
  const cv::Mat c = render_scene(s, RenderOptions{}, 6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
}

TEST(Render, GivenCleanRenderWhenTargetTopProjectedThenYellowThereAndParallaxOutward) {
  const Scene s = paper_scene(1);
  RenderTruth truth;
  const cv::Mat img = render_scene(s, clean_render_options(), 3, &truth);
  const PinholeCamera cam(camera_from_scene(s.camera));
  cv::Mat hsv, yellow, red;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  color_mask(hsv, "yellow", yellow);
  color_mask(hsv, "red", red);
  ASSERT_EQ(truth.targets.size(), 3u);
  for (const auto& t : truth.targets) {
    EXPECT_GE(t.side_m, 0.25);
    EXPECT_LE(t.side_m, 0.40);
    EXPECT_GE(t.stroke_m, 0.02);
    EXPECT_LE(t.stroke_m, 0.04);
    // A point of the top face between the X's arms (a quarter side off-centre along an edge normal).
    const Eigen::Vector2d off = 0.3 * t.side_m * Eigen::Vector2d(std::cos(t.yaw_rad), std::sin(t.yaw_rad));
    const auto uv = cam.project(Eigen::Vector3d(t.p_W.x() + off.x(), t.p_W.y() + off.y(), t.height_m));
    ASSERT_TRUE(uv);
    EXPECT_TRUE(yellow.at<uchar>(static_cast<int>(uv->y()), static_cast<int>(uv->x()))) << t.p_W.transpose();
  }
  ASSERT_EQ(truth.tripods.size(), 2u);
  for (const auto& tp : truth.tripods) {
    EXPECT_NEAR((tp.feet_W[0] - tp.p_W).norm(), tp.foot_radius_m, 1e-9);
    EXPECT_GE(tp.hub_height_m, 0.5);
    EXPECT_LE(tp.hub_height_m, 0.8);
    for (const auto& f : tp.feet_W) {
      // Just inside each foot end, on the leg: red.
      const Eigen::Vector3d foot(f.x(), f.y(), 0.0), hub(tp.p_W.x(), tp.p_W.y(), tp.hub_height_m);
      const auto uv = cam.project(foot + 0.06 * (hub - foot));
      EXPECT_TRUE(red.at<uchar>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x()))));
    }
  }
}

TEST(Render, GivenOptionsFromYamlWhenUnknownKeyOrBadColourThenConfigError) {
  EXPECT_THROW(load_config<RenderOptions>(load_yaml_string("nosie_sigma: 3", "r.yaml"), "r.yaml"), ConfigError);
  EXPECT_THROW(load_config<RenderOptions>(load_yaml_string("distractor_colors: [teal]", "r.yaml"), "r.yaml"), ConfigError);
  const RenderOptions o = load_config<RenderOptions>(load_yaml_string("noise_sigma: 9\ncables: 0", "r.yaml"), "r.yaml");
  EXPECT_DOUBLE_EQ(o.noise_sigma, 9.0);
  EXPECT_EQ(o.cables, 0);
}

}  // namespace
}  // namespace vlrr::perception
