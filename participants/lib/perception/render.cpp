#include "participants/lib/perception/render.hpp"

#include "participants/lib/perception/colors.hpp"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace vlrr::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Eigen::Vector2d;
using Eigen::Vector3d;

// Portable uniform numbers from a 64-bit engine (identical on every standard library).
class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed ^ 0xA5F1C0DE12345678ULL) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform(0.0, 1.0) * (hi - lo + 1) * 0.999999999); }
  std::uint64_t raw() { return rng_(); }

 private:
  std::mt19937_64 rng_;
};

// One flat polygon in the world, drawn in painter's order by `key` (its height).
struct Prim {
  double key = 0;
  std::vector<Vector3d> poly_W;
  cv::Scalar bgr;
};

cv::Scalar shade(const cv::Scalar& c, double f) { return cv::Scalar(c[0] * f, c[1] * f, c[2] * f); }

// Face shading from a light coming from above and slightly aside.
double face_shade(const Vector3d& n) {
  const Vector3d l = Vector3d(-0.35, 0.45, 1.0).normalized();
  return std::clamp(0.45 + 0.55 * std::max(0.0, n.dot(l)), 0.35, 1.0);
}

std::vector<Vector3d> disc(const Vector3d& c, double r, int n = 20) {
  std::vector<Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    p.emplace_back(c + Vector3d(r * std::cos(a), r * std::sin(a), 0.0));
  }
  return p;
}

class Painter {
 public:
  Painter(const PinholeCamera& cam, cv::Mat& img) : cam_(cam), img_(img) {}

  void add(double key, std::vector<Vector3d> poly, const cv::Scalar& bgr) { prims_.push_back({key, std::move(poly), bgr}); }

  // A thick straight rod from a to b of width w, facing the camera, cut into pieces so
  // that the painter's order by height works along it.
  void rod(const Vector3d& a, const Vector3d& b, double w, const cv::Scalar& bgr, int pieces) {
    const Vector3d mid = 0.5 * (a + b);
    Vector3d side = (b - a).cross(mid - cam_.centre_W());
    if (side.norm() < 1e-9 * (b - a).norm() * (mid - cam_.centre_W()).norm()) side = (b - a).cross(Vector3d::UnitX());
    if (side.norm() < 1e-12) side = Vector3d::UnitY();
    side = side.normalized() * (w / 2.0);
    for (int i = 0; i < pieces; ++i) {
      const Vector3d p0 = a + (b - a) * (static_cast<double>(i) / pieces);
      const Vector3d p1 = a + (b - a) * (static_cast<double>(i + 1) / pieces);
      add(0.5 * (p0.z() + p1.z()), {p0 + side, p1 + side, p1 - side, p0 - side}, bgr);
      add(p1.z(), disc(p1, w / 2.0, 10), bgr);  // round joint (and the seen-end-on case)
    }
  }

  // An upright box: visible sides, then the top face.
  void box(const Vector2d& c, double side, double height, double yaw, const cv::Scalar& bgr, double eps_key) {
    std::array<Vector3d, 4> bot, top;
    for (int i = 0; i < 4; ++i) {
      const double a = yaw + kPi / 4.0 + i * kPi / 2.0;
      const Vector2d p = c + (side / std::sqrt(2.0)) * Vector2d(std::cos(a), std::sin(a));
      bot[i] = Vector3d(p.x(), p.y(), 0.0);
      top[i] = Vector3d(p.x(), p.y(), height);
    }
    for (int i = 0; i < 4; ++i) {
      const int j = (i + 1) % 4;
      const Vector3d mid = 0.5 * (bot[i] + bot[j]);
      const Vector3d n = Vector3d(mid.x() - c.x(), mid.y() - c.y(), 0.0).normalized();
      if (n.dot(cam_.centre_W() - mid) <= 0.0) continue;  // faces away from the camera
      add(height * 0.5 + eps_key, {bot[i], bot[j], top[j], top[i]}, shade(bgr, face_shade(n)));
    }
    add(height + eps_key, {top[0], top[1], top[2], top[3]}, shade(bgr, face_shade(Vector3d::UnitZ())));
  }

  void draw() {
    std::stable_sort(prims_.begin(), prims_.end(), [](const Prim& a, const Prim& b) { return a.key < b.key; });
    constexpr int kShift = 4;
    const int sub = cam_.has_distortion() ? 6 : 1;  // curved edges under distortion
    std::vector<cv::Point> pts;
    for (const auto& p : prims_) {
      pts.clear();
      bool ok = true;
      for (std::size_t i = 0; i < p.poly_W.size() && ok; ++i) {
        const Vector3d& a = p.poly_W[i];
        const Vector3d& b = p.poly_W[(i + 1) % p.poly_W.size()];
        for (int k = 0; k < sub; ++k) {
          const auto uv = cam_.project(a + (b - a) * (static_cast<double>(k) / sub));
          if (!uv || std::abs(uv->x()) > 1e5 || std::abs(uv->y()) > 1e5) {
            ok = false;
            break;
          }
          pts.emplace_back(static_cast<int>(std::lround(uv->x() * (1 << kShift))),
                           static_cast<int>(std::lround(uv->y() * (1 << kShift))));
        }
      }
      if (!ok || pts.size() < 3) continue;
      const cv::Point* ptr = pts.data();
      const int n = static_cast<int>(pts.size());
      cv::fillPoly(img_, &ptr, &n, 1, p.bgr, cv::LINE_AA, kShift);
    }
    prims_.clear();
  }

 private:
  const PinholeCamera& cam_;
  cv::Mat& img_;
  std::vector<Prim> prims_;
};

// A band of width w from a to b in a horizontal plane, clipped to a convex polygon.
std::vector<Vector3d> clipped_band(const Vector2d& a, const Vector2d& b, double w, const std::vector<cv::Point2f>& clip,
                                   double z) {
  const Vector2d d = (b - a).normalized(), n(-d.y(), d.x());
  const Vector2d a0 = a - d * w, b0 = b + d * w;  // overshoot, then clip
  std::vector<cv::Point2f> band{{static_cast<float>(a0.x() + n.x() * w / 2), static_cast<float>(a0.y() + n.y() * w / 2)},
                                {static_cast<float>(b0.x() + n.x() * w / 2), static_cast<float>(b0.y() + n.y() * w / 2)},
                                {static_cast<float>(b0.x() - n.x() * w / 2), static_cast<float>(b0.y() - n.y() * w / 2)},
                                {static_cast<float>(a0.x() - n.x() * w / 2), static_cast<float>(a0.y() - n.y() * w / 2)}};
  // Work in millimetres so that float precision is ample.
  for (auto& p : band) p *= 1000.f;
  std::vector<cv::Point2f> c = clip;
  for (auto& p : c) p *= 1000.f;
  std::vector<cv::Point2f> out;
  cv::intersectConvexConvex(band, c, out, true);
  std::vector<Vector3d> poly;
  for (const auto& p : out) poly.emplace_back(static_cast<double>(p.x) / 1000.0, static_cast<double>(p.y) / 1000.0, z);
  return poly;
}

cv::Mat lighting_map(const RenderOptions& o, int w, int h, Random& rnd) {
  const int lw = 80, lh = std::max(2, 80 * h / w);
  cv::Mat low(lh, lw, CV_32F);
  const double dir = rnd.uniform(0.0, 2.0 * kPi);
  struct Spot {
    double x, y, s, a;
  };
  std::vector<Spot> spots;
  for (int i = 0; i < o.light_spots; ++i)
    spots.push_back({rnd.uniform(0.1, 0.9), rnd.uniform(0.1, 0.9), rnd.uniform(0.12, 0.3), rnd.uniform(0.1, 0.3)});
  for (int r = 0; r < lh; ++r)
    for (int c = 0; c < lw; ++c) {
      const double x = (c + 0.5) / lw, y = (r + 0.5) / lh;
      const double g = (x - 0.5) * std::cos(dir) + (y - 0.5) * std::sin(dir);
      double l = 1.0 + o.light_gradient * g * std::sqrt(2.0);
      const double r2 = ((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5)) * 2.0;
      l *= 1.0 - o.light_vignette * r2;
      for (const auto& s : spots) {
        const double d2 = (x - s.x) * (x - s.x) + (y - s.y) * (y - s.y);
        l += s.a * std::exp(-d2 / (2 * s.s * s.s));
      }
      low.at<float>(r, c) = static_cast<float>(l * o.exposure);
    }
  cv::Mat full;
  cv::resize(low, full, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  return full;
}

void draw_floor(cv::Mat& img, const RenderOptions& o, Random& rnd) {
  const cv::Scalar grey(150, 150, 150), beige(140, 172, 196);
  const cv::Scalar base = (grey * (1.0 - o.floor_beige) + beige * o.floor_beige) * (o.floor_brightness / 0.62);
  img.setTo(base);
  if (o.floor_texture <= 0) return;
  cv::RNG cvrng(rnd.raw());
  cv::Mat tex(img.size(), CV_32F, cv::Scalar(0));
  for (int scale : {24, 96, 320}) {
    cv::Mat n(std::max(2, scale * img.rows / img.cols), scale, CV_32F);
    cvrng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    cv::Mat up;
    cv::resize(n, up, img.size(), 0, 0, cv::INTER_CUBIC);
    tex += up * (scale == 24 ? 0.6 : (scale == 96 ? 0.3 : 0.25));
  }
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  cv::Mat gain = 1.0 + tex * o.floor_texture;
  cv::Mat gain3;
  cv::merge(std::vector<cv::Mat>{gain, gain, gain}, gain3);
  cv::multiply(f, gain3, f);
  f.convertTo(img, CV_8UC3);
}

}  // namespace

void RenderOptions::validate(const ConfigPath& at) const {
  if (box_side_max_m < box_side_min_m) at.child("box_side_max_m").fail("must be >= box_side_min_m");
  if (stroke_max_m < stroke_min_m) at.child("stroke_max_m").fail("must be >= stroke_min_m");
  if (foot_radius_max_m < foot_radius_min_m) at.child("foot_radius_max_m").fail("must be >= foot_radius_min_m");
  if (hub_height_max_m < hub_height_min_m) at.child("hub_height_max_m").fail("must be >= hub_height_min_m");
  for (std::size_t i = 0; i < distractor_colors.size(); ++i)
    if (!is_color_name(distractor_colors[i])) at.child("distractor_colors").index(i).fail("unknown colour '" + distractor_colors[i] + "'");
  for (const auto& [key, c] : {std::pair<const char*, const std::string&>{"target_color", target_color},
                               {"marking_color", marking_color},
                               {"tripod_color", tripod_color},
                               {"mast_color", mast_color}})
    if (!is_color_name(c)) at.child(key).fail("unknown colour '" + c + "'");
}

RenderOptions clean_render_options() {
  RenderOptions o;
  o.floor_texture = 0.0;
  o.floor_seams = false;
  o.light_gradient = 0.0;
  o.light_vignette = 0.0;
  o.light_spots = 0;
  o.noise_sigma = 0.0;
  o.blur_sigma_px = 0.0;
  o.distractor_boxes = 0;
  o.tape_marks = 0;
  o.cables = 0;
  return o;
}

RenderOptions hard_render_options() {
  RenderOptions o;
  o.floor_beige = 0.9;
  o.floor_texture = 0.12;
  o.light_gradient = 0.6;
  o.light_vignette = 0.35;
  o.light_spots = 2;
  o.noise_sigma = 7.0;
  o.blur_sigma_px = 1.3;
  o.distractor_boxes = 8;
  o.tape_marks = 8;
  o.cables = 4;
  return o;
}

cv::Mat render_scene(const Scene& scene, const RenderOptions& options, std::uint64_t seed, RenderTruth* truth) {
  return render_scene(scene, PinholeCamera(camera_from_scene(scene.camera)), options, seed, truth);
}

cv::Mat render_scene(const Scene& scene, const PinholeCamera& cam, const RenderOptions& o, std::uint64_t seed,
                     RenderTruth* truth) {
  o.validate(ConfigPath("render options"));
  Random rnd(seed);
  // Independent streams, so that e.g. more distractors do not change the objects.
  Random rnd_obj(rnd.raw()), rnd_floor(rnd.raw()), rnd_light(rnd.raw()), rnd_dis(rnd.raw());
  const std::uint64_t noise_seed = rnd.raw();

  cv::Mat img(cam.height(), cam.width(), CV_8UC3);
  draw_floor(img, o, rnd_floor);
  Painter painter(cam, img);
  RenderTruth t;

  // Floor seams: thin dark lines on a 1 m grid.
  if (o.floor_seams) {
    const cv::Scalar seam = shade(img.at<cv::Vec3b>(img.rows / 2, img.cols / 2), 0.78);
    for (double g = -3.0; g <= 3.0; g += 1.0) {
      const double w = 0.004;
      painter.add(0.0001, {{g - w, -4, 0}, {g + w, -4, 0}, {g + w, 4, 0}, {g - w, 4, 0}}, seam);
      painter.add(0.0001, {{-4, g - w, 0}, {-4, g + w, 0}, {4, g + w, 0}, {4, g - w, 0}}, seam);
    }
  }

  // Objects first (their random draws do not depend on the distractors).
  const cv::Scalar target_bgr = color_bgr(o.target_color), mark_bgr = color_bgr(o.marking_color);
  for (const auto& tg : scene.targets) {
    RenderedTarget r;
    r.p_W = Vector2d(tg.x, tg.y);
    r.side_m = rnd_obj.uniform(o.box_side_min_m, o.box_side_max_m);
    r.height_m = tg.height_m;
    r.yaw_rad = rnd_obj.uniform(0.0, kPi / 2.0);
    r.stroke_m = rnd_obj.uniform(o.stroke_min_m, o.stroke_max_m);
    painter.box(r.p_W, r.side_m, r.height_m, r.yaw_rad, target_bgr, 0.0);
    std::vector<cv::Point2f> top;
    std::array<Vector2d, 4> corner;
    for (int i = 0; i < 4; ++i) {
      const double a = r.yaw_rad + kPi / 4.0 + i * kPi / 2.0;
      corner[i] = r.p_W + (r.side_m / std::sqrt(2.0)) * Vector2d(std::cos(a), std::sin(a));
      top.emplace_back(static_cast<float>(corner[i].x()), static_cast<float>(corner[i].y()));
    }
    const cv::Scalar ink = shade(mark_bgr, 1.0);
    painter.add(r.height_m + 1e-4, clipped_band(corner[0], corner[2], r.stroke_m, top, r.height_m), ink);
    painter.add(r.height_m + 1e-4, clipped_band(corner[1], corner[3], r.stroke_m, top, r.height_m), ink);
    t.targets.push_back(r);
  }
  const cv::Scalar leg_bgr = color_bgr(o.tripod_color), mast_bgr = color_bgr(o.mast_color);
  for (const auto& ob : scene.obstacles) {
    RenderedTripod r;
    r.p_W = Vector2d(ob.x, ob.y);
    r.foot_radius_m = rnd_obj.uniform(o.foot_radius_min_m, o.foot_radius_max_m);
    r.hub_height_m = std::min(rnd_obj.uniform(o.hub_height_min_m, o.hub_height_max_m), ob.height_m * 0.9);
    r.mast_top_m = ob.height_m;
    double g1 = 120, g2 = 120;
    for (int k = 0; k < 1000; ++k) {
      g1 = rnd_obj.uniform(o.foot_gap_min_deg, o.foot_gap_max_deg);
      g2 = rnd_obj.uniform(o.foot_gap_min_deg, o.foot_gap_max_deg);
      const double g3 = 360.0 - g1 - g2;
      if (g3 >= o.foot_gap_min_deg && g3 <= o.foot_gap_max_deg) break;
    }
    const double a0 = rnd_obj.uniform(0.0, 2.0 * kPi);
    const double ang[3] = {a0, a0 + g1 * kPi / 180.0, a0 + (g1 + g2) * kPi / 180.0};
    const Vector3d hub(r.p_W.x(), r.p_W.y(), r.hub_height_m);
    for (int i = 0; i < 3; ++i) {
      r.feet_W[i] = r.p_W + r.foot_radius_m * Vector2d(std::cos(ang[i]), std::sin(ang[i]));
      painter.rod(Vector3d(r.feet_W[i].x(), r.feet_W[i].y(), 0.0), hub, o.leg_width_m, shade(leg_bgr, 0.95), 6);
    }
    painter.add(r.hub_height_m + 1e-3, disc(hub, o.leg_width_m * 1.4), leg_bgr);
    painter.rod(hub, Vector3d(hub.x(), hub.y(), r.mast_top_m), o.mast_width_m, shade(mast_bgr, 0.95), 6);
    painter.add(r.mast_top_m + 1e-3, disc(Vector3d(hub.x(), hub.y(), r.mast_top_m), 0.05), shade(color_bgr("black"), 1.2));
    t.tripods.push_back(r);
  }

  // Distractors: kept off the objects so they never hide them.
  const auto clear_of_objects = [&](const Vector2d& p, double r) {
    for (const auto& tg : t.targets)
      if ((p - tg.p_W).norm() < r + tg.side_m * 0.75 + 0.12) return false;
    for (const auto& tp : t.tripods)
      if ((p - tp.p_W).norm() < r + tp.foot_radius_m + 0.15) return false;
    return true;
  };
  const auto in_view = [&](const Vector2d& p) {
    const auto uv = cam.project(Vector3d(p.x(), p.y(), 0.0));
    return uv && cam.in_image(*uv, 10.0);
  };
  const auto pick_color = [&] {
    if (o.distractor_colors.empty()) return std::string("grey");
    return o.distractor_colors[static_cast<std::size_t>(rnd_dis.integer(0, static_cast<int>(o.distractor_colors.size()) - 1))];
  };
  for (int i = 0; i < o.distractor_boxes; ++i) {
    const double side = rnd_dis.uniform(0.15, 0.45), height = rnd_dis.uniform(0.05, 0.35);
    for (int k = 0; k < 200; ++k) {
      const Vector2d p(rnd_dis.uniform(-3.0, 3.0), rnd_dis.uniform(-3.0, 3.0));
      if (!in_view(p) || !clear_of_objects(p, side * 0.75)) continue;
      const double yaw = rnd_dis.uniform(0.0, kPi / 2.0);
      const std::string col = pick_color();
      painter.box(p, side, height, yaw, color_bgr(col), 0.0);
      if (rnd_dis.uniform(0.0, 1.0) < 0.35) {  // some carry a marking of their own
        const Vector2d d(std::cos(yaw + kPi / 4.0), std::sin(yaw + kPi / 4.0));
        std::vector<cv::Point2f> top;
        for (int c = 0; c < 4; ++c) {
          const double a = yaw + kPi / 4.0 + c * kPi / 2.0;
          top.emplace_back(static_cast<float>(p.x() + side / std::sqrt(2.0) * std::cos(a)),
                           static_cast<float>(p.y() + side / std::sqrt(2.0) * std::sin(a)));
        }
        const cv::Scalar ink = color_bgr(col == "black" ? "white" : "black");
        painter.add(height + 1e-4, clipped_band(p - d * side, p + d * side, 0.03, top, height), ink);
        const Vector2d e(-d.y(), d.x());
        painter.add(height + 1e-4, clipped_band(p - e * side, p + e * side, 0.03, top, height), ink);
      }
      t.distractors_W.push_back(p);
      break;
    }
  }
  for (int i = 0; i < o.tape_marks; ++i) {
    const double len = rnd_dis.uniform(0.25, 0.8), w = rnd_dis.uniform(0.04, 0.06);
    for (int k = 0; k < 200; ++k) {
      const Vector2d p(rnd_dis.uniform(-3.0, 3.0), rnd_dis.uniform(-3.0, 3.0));
      if (!in_view(p) || !clear_of_objects(p, len / 2)) continue;
      const double a = rnd_dis.uniform(0.0, kPi);
      const Vector2d d(std::cos(a) * len / 2, std::sin(a) * len / 2), n(-std::sin(a) * w / 2, std::cos(a) * w / 2);
      const auto v3 = [](const Vector2d& q) { return Vector3d(q.x(), q.y(), 0.0); };
      painter.add(0.0005, {v3(p - d - n), v3(p + d - n), v3(p + d + n), v3(p - d + n)}, color_bgr(pick_color()));
      t.distractors_W.push_back(p);
      break;
    }
  }
  for (int i = 0; i < o.cables; ++i) {
    // A quadratic Bezier on the floor, drawn as short flat segments.
    Vector2d p0(rnd_dis.uniform(-3.0, 3.0), rnd_dis.uniform(-2.5, 2.5));
    Vector2d p2(rnd_dis.uniform(-3.0, 3.0), rnd_dis.uniform(-2.5, 2.5));
    Vector2d p1(rnd_dis.uniform(-3.0, 3.0), rnd_dis.uniform(-2.5, 2.5));
    const double w = 0.012;
    const cv::Scalar c = rnd_dis.uniform(0, 1) < 0.7 ? color_bgr("black") : color_bgr("grey");
    Vector2d prev = p0;
    for (int k = 1; k <= 40; ++k) {
      const double s = k / 40.0;
      const Vector2d q = (1 - s) * (1 - s) * p0 + 2 * (1 - s) * s * p1 + s * s * p2;
      const Vector2d d = (q - prev).normalized() * w / 2, n(-d.y(), d.x());
      const auto v3 = [](const Vector2d& x) { return Vector3d(x.x(), x.y(), 0.0); };
      painter.add(0.001, {v3(prev - n - d), v3(q - n + d), v3(q + n + d), v3(prev + n - d)}, c);
      prev = q;
    }
  }
  painter.draw();

  // Light, blur, noise.
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  if (o.light_gradient > 0 || o.light_vignette > 0 || o.light_spots > 0 || o.exposure != 1.0) {
    const cv::Mat l = lighting_map(o, img.cols, img.rows, rnd_light);
    cv::Mat l3;
    cv::merge(std::vector<cv::Mat>{l, l, l}, l3);
    cv::multiply(f, l3, f);
  }
  if (o.blur_sigma_px > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), o.blur_sigma_px);
  if (o.noise_sigma > 0) {
    cv::Mat n(f.size(), CV_32FC3);
    cv::RNG nrng(noise_seed);
    nrng.fill(n, cv::RNG::NORMAL, 0.0, o.noise_sigma);
    f += n;
  }
  f.convertTo(img, CV_8UC3);  // saturating
  if (truth) *truth = std::move(t);
  return img;
}

}  // namespace vlrr::perception
