// Camera models: pixel <-> world for the operator's top-down photo.
//
// Frames: world W of ARCHITECTURE.md (x, y horizontal, z up, origin arena centre).
// Pixels (u, v): u right, v down, pixel centres at integer coordinates (OpenCV), so the
// image centre is ((W-1)/2, (H-1)/2). At yaw 0 and tilt 0 image right is world +x and
// image up is world +y (SCENES.md). Camera frame C: OpenCV (x right, y down, z forward).
//
// Two models:
//  - the paper's (Sec. III): horizontal/vertical FoV from the diagonal FoV and the aspect
//    ratio, footprint 2*h*tan(fov/2), normalized pixel scaled to the footprint. Valid for a
//    nadir, distortion-free camera and points on the floor.
//  - PinholeCamera: intrinsics (from the FoV or given), yaw, tilt, position and OpenCV lens
//    distortion (k1, k2, p1, p2[, k3]); projects world -> pixel and back-projects a pixel to
//    the point of given height z above the floor. For a nadir camera without distortion
//    it agrees with the paper's model on the floor exactly.
#pragma once

#include "participants/lib/base/config.hpp"
#include "participants/lib/scene/scene.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace vlrr::perception {

// ---- the paper's formulas ----
struct FieldOfView {
  double horizontal_deg = 0.0;
  double vertical_deg = 0.0;
};
// tan(h/2) = tan(d/2) * W / sqrt(W^2 + H^2), likewise for the vertical with H.
FieldOfView fov_from_diagonal(double diagonal_fov_deg, int width_px, int height_px);

struct Footprint {
  double width_m = 0.0;   // [m] along image right
  double height_m = 0.0;  // [m] along image up
};
// 2 * h * tan(fov / 2) for both axes.
Footprint footprint(double camera_height_m, const FieldOfView& fov);

// Normalized pixel ((u + 0.5) / W, (v + 0.5) / H) scaled to the footprint around the nadir
// point; a nadir camera (yaw 0) and a point on the floor. Returns world x, y [m].
Eigen::Vector2d paper_pixel_to_world(const Eigen::Vector2d& uv_px, int width_px, int height_px,
                                     double camera_height_m, double diagonal_fov_deg,
                                     const Eigen::Vector2d& nadir_W = Eigen::Vector2d::Zero());

// ---- the full pinhole model ----
struct CameraParams {
  int width_px = 1280;
  int height_px = 960;
  double height_m = 4.0;           // [m] camera centre above the floor
  double diagonal_fov_deg = 84.0;  // [deg] used when fx/fy are not given
  std::array<double, 2> position{0.0, 0.0};  // [m] world x, y of the nadir point
  double yaw_deg = 0.0;            // [deg] see SCENES.md
  double tilt_deg = 0.0;           // [deg] optical axis from straight down toward the image top
  std::optional<double> fx, fy;    // [px] focal lengths; default from the diagonal FoV
  std::optional<double> cx, cy;    // [px] principal point; default image centre
  std::vector<double> distortion;  // OpenCV (k1, k2, p1, p2[, k3]); empty: none
  template <class V>
  void visit(V& v) {
    v("width_px", width_px, in_range(16, 20000));
    v("height_px", height_px, in_range(16, 20000));
    v("height_m", height_m, greater_than(0.0));
    v("diagonal_fov_deg", diagonal_fov_deg, in_range(1.0, 179.0));
    v("position", position);
    v("yaw_deg", yaw_deg, in_range(-360.0, 360.0));
    v("tilt_deg", tilt_deg, in_range(0.0, 79.0));
    v("fx", fx, greater_than(0.0));
    v("fy", fy, greater_than(0.0));
    v("cx", cx);
    v("cy", cy);
    v("distortion", distortion);
  }
  void validate(const ConfigPath& at) const;
};

CameraParams camera_from_scene(const SceneCamera& cam);

class PinholeCamera {
 public:
  explicit PinholeCamera(const CameraParams& params);

  // World point -> pixel (distortion applied). nullopt when the point is behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_W) const;
  // Pixel -> the world point at height z_W [m] on the viewing ray (undistorted with
  // cv::undistortPoints). nullopt when the ray does not reach that height in front.
  std::optional<Eigen::Vector3d> pixel_to_world(const Eigen::Vector2d& uv_px, double z_W) const;
  // Viewing ray direction in world for a pixel (unit length).
  Eigen::Vector3d ray_W(const Eigen::Vector2d& uv_px) const;
  // Ground sampling distance [m/px] at a pixel for the plane at height z_W (NaN if none).
  double metres_per_pixel(const Eigen::Vector2d& uv_px, double z_W) const;
  bool in_image(const Eigen::Vector2d& uv_px, double margin_px = 0.0) const;

  const CameraParams& params() const { return params_; }
  int width() const { return params_.width_px; }
  int height() const { return params_.height_px; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const Eigen::Vector3d& centre_W() const { return c_W_; }
  const Eigen::Matrix3d& R_WC() const { return R_WC_; }  // columns: camera x, y, z in world
  bool has_distortion() const { return has_distortion_; }

 private:
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  Eigen::Vector2d undistort(const Eigen::Vector2d& uv_px) const;  // -> normalized

  CameraParams params_;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  std::array<double, 5> k_{};  // k1, k2, p1, p2, k3
  bool has_distortion_ = false;
  Eigen::Vector3d c_W_;
  Eigen::Matrix3d R_WC_;
};

}  // namespace vlrr::perception
