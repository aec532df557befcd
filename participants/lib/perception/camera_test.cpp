#include "participants/lib/perception/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vlrr::perception {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(Camera, GivenPaperCameraWhenFovFromDiagonalThenAspectSplitsIt) {
  const FieldOfView f = fov_from_diagonal(84.0, 1280, 960);
  // tan(h/2) = tan(42 deg) * 0.8, tan(v/2) = tan(42 deg) * 0.6
  EXPECT_NEAR(std::tan(f.horizontal_deg * M_PI / 360.0), std::tan(42.0 * M_PI / 180.0) * 0.8, 1e-12);
  EXPECT_NEAR(std::tan(f.vertical_deg * M_PI / 360.0), std::tan(42.0 * M_PI / 180.0) * 0.6, 1e-12);
  EXPECT_NEAR(f.horizontal_deg, 71.53, 0.01);
  EXPECT_NEAR(f.vertical_deg, 56.76, 0.01);
  const Footprint fp = footprint(4.0, f);
  EXPECT_NEAR(fp.width_m, 5.763, 0.001);
  EXPECT_NEAR(fp.height_m, 4.322, 0.001);
}

TEST(Camera, GivenPaperFormulaWhenCornersAndCentreThenFootprintEdges) {
  const Vector2d c = paper_pixel_to_world(Vector2d(639.5, 479.5), 1280, 960, 4.0, 84.0);
  EXPECT_NEAR(c.norm(), 0.0, 1e-12);
  const Vector2d tl = paper_pixel_to_world(Vector2d(-0.5, -0.5), 1280, 960, 4.0, 84.0);
  EXPECT_NEAR(tl.x(), -5.763 / 2, 1e-3);  // left edge is -x
  EXPECT_NEAR(tl.y(), 4.322 / 2, 1e-3);   // top edge is +y
  const Vector2d off = paper_pixel_to_world(Vector2d(639.5, 479.5), 1280, 960, 4.0, 84.0, Vector2d(1.0, -2.0));
  EXPECT_NEAR((off - Vector2d(1.0, -2.0)).norm(), 0.0, 1e-12);
}

TEST(Camera, GivenNadirPinholeWhenFloorPixelThenAgreesWithPaperFormula) {
  const PinholeCamera cam(CameraParams{});
  for (double u : {0.0, 100.0, 639.5, 1000.0, 1279.0})
    for (double v : {0.0, 333.0, 479.5, 959.0}) {
      const auto p = cam.pixel_to_world(Vector2d(u, v), 0.0);
      ASSERT_TRUE(p);
      const Vector2d q = paper_pixel_to_world(Vector2d(u, v), 1280, 960, 4.0, 84.0);
      EXPECT_NEAR((p->head<2>() - q).norm(), 0.0, 1e-9) << u << "," << v;
    }
}

TEST(Camera, GivenYawTiltDistortionWhenProjectedAndBackThenRoundTrip) {
  CameraParams p;
  p.yaw_deg = 37.0;
  p.tilt_deg = 12.0;
  p.position = {0.3, -0.4};
  p.height_m = 4.2;
  p.distortion = {-0.12, 0.03, 0.001, -0.0007, 0.0};
  p.fx = 900.0;
  p.fy = 905.0;
  p.cx = 650.0;
  p.cy = 470.0;
  const PinholeCamera cam(p);
  for (double x = -1.5; x <= 1.5; x += 0.5)
    for (double y = -1.0; y <= 1.0; y += 0.5)
      for (double z : {0.0, 0.2, 1.8}) {
        const auto uv = cam.project(Vector3d(x, y, z));
        ASSERT_TRUE(uv);
        const auto back = cam.pixel_to_world(*uv, z);
        ASSERT_TRUE(back);
        EXPECT_NEAR((back->head<2>() - Vector2d(x, y)).norm(), 0.0, 1e-6) << x << "," << y << "," << z;
      }
}

TEST(Camera, GivenYawNinetyWhenPointOnWorldYThenAppearsRightOfCentre) {
  CameraParams p;
  p.yaw_deg = 90.0;  // image right points along world +y
  const PinholeCamera cam(p);
  const auto uv = cam.project(Vector3d(0.0, 1.0, 0.0));
  ASSERT_TRUE(uv);
  EXPECT_GT(uv->x(), cam.cx() + 100);
  EXPECT_NEAR(uv->y(), cam.cy(), 1e-9);
  const auto up = cam.project(Vector3d(-1.0, 0.0, 0.0));  // image up = world -x
  EXPECT_LT(up->y(), cam.cy() - 100);
}

TEST(Camera, GivenTiltWhenNadirPointThenBelowImageCentre) {
  CameraParams p;
  p.tilt_deg = 10.0;  // axis leans toward the image top: the nadir moves down in the image
  const PinholeCamera cam(p);
  const auto uv = cam.project(Vector3d(0.0, 0.0, 0.0));
  ASSERT_TRUE(uv);
  EXPECT_NEAR(uv->y(), cam.cy() + cam.fy() * std::tan(10.0 * M_PI / 180.0), 1e-6);
  const auto centre = cam.pixel_to_world(Vector2d(cam.cx(), cam.cy()), 0.0);
  EXPECT_NEAR(centre->y(), 4.0 * std::tan(10.0 * M_PI / 180.0), 1e-9);  // the axis meets the floor at +y
}

TEST(Camera, GivenElevatedPointWhenProjectedThenDisplacedAwayFromNadir) {
  const PinholeCamera cam(CameraParams{});
  const auto floor = cam.project(Vector3d(2.0, 0.0, 0.0));
  const auto top = cam.project(Vector3d(2.0, 0.0, 0.2));
  // SCENES.md: 0.20 m high, 2 m off-centre, seen from 4 m: about 10 cm outward.
  const auto seen = cam.pixel_to_world(*top, 0.0);
  EXPECT_NEAR(seen->x() - 2.0, 2.0 * 0.2 / 3.8, 1e-9);
  EXPECT_GT(top->x(), floor->x());
}

TEST(Camera, GivenRayParallelToFloorWhenBackProjectedThenNothing) {
  const PinholeCamera cam(CameraParams{});
  EXPECT_FALSE(cam.pixel_to_world(Vector2d(600, 400), 5.0));  // above the camera
  EXPECT_FALSE(cam.project(Vector3d(0, 0, 4.5)));             // behind it
  EXPECT_NEAR(cam.metres_per_pixel(Vector2d(639.5, 479.5), 0.0), 4.0 / cam.fx(), 1e-6);
}

TEST(Camera, GivenBadDistortionCountThenConfigError) {
  CameraParams p;
  p.distortion = {0.1, 0.2};
  EXPECT_THROW(PinholeCamera{p}, ConfigError);
}

}  // namespace
}  // namespace vlrr::perception
