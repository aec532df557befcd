#include "participants/lib/perception/camera.hpp"

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>

namespace vlrr::perception {

namespace {
constexpr double kPi = 3.14159265358979323846;
double deg2rad(double d) { return d * kPi / 180.0; }
double rad2deg(double r) { return r * 180.0 / kPi; }
}  // namespace

FieldOfView fov_from_diagonal(double diagonal_fov_deg, int width_px, int height_px) {
  const double diag = std::hypot(static_cast<double>(width_px), static_cast<double>(height_px));
  const double t = std::tan(deg2rad(diagonal_fov_deg) / 2.0);
  FieldOfView f;
  f.horizontal_deg = rad2deg(2.0 * std::atan(t * width_px / diag));
  f.vertical_deg = rad2deg(2.0 * std::atan(t * height_px / diag));
  return f;
}

Footprint footprint(double camera_height_m, const FieldOfView& fov) {
  return {2.0 * camera_height_m * std::tan(deg2rad(fov.horizontal_deg) / 2.0),
          2.0 * camera_height_m * std::tan(deg2rad(fov.vertical_deg) / 2.0)};
}

Eigen::Vector2d paper_pixel_to_world(const Eigen::Vector2d& uv_px, int width_px, int height_px,
                                     double camera_height_m, double diagonal_fov_deg, const Eigen::Vector2d& nadir_W) {
  const Footprint fp = footprint(camera_height_m, fov_from_diagonal(diagonal_fov_deg, width_px, height_px));
  const double nu = (uv_px.x() + 0.5) / width_px;   // 0 at the left edge, 1 at the right
  const double nv = (uv_px.y() + 0.5) / height_px;  // 0 at the top edge, 1 at the bottom
  return nadir_W + Eigen::Vector2d((nu - 0.5) * fp.width_m, (0.5 - nv) * fp.height_m);
}

void CameraParams::validate(const ConfigPath& at) const {
  if (!distortion.empty() && distortion.size() != 4 && distortion.size() != 5)
    at.child("distortion").fail("expected 4 or 5 coefficients (k1, k2, p1, p2[, k3]), got " +
                                std::to_string(distortion.size()));
}

CameraParams camera_from_scene(const SceneCamera& cam) {
  CameraParams p;
  p.width_px = cam.width_px;
  p.height_px = cam.height_px;
  p.height_m = cam.height_m;
  p.diagonal_fov_deg = cam.diagonal_fov_deg;
  p.position = cam.position;
  p.yaw_deg = cam.yaw_deg;
  p.tilt_deg = cam.tilt_deg;
  return p;
}

PinholeCamera::PinholeCamera(const CameraParams& p) : params_(p) {
  p.validate(ConfigPath("camera"));
  const double diag = std::hypot(static_cast<double>(p.width_px), static_cast<double>(p.height_px));
  const double f = 0.5 * diag / std::tan(deg2rad(p.diagonal_fov_deg) / 2.0);
  fx_ = p.fx.value_or(f);
  fy_ = p.fy.value_or(fx_);
  cx_ = p.cx.value_or((p.width_px - 1) / 2.0);
  cy_ = p.cy.value_or((p.height_px - 1) / 2.0);
  for (std::size_t i = 0; i < p.distortion.size() && i < 5; ++i) {
    k_[i] = p.distortion[i];
    if (k_[i] != 0.0) has_distortion_ = true;
  }
  c_W_ = Eigen::Vector3d(p.position[0], p.position[1], p.height_m);
  // Nadir, yaw 0: camera x = world +x, camera y (image down) = world -y, optical axis = -z.
  const double psi = deg2rad(p.yaw_deg), th = deg2rad(p.tilt_deg);
  const Eigen::Vector3d x0(std::cos(psi), std::sin(psi), 0.0);
  const Eigen::Vector3d y0(std::sin(psi), -std::cos(psi), 0.0);
  const Eigen::Vector3d z0(0.0, 0.0, -1.0);
  // Tilt: rotate (y, z) about x so the optical axis leans toward the image top (-y).
  const Eigen::Vector3d y1 = std::cos(th) * y0 + std::sin(th) * z0;
  const Eigen::Vector3d z1 = std::cos(th) * z0 - std::sin(th) * y0;
  R_WC_.col(0) = x0;
  R_WC_.col(1) = y1;
  R_WC_.col(2) = z1;
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xn) const {
  if (!has_distortion_) return xn;
  const double x = xn.x(), y = xn.y(), r2 = x * x + y * y;
  const double radial = 1.0 + k_[0] * r2 + k_[1] * r2 * r2 + k_[4] * r2 * r2 * r2;
  return {x * radial + 2.0 * k_[2] * x * y + k_[3] * (r2 + 2.0 * x * x),
          y * radial + k_[2] * (r2 + 2.0 * y * y) + 2.0 * k_[3] * x * y};
}

Eigen::Vector2d PinholeCamera::undistort(const Eigen::Vector2d& uv) const {
  if (!has_distortion_) return {(uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_};
  const cv::Matx33d K(fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1);
  const std::vector<double> dist(k_.begin(), k_.end());
  std::vector<cv::Point2d> in{cv::Point2d(uv.x(), uv.y())}, out;
  cv::undistortPoints(in, out, K, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-10));
  return {out[0].x, out[0].y};
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = R_WC_.transpose() * (p_W - c_W_);
  if (p_C.z() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d xn = distort(Eigen::Vector2d(p_C.x() / p_C.z(), p_C.y() / p_C.z()));
  return Eigen::Vector2d(fx_ * xn.x() + cx_, fy_ * xn.y() + cy_);
}

Eigen::Vector3d PinholeCamera::ray_W(const Eigen::Vector2d& uv_px) const {
  const Eigen::Vector2d xn = undistort(uv_px);
  return (R_WC_ * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
}

std::optional<Eigen::Vector3d> PinholeCamera::pixel_to_world(const Eigen::Vector2d& uv_px, double z_W) const {
  const Eigen::Vector3d d = ray_W(uv_px);
  if (std::abs(d.z()) < 1e-12) return std::nullopt;
  const double s = (z_W - c_W_.z()) / d.z();
  if (!(s > 0.0)) return std::nullopt;
  Eigen::Vector3d p = c_W_ + s * d;
  p.z() = z_W;
  return p;
}

double PinholeCamera::metres_per_pixel(const Eigen::Vector2d& uv_px, double z_W) const {
  const auto a = pixel_to_world(uv_px, z_W);
  const auto b = pixel_to_world(uv_px + Eigen::Vector2d(1.0, 0.0), z_W);
  const auto c = pixel_to_world(uv_px + Eigen::Vector2d(0.0, 1.0), z_W);
  if (!a || !b || !c) return std::nan("");
  return std::sqrt(((*b - *a).cross(*c - *a)).norm());
}

bool PinholeCamera::in_image(const Eigen::Vector2d& uv, double m) const {
  return uv.x() >= -0.5 + m && uv.y() >= -0.5 + m && uv.x() <= params_.width_px - 0.5 - m &&
         uv.y() <= params_.height_px - 0.5 - m;
}

}  // namespace vlrr::perception
