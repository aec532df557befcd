#include "participants/lib/perception/detect.hpp"

#include "participants/lib/perception/colors.hpp"

#include <Eigen/Dense>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

namespace vlrr::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Eigen::Vector2d;
using Eigen::Vector3d;

Vector2d to_eigen(const cv::Point2f& p) { return {p.x, p.y}; }

double wrap_pi(double a) {  // to [0, pi)
  a = std::fmod(a, kPi);
  return a < 0 ? a + kPi : a;
}

// Masks of the photo per colour name, computed once per detect() call.
class MaskCache {
 public:
  explicit MaskCache(const cv::Mat& hsv) : hsv_(hsv) {}
  const cv::Mat& get(const std::string& color) {
    auto it = masks_.find(color);
    if (it != masks_.end()) return it->second;
    cv::Mat m;
    color_mask(hsv_, color, m);
    // Drop speckles (noise in dark, unsaturated floor) before any grouping.
    cv::morphologyEx(m, m, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    return masks_.emplace(color, m).first->second;
  }

 private:
  const cv::Mat& hsv_;
  std::map<std::string, cv::Mat> masks_;
};

std::string label_of(const ObjectDescription& d) {
  std::string s = d.color.empty() ? "" : d.color + " ";
  s += d.object.empty() ? "object" : d.object;
  if (!d.marking.empty()) s += " with " + (d.marking == "x" ? std::string("X") : d.marking);
  return s;
}

// Metres per pixel near the image centre on the plane z (the smallest in a nadir photo).
// The median bin of a histogram of `total` counts: the first bin where the running count
// reaches half (bins when it never does).
int histogram_median(const int* hist, int bins, long total) {
  long acc = 0;
  for (int b = 0; b < bins; ++b)
    if ((acc += hist[b]) * 2 >= total) return b;
  return bins;
}

double centre_mpp(const PinholeCamera& cam, double z) {
  const double m = cam.metres_per_pixel(Vector2d(cam.cx(), cam.cy()), z);
  return std::isfinite(m) ? m : (cam.centre_W().z() - z) / cam.fx();
}

double local_mpp(const PinholeCamera& cam, const Vector2d& uv, double z) {
  const double m = cam.metres_per_pixel(uv, z);
  return std::isfinite(m) && m > 0 ? m : centre_mpp(cam, z);
}

// One connected region of a mask: its bounding box and its filled outer contour.
struct Blob {
  cv::Rect bb;
  cv::Mat roi;  // CV_8U of bb's size, 255 inside the outer contour
  std::vector<cv::Point> contour;
};

std::vector<Blob> blobs_of(const cv::Mat& mask, double min_extent_px) {
  std::vector<std::vector<cv::Point>> cs;
  cv::findContours(mask, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<Blob> out;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const cv::Rect bb = cv::boundingRect(cs[i]);
    if (std::max(bb.width, bb.height) < min_extent_px) continue;
    Blob b;
    b.bb = bb;
    b.roi = cv::Mat::zeros(bb.size(), CV_8U);
    cv::drawContours(b.roi, cs, static_cast<int>(i), cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(), 0, -bb.tl());
    b.contour = std::move(cs[i]);
    out.push_back(std::move(b));
  }
  return out;
}

// ---------------- marked boxes ----------------

struct XFit {
  bool ok = false;
  Vector2d crossing{0, 0};
  double inlier_share = 0;
  double angle_deg = 0;  // between the strokes
  std::array<Vector2d, 2> dir_px{Vector2d(1, 0), Vector2d(0, 1)};  // unit directions of the strokes (one stroke: 2nd is its normal)
};

// Total least squares line through points (principal axis), refitted without the points
// farther than `trim` from the previous fit (occluders, stray pixels). With `from_guess` the
// first fit is already trimmed about the line (p0, u) given, so that a dark occluder next to
// a stroke cannot tilt it.
bool fit_line(const std::vector<cv::Point2f>& pts, double trim, Vector2d& p0, Vector2d& u, bool from_guess = false) {
  const auto fit = [&](double max_d, bool first) {
    double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (const auto& p : pts) {
      if (!first) {
        const Vector2d d = to_eigen(p) - p0;
        if (std::abs(-u.y() * d.x() + u.x() * d.y()) > max_d) continue;
      }
      const double x = p.x, y = p.y;
      n += 1;
      sx += x;
      sy += y;
      sxx += x * x;
      syy += y * y;
      sxy += x * y;
    }
    if (n < 5) return false;
    const double mx = sx / n, my = sy / n;
    const double cxx = sxx / n - mx * mx, cyy = syy / n - my * my, cxy = sxy / n - mx * my;
    const double th = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);  // major axis
    p0 = Vector2d(mx, my);
    u = Vector2d(std::cos(th), std::sin(th));
    return true;
  };
  if (from_guess) return fit(trim, false) && fit(trim, false) && fit(trim, false);
  return fit(0, true) && fit(trim, false);
}

// Two strokes crossing: split the marking's pixels by direction about a centre, fit a
// line to each (Huber), intersect; repeat with the new centre.
XFit fit_x(const std::vector<cv::Point2f>& pts, double stroke_px, double min_angle_deg) {
  XFit r;
  if (pts.size() < 20) return r;
  Vector2d c(0, 0);
  for (const auto& p : pts) c += to_eigen(p);
  c /= static_cast<double>(pts.size());
  std::array<double, 2> dir{0, kPi / 2};
  for (int iter = 0; iter < 3; ++iter) {
    if (iter == 0) {
      // Direction histogram (mod 180 deg) of the pixels away from the centre.
      constexpr int kBins = 72;
      std::array<double, kBins> h{};
      for (const auto& p : pts) {
        const Vector2d d = to_eigen(p) - c;
        if (d.norm() < 1.5 * stroke_px) continue;
        const double a = wrap_pi(std::atan2(d.y(), d.x()));
        h[static_cast<std::size_t>(a / kPi * kBins) % kBins] += 1.0;
      }
      std::array<double, kBins> s{};
      for (int i = 0; i < kBins; ++i)
        for (int k = -2; k <= 2; ++k) s[i] += h[(i + k + kBins) % kBins] * (3 - std::abs(k));
      const int b1 = static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
      const int min_sep = static_cast<int>(min_angle_deg / 180.0 * kBins);
      int b2 = -1;
      for (int i = 0; i < kBins; ++i) {
        const int sep = std::min(std::abs(i - b1), kBins - std::abs(i - b1));
        if (sep < min_sep) continue;
        if (b2 < 0 || s[i] > s[b2]) b2 = i;
      }
      if (b2 < 0 || s[b2] <= 0) return r;
      dir = {(b1 + 0.5) * kPi / kBins, (b2 + 0.5) * kPi / kBins};
    }
    std::array<std::vector<cv::Point2f>, 2> sets;
    for (const auto& p : pts) {
      const Vector2d d = to_eigen(p) - c;
      const double d0 = std::abs(-std::sin(dir[0]) * d.x() + std::cos(dir[0]) * d.y());
      const double d1 = std::abs(-std::sin(dir[1]) * d.x() + std::cos(dir[1]) * d.y());
      if (std::min(d0, d1) > 2.5 * stroke_px) continue;  // neither stroke: noise, occluder
      if (d.norm() < 1.0 * stroke_px) continue;          // the crossing itself belongs to both
      sets[d0 < d1 ? 0 : 1].push_back(p);
    }
    if (sets[0].size() < 8 || sets[1].size() < 8) return r;
    std::array<Vector2d, 2> p0, u;
    for (int k = 0; k < 2; ++k) {
      p0[k] = c;
      u[k] = Vector2d(std::cos(dir[k]), std::sin(dir[k]));
      if (!fit_line(sets[k], 1.2 * stroke_px, p0[k], u[k], true)) return r;
      dir[k] = std::atan2(u[k].y(), u[k].x());
    }
    // Intersection p0[0] + a u0 = p0[1] + b u1.
    Eigen::Matrix2d A;
    A << u[0].x(), -u[1].x(), u[0].y(), -u[1].y();
    const double det = A.determinant();
    if (std::abs(det) < 0.3) return r;  // nearly parallel
    const Vector2d ab = A.inverse() * (p0[1] - p0[0]);
    c = p0[0] + ab.x() * u[0];
    r.angle_deg = std::acos(std::min(1.0, std::abs(u[0].dot(u[1])))) * 180.0 / kPi;
  }
  std::size_t in = 0;
  for (const auto& p : pts) {
    const Vector2d d = to_eigen(p) - c;
    const double d0 = std::abs(-std::sin(dir[0]) * d.x() + std::cos(dir[0]) * d.y());
    const double d1 = std::abs(-std::sin(dir[1]) * d.x() + std::cos(dir[1]) * d.y());
    if (std::min(d0, d1) <= 1.0 * stroke_px) ++in;
  }
  r.ok = r.angle_deg >= min_angle_deg;
  r.crossing = c;
  r.dir_px = {Vector2d(std::cos(dir[0]), std::sin(dir[0])), Vector2d(std::cos(dir[1]), std::sin(dir[1]))};
  r.inlier_share = static_cast<double>(in) / static_cast<double>(pts.size());
  return r;
}

// A single straight stroke corner to corner: its midpoint (robust extent along the line).
XFit fit_single_stroke(const std::vector<cv::Point2f>& pts, double stroke_px, double side_px) {
  XFit r;
  Vector2d p0, u;
  if (pts.size() < 20 || !fit_line(pts, 1.5 * stroke_px, p0, u)) return r;
  std::vector<double> t;
  std::size_t in = 0;
  for (const auto& p : pts) {
    const Vector2d d = to_eigen(p) - p0;
    if (std::abs(-u.y() * d.x() + u.x() * d.y()) > 1.5 * stroke_px) continue;
    ++in;
    t.push_back(d.dot(u));
  }
  if (t.size() < 20) return r;
  std::sort(t.begin(), t.end());
  const double lo = t[t.size() / 50], hi = t[t.size() - 1 - t.size() / 50];
  if (hi - lo < 0.9 * side_px) return r;  // shorter than a diagonal: not a whole stroke
  r.inlier_share = static_cast<double>(in) / static_cast<double>(pts.size());
  if (r.inlier_share < 0.8) return r;
  r.crossing = p0 + u * (0.5 * (lo + hi));
  r.angle_deg = 0.0;
  r.dir_px = {u, Vector2d(-u.y(), u.x())};
  r.ok = true;
  return r;
}

// Height of a box's top face, from how far its visible sides reach toward the nadir.
// The top face is the square centred under the X's crossing with its diagonals along the
// strokes, just large enough to hold the hull's far side (away from the nadir no side face
// shows, and the marking's cut corners do not matter: any point of an edge gives the size).
// Its copy on the floor, joined to it by the side faces, must reach as far as the hull does
// toward the nadir; the reach grows with the height. The reach is compared in a fan of
// directions about the nadir's: an occluder (a mast, its top) only shortens the hull, so the
// tallest of the directions' heights is kept. Nullopt when the photo shows too little of the
// sides to tell (a box right under the camera).
struct BoxHeight {
  double h_m = 0;       // [m] the top's height
  double px_per_m = 0;  // [px/m] how much the reach changes with it (the measurement's leverage)
};

std::optional<BoxHeight> box_top_height(const PinholeCamera& cam, const std::vector<cv::Point>& hull, const Vector2d& c_px,
                                        const std::array<Vector2d, 2>& dir_px, double h_prior, double h_max) {
  const auto top0 = cam.pixel_to_world(c_px, h_prior);
  if (!top0) return std::nullopt;
  const auto foot = cam.project(Vector3d(top0->x(), top0->y(), 0.0));
  if (!foot || (*foot - c_px).norm() < 3.0) return std::nullopt;
  const Vector2d toward = (*foot - c_px).normalized();  // image direction of the verticals, downward
  double far = 0;
  for (const auto& v : hull) far = std::max(far, -(Vector2d(v.x, v.y) - c_px).dot(toward));
  std::vector<Vector2d> far_px;
  for (const auto& v : hull)
    if ((Vector2d(v.x, v.y) - c_px).dot(toward) < -0.6 * far) far_px.emplace_back(v.x, v.y);
  if (far_px.size() < 2) return std::nullopt;
  constexpr int kDirs = 5;
  std::array<Vector2d, kDirs> fan;
  std::array<double, kDirs> seen;
  for (int k = 0; k < kDirs; ++k) {
    const double a = (k - kDirs / 2) * 25.0 * kPi / 180.0;
    fan[k] = Vector2d(std::cos(a) * toward.x() - std::sin(a) * toward.y(), std::sin(a) * toward.x() + std::cos(a) * toward.y());
    seen[k] = -1e9;
    for (const auto& v : hull) seen[k] = std::max(seen[k], (Vector2d(v.x, v.y) - c_px).dot(fan[k]));
  }
  // The model box's reach along each fan direction, for top heights on a grid.
  constexpr double kStep = 0.01;
  const int n = static_cast<int>(h_max / kStep) + 1;
  std::vector<std::array<double, kDirs>> model(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double h = i * kStep;
    const auto c = cam.pixel_to_world(c_px, h);
    if (!c) return std::nullopt;
    const Vector2d cw = c->head<2>();
    double th[2];
    for (int k = 0; k < 2; ++k) {
      const auto q = cam.pixel_to_world(c_px + 10.0 * dir_px[k], h);
      if (!q) return std::nullopt;
      th[k] = std::atan2(q->y() - cw.y(), q->x() - cw.x());
    }
    // Diagonals of a square are perpendicular: average the two strokes' directions mod 90 deg.
    const double a0 = th[0] + 0.5 * std::remainder(th[1] - th[0] - kPi / 2.0, kPi);
    const Vector2d u1(std::cos(a0), std::sin(a0)), u2(-u1.y(), u1.x());
    double half = 0;  // half diagonal
    for (const auto& v : far_px) {
      const auto w = cam.pixel_to_world(v, h);
      if (!w) return std::nullopt;
      const Vector2d r = w->head<2>() - cw;
      half = std::max(half, std::abs(r.dot(u1)) + std::abs(r.dot(u2)));
    }
    auto& m = model[static_cast<std::size_t>(i)];
    m.fill(-1e9);
    for (const Vector2d& u : {u1, u2, Vector2d(-u1), Vector2d(-u2)})
      for (double z : {0.0, h}) {
        const auto px = cam.project(Vector3d(cw.x() + half * u.x(), cw.y() + half * u.y(), z));
        if (!px) return std::nullopt;
        for (int k = 0; k < kDirs; ++k) m[k] = std::max(m[k], (*px - c_px).dot(fan[k]));
      }
  }
  std::optional<BoxHeight> best;
  const double lever0 = (model.back()[kDirs / 2] - model.front()[kDirs / 2]) / h_max;
  for (int k = 0; k < kDirs; ++k) {
    const double lever = (model.back()[k] - model.front()[k]) / h_max;
    if (lever < 0.5 * lever0) continue;  // the sides hardly reach this way: no leverage
    for (int i = 0; i + 1 < n; ++i) {
      const double r0 = model[i][k], r1 = model[i + 1][k];
      if (seen[k] < r0 || seen[k] >= r1) continue;
      const double h = (i + (seen[k] - r0) / (r1 - r0)) * kStep;
      if (!best || h > best->h_m) best = BoxHeight{h, lever};
      break;
    }
  }
  return best;
}

void detect_marked_boxes(const cv::Mat& hsv, MaskCache& masks, const PinholeCamera& cam, const ObjectDescription& d,
                         const std::string& role, const DetectorParams& P, std::vector<Detection>& out) {
  const std::string color = d.color.empty() ? "yellow" : d.color;
  const cv::Mat& mask = masks.get(color);
  const std::vector<HsvRange> ranges = hsv_ranges(color);
  const auto median_hue = median_hue_range(color);
  const double z = P.target_height_m;
  const double mpp_c = centre_mpp(cam, z);
  const int k = static_cast<int>(std::ceil(P.stroke_max_m / mpp_c / 2.0)) + 1;
  cv::Mat grown;
  cv::dilate(mask, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * k + 1, 2 * k + 1)));
  const double min_side_px = P.box_side_min_m / (mpp_c * 2.0);  // generous: far pixels are smaller
  for (const Blob& blob : blobs_of(grown, min_side_px)) {
    const cv::Rect& bb = blob.bb;
    const bool at_border = bb.x <= 1 || bb.y <= 1 || bb.br().x >= hsv.cols - 1 || bb.br().y >= hsv.rows - 1;
    // The group's own colour pixels.
    std::vector<cv::Point> yp;
    std::vector<int> vhist(256, 0), hhist(180, 0);
    for (int r = bb.y; r < bb.y + bb.height; ++r) {
      const uchar* lr = blob.roi.ptr<uchar>(r - bb.y) - bb.x;
      const uchar* mr = mask.ptr<uchar>(r);
      const cv::Vec3b* hr = hsv.ptr<cv::Vec3b>(r);
      for (int c = bb.x; c < bb.x + bb.width; ++c)
        if (lr[c] && mr[c]) {
          yp.emplace_back(c, r);
          ++vhist[hr[c][2]];
          ++hhist[std::min<int>(hr[c][0], 179)];
        }
    }
    if (yp.size() < 30) continue;
    if (median_hue) {
      const int hmed = histogram_median(hhist.data(), 180, static_cast<long>(yp.size()));
      if (hmed < median_hue->first || hmed > median_hue->second) continue;  // another colour's highlight
    }
    std::vector<cv::Point> hull;
    cv::convexHull(yp, hull);
    const double hull_area_px = cv::contourArea(hull);
    cv::Moments mo = cv::moments(hull);
    if (mo.m00 <= 0) continue;
    const Vector2d hc(mo.m10 / mo.m00, mo.m01 / mo.m00);
    const double mpp = local_mpp(cam, hc, z);
    const double area_m2 = hull_area_px * mpp * mpp;
    const double min_area = P.box_side_min_m * P.box_side_min_m * (at_border ? 0.25 : 1.0);
    const double max_area = (P.box_side_max_m * 1.6) * (P.box_side_max_m * 1.6);
    if (area_m2 < min_area || area_m2 > max_area) continue;
    const cv::RotatedRect rr = cv::minAreaRect(hull);
    const double aspect = std::max(rr.size.width, rr.size.height) / std::max(1.0f, std::min(rr.size.width, rr.size.height));
    if (!at_border && aspect > P.max_box_aspect) continue;
    // Median brightness of the blob, for a local (light-independent) darkness threshold.
    const int med = histogram_median(vhist.data(), 256, static_cast<long>(yp.size()));
    const int dark_thr = static_cast<int>(med * P.dark_value_ratio);
    // Marking pixels: inside the hull, not the blob colour, dark.
    cv::Mat inside = cv::Mat::zeros(bb.size(), CV_8U);
    std::vector<cv::Point> hull_roi;
    for (const auto& p : hull) hull_roi.emplace_back(p.x - bb.x, p.y - bb.y);
    cv::fillConvexPoly(inside, hull_roi, cv::Scalar(255));
    // Dark regions far thicker than any stroke (a mast's cap over the box, a dark object
    // beside it) are occluders, not marking: their pixels, the thick core grown back by its
    // own radius, count toward the box's solidity but not toward the X's fit.
    cv::Mat dark_bb(bb.size(), CV_8U);
    for (int r = 0; r < bb.height; ++r) {
      const uchar* mr = mask.ptr<uchar>(r + bb.y);
      const cv::Vec3b* hr = hsv.ptr<cv::Vec3b>(r + bb.y);
      uchar* dr = dark_bb.ptr<uchar>(r);
      for (int c = 0; c < bb.width; ++c) dr[c] = !mr[c + bb.x] && hr[c + bb.x][2] < dark_thr ? 255 : 0;
    }
    cv::Mat occluder = cv::Mat::zeros(bb.size(), CV_8U);
    {
      cv::Mat dist;
      cv::distanceTransform(dark_bb, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
      const double thick_px = 0.6 * P.stroke_max_m / local_mpp(cam, hc, z);
      double max_dist = 0;
      cv::minMaxLoc(dist, nullptr, &max_dist);
      if (max_dist > thick_px) {
        const cv::Mat core = dist > thick_px;
        const int g = static_cast<int>(std::ceil(max_dist)) + 1;
        cv::dilate(core, occluder, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * g + 1, 2 * g + 1)));
      }
    }
    // The box's colour in shade (a side facing away from the light, dim lighting): its hue
    // and saturation, below the colour's brightness floor down to half of it. Counted
    // toward solidity only.
    const auto dim_colour = [&](const cv::Vec3b& px) {
      for (const HsvRange& rg : ranges)
        if (px[0] >= rg.h_lo && px[0] <= rg.h_hi && px[1] >= rg.s_lo && px[1] <= rg.s_hi && px[2] >= rg.v_lo / 2 &&
            px[2] < rg.v_lo)
          return true;
      return false;
    };
    std::vector<cv::Point2f> dark;
    std::size_t inside_n = 0, occluded_n = 0, dim_n = 0;
    for (int r = 0; r < bb.height; ++r) {
      const uchar* ir = inside.ptr<uchar>(r);
      const uchar* dr = dark_bb.ptr<uchar>(r);
      const uchar* orow = occluder.ptr<uchar>(r);
      for (int c = 0; c < bb.width; ++c) {
        if (!ir[c]) continue;
        ++inside_n;
        if (!dr[c]) {
          if (!mask.ptr<uchar>(r + bb.y)[c + bb.x] && dim_colour(hsv.ptr<cv::Vec3b>(r + bb.y)[c + bb.x])) ++dim_n;
          continue;
        }
        if (orow[c])
          ++occluded_n;
        else
          dark.emplace_back(static_cast<float>(c + bb.x), static_cast<float>(r + bb.y));
      }
    }
    const double solidity = static_cast<double>(yp.size() + dark.size() + occluded_n + dim_n) / std::max<std::size_t>(1, inside_n);
    if (solidity < P.min_solidity) continue;
    const double side_px = std::sqrt(hull_area_px);
    const double thin_stroke_px = 0.015 / mpp;
    const double expected_dark = 2.0 * side_px * 1.2 * thin_stroke_px;
    const double fill = static_cast<double>(dark.size()) / expected_dark;
    if (d.marking == "x") {
      if (fill < P.min_marking_fill) continue;
      const double stroke_px = std::clamp(static_cast<double>(dark.size()) / (2.0 * side_px * 1.1), 2.0, P.stroke_max_m / mpp);
      XFit x = fit_x(dark, stroke_px, P.min_stroke_angle_deg);
      double occluded = 1.0;
      if (!x.ok) {
        // One stroke hidden (e.g. under a mast): the visible diagonal's midpoint is the centre.
        x = fit_single_stroke(dark, stroke_px, side_px);
        occluded = 0.7;
        if (!x.ok) continue;
      }
      if (cv::pointPolygonTest(hull, cv::Point2f(static_cast<float>(x.crossing.x()), static_cast<float>(x.crossing.y())), false) < 0)
        continue;
      const double shape = std::clamp((solidity - P.min_solidity) / (0.95 - P.min_solidity), 0.0, 1.0);
      const double angle_q = std::clamp((x.angle_deg - P.min_stroke_angle_deg) / (80.0 - P.min_stroke_angle_deg), 0.0, 1.0);
      const double conf = std::clamp(0.45 * x.inlier_share + 0.25 * shape + 0.2 * angle_q + 0.1 * std::min(1.0, fill),
                                     0.0, 1.0);
      // The box's own height when its sides show it (boxes differ), else the assumed one.
      // Near the nadir the sides hardly show (little leverage), far out they do: the measured
      // height is weighed against the assumed one by their spreads.
      double zb = z;
      if (!at_border)
        if (const auto h = box_top_height(cam, hull, x.crossing, x.dir_px, z, P.box_height_max_m))
          if (h->h_m >= P.box_height_min_m) {
            const double w_meas = std::pow(h->px_per_m / P.box_reach_sigma_px, 2.0);
            const double w_prior = 1.0 / (P.box_height_sigma_m * P.box_height_sigma_m);
            zb = (w_meas * h->h_m + w_prior * z) / (w_meas + w_prior);
          }
      const auto p = cam.pixel_to_world(x.crossing, zb);
      if (!p || conf * occluded < P.min_confidence) continue;
      Detection det;
      det.role = role;
      det.label = label_of(d);
      det.point = kPointXCenter;
      det.uv_px = x.crossing;
      det.p_W = p->head<2>();
      det.z_m = zb;
      det.confidence = conf * (at_border ? 0.85 : 1.0) * occluded;
      for (const auto& h : hull) det.outline_px.emplace_back(h.x, h.y);
      out.push_back(det);
    } else {
      // A plain box: the hull centre, at the box-top height.
      const auto p = cam.pixel_to_world(hc, z);
      if (!p) continue;
      Detection det;
      det.role = role;
      det.label = label_of(d);
      det.point = kPointCenter;
      det.uv_px = hc;
      det.p_W = p->head<2>();
      det.z_m = z;
      det.confidence = std::clamp(solidity, 0.0, 1.0);
      for (const auto& h : hull) det.outline_px.emplace_back(h.x, h.y);
      out.push_back(det);
    }
  }
}

// ---------------- tripods ----------------

// Whether the pixel nearest q is set in the mask (false outside it).
bool in_mask(const cv::Mat& mask, const Vector2d& q) {
  const int c = static_cast<int>(std::lround(q.x())), r = static_cast<int>(std::lround(q.y()));
  return c >= 0 && r >= 0 && c < mask.cols && r < mask.rows && mask.at<uchar>(r, c) != 0;
}

// Share of the samples on the segment a -> b that fall in the mask.
double segment_score(const cv::Mat& mask, const Vector2d& a, const Vector2d& b) {
  const int n = std::max(6, static_cast<int>((b - a).norm() / 2.0));
  int hit = 0;
  for (int i = 1; i <= n; ++i) hit += in_mask(mask, a + (b - a) * (static_cast<double>(i) / (n + 1))) ? 1 : 0;
  return static_cast<double>(hit) / n;
}

bool circumcircle(const Vector2d& a, const Vector2d& b, const Vector2d& c, Vector2d& centre, double& radius) {
  const double d = 2.0 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  if (std::abs(d) < 1e-9) return false;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  centre = Vector2d((a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d,
                    (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d);
  radius = (a - centre).norm();
  return true;
}

struct TripodFit {
  double score = -1;
  Vector2d p_W{0, 0};
  double hub_m = 0;
  std::vector<int> feet;              // indices into the tips
  std::optional<Vector2d> hidden_px;  // a two-feet fit: where the third foot shows (its leg hidden or short)
};

double segment_distance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// A stand hypothesis drawn as the photo shows it, to see how well it explains the red
// pixels around its hub: a leg of width w from each foot's pixel to the hub's pixel, the
// hub a disc of radius hub_r, and the mast a strip of half-width mast_half from the hub's
// pixel to its top's, hiding what lies under it. A leg that points from the hub toward the
// nadir (the third foot shows between the hub and the other two legs) leaves no hull tip;
// it shows only as red that the other legs do not explain, and its end is the foot.
struct StandView {
  const cv::Mat* score_mask = nullptr;  // the dilated red mask
  Vector2d hub{0, 0}, top{0, 0};        // pixels
  double w = 5, hub_r = 5, mast_half = 5;

  bool hidden(const Vector2d& q) const { return (q - hub).norm() <= hub_r || segment_distance(q, hub, top) <= mast_half; }
  // The leg's centre samples (1 px apart) that are neither red nor hidden, as an area (x w).
  double missing(const Vector2d& foot) const {
    const double len = (hub - foot).norm();
    int miss = 0;
    for (double t = 0; t < len; t += 1.0) {
      const Vector2d q = foot + (hub - foot) * (t / len);
      if (!in_mask(*score_mask, q) && !hidden(q)) ++miss;
    }
    return miss * w;
  }
  // Whether the leg from foot covers q (its half width and 1.5 px); the leg's bounding box
  // first, since callers ask for thousands of pixels (another stand in the component).
  bool on_leg(const Vector2d& q, const Vector2d& foot) const {
    const double half = 0.5 * w + 1.5;
    if (q.x() < std::min(foot.x(), hub.x()) - half || q.x() > std::max(foot.x(), hub.x()) + half ||
        q.y() < std::min(foot.y(), hub.y()) - half || q.y() > std::max(foot.y(), hub.y()) + half)
      return false;
    return segment_distance(q, foot, hub) <= half;
  }
  // The pixels of px that no leg from feet, nor the hub or the mast, explains.
  std::vector<Vector2d> unexplained(const std::vector<Vector2d>& px, const std::vector<Vector2d>& feet) const {
    std::vector<Vector2d> out;
    for (const auto& q : px) {
      bool ok = hidden(q);
      for (std::size_t k = 0; !ok && k < feet.size(); ++k) ok = on_leg(q, feet[k]);
      if (!ok) out.push_back(q);
    }
    return out;
  }
};

// The mask's run across a line at q (unit normal n): how far it reaches to either side,
// each at most 15 px.
std::pair<double, double> run_across(const cv::Mat& mask, const Vector2d& q, const Vector2d& n) {
  double lo = 0, hi = 0;
  while (lo < 15 && in_mask(mask, q - (lo + 0.5) * n)) lo += 0.5;
  while (hi < 15 && in_mask(mask, q + (hi + 0.5) * n)) hi += 0.5;
  return {lo, hi};
}

// A leg's centre line: a point on it and the unit direction from the foot to the hub.
struct LegLine {
  Vector2d p, d;
};

// The leg from a foot end's pixel: the direction in which the mask runs farthest from it
// (up to reach_px; gaps of up to 3 px bridged, e.g. a cable across), then a line through
// the centres of the runs across it on the stretch clear of the foot's end and the hub.
std::optional<LegLine> leg_line(const cv::Mat& mask, const Vector2d& foot, double reach_px) {
  double best_phi = 0, best_run = 0;
  for (int k = 0; k < 720; ++k) {
    const double phi = k * kPi / 360.0;
    const Vector2d dir(std::cos(phi), std::sin(phi));
    double run = 0;
    for (double t = 1.0, miss = 0; t <= reach_px && miss < 4; t += 1.0)
      if (in_mask(mask, foot + t * dir)) {
        run = t;
        miss = 0;
      } else {
        ++miss;
      }
    if (run > best_run) {
      best_run = run;
      best_phi = phi;
    }
  }
  if (best_run < 12.0) return std::nullopt;
  const Vector2d ax(std::cos(best_phi), std::sin(best_phi)), n(-ax.y(), ax.x());
  std::vector<cv::Point2f> centres;
  for (double t = 0.1 * best_run; t <= 0.7 * best_run; t += 1.0) {
    const Vector2d q = foot + t * ax;
    if (!in_mask(mask, q)) continue;
    const auto [lo, hi] = run_across(mask, q, n);
    if (lo >= 15 || hi >= 15) continue;  // another leg or the hub alongside
    const Vector2d c = q + 0.5 * (hi - lo) * n;
    centres.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
  }
  if (centres.size() < 6) return std::nullopt;
  cv::Vec4f l;
  cv::fitLine(centres, l, cv::DIST_HUBER, 0, 0.01, 0.01);
  LegLine line{Vector2d(l[2], l[3]), Vector2d(l[0], l[1])};
  if (line.d.dot(ax) < 0) line.d = -line.d;
  return line;
}

// A leg's widths in pixels: the runs across it at stations on its middle stretch.
std::vector<double> leg_widths(const cv::Mat& mask, const Vector2d& foot, const Vector2d& hub) {
  const Vector2d leg = hub - foot;
  const double len = leg.norm();
  std::vector<double> ws;
  if (len < 4.0) return ws;
  const Vector2d n(-leg.y() / len, leg.x() / len);
  for (double t = 0.3; t <= 0.71; t += 0.1) {
    const Vector2d q = foot + t * leg;
    if (!in_mask(mask, q)) continue;
    const auto [lo, hi] = run_across(mask, q, n);
    ws.push_back(lo + hi + 0.5);
  }
  return ws;
}

// Where leg lines meet (least squares); nothing with fewer than two lines ahead of their
// feet toward `guess`, or with nearly parallel ones.
std::optional<Vector2d> lines_meet(const std::vector<const LegLine*>& lines, const Vector2d& guess) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  std::vector<Vector2d> dirs;
  for (const LegLine* l : lines) {
    if (!l || (guess - l->p).dot(l->d) <= 0) continue;
    const Vector2d nrm(-l->d.y(), l->d.x());
    A += nrm * nrm.transpose();
    rhs += nrm * nrm.dot(l->p);
    dirs.push_back(l->d);
  }
  double sin_max = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i)
    for (std::size_t j = i + 1; j < dirs.size(); ++j)
      sin_max = std::max(sin_max, std::abs(dirs[i].x() * dirs[j].y() - dirs[i].y() * dirs[j].x()));
  if (sin_max < 0.17) return std::nullopt;
  return Vector2d(A.ldlt().solve(rhs));
}

// A foot end as the photo shows it: its pixel, its point on the floor, and its leg's line.
struct FootTip {
  Vector2d px, W;
  std::optional<LegLine> leg;
};

// The foot ends of a tripod component: clusters of neighbouring hull vertices (a square leg
// end gives two), each moved onto its leg's centre line (a hull tip that is one corner of
// a leg's flat end is half a leg off it); tips cut by the photo's edge are not foot ends.
std::vector<FootTip> foot_tips(const cv::Mat& mask, const std::vector<cv::Point>& hull, const PinholeCamera& cam, double mpp) {
  const double cluster_px = 2.5 * 0.025 / mpp + 2.0;
  std::vector<std::vector<Vector2d>> clusters;
  for (const auto& h : hull) {
    const Vector2d p(h.x, h.y);
    if (!clusters.empty() && (clusters.back().front() - p).norm() <= cluster_px)
      clusters.back().push_back(p);
    else
      clusters.push_back({p});
  }
  if (clusters.size() > 1 && (clusters.front().front() - clusters.back().back()).norm() <= cluster_px &&
      (clusters.front().front() - clusters.back().front()).norm() <= cluster_px) {
    clusters.front().insert(clusters.front().end(), clusters.back().begin(), clusters.back().end());
    clusters.pop_back();
  }
  std::vector<FootTip> tips;
  for (const auto& cl : clusters) {
    Vector2d m(0, 0);
    for (const auto& p : cl) m += p;
    m /= static_cast<double>(cl.size());
    if (!cam.in_image(m, 2.0)) continue;  // cut by the photo's edge: not a foot end
    const auto w = cam.pixel_to_world(m, 0.0);
    if (!w) continue;
    FootTip t{m, w->head<2>(), std::nullopt};
    if (const auto line = leg_line(mask, m, 0.7 / mpp)) {
      const Vector2d on = line->p + (m - line->p).dot(line->d) * line->d;
      const auto w_on = cam.pixel_to_world(on, 0.0);
      if ((on - m).norm() <= 0.03 / mpp && w_on) t = {on, w_on->head<2>(), line};  // else not this tip's leg
    }
    tips.push_back(t);
  }
  // Two tips on one leg line close together are the corners of one flat foot end (split
  // by the hull): the end is the one farther from the hub.
  std::vector<bool> drop(tips.size(), false);
  for (std::size_t i = 0; i < tips.size(); ++i)
    for (std::size_t j = 0; j < tips.size(); ++j) {
      if (i == j || drop[i] || drop[j] || !tips[i].leg || !tips[j].leg) continue;
      if (tips[i].leg->d.dot(tips[j].leg->d) < 0.995 || (tips[i].px - tips[j].px).norm() > 0.05 / mpp) continue;
      if ((tips[j].px - tips[i].px).dot(tips[i].leg->d) > 0) drop[j] = true;  // j lies toward the hub from i
    }
  std::vector<FootTip> kept;
  for (std::size_t i = 0; i < tips.size(); ++i)
    if (!drop[i]) kept.push_back(tips[i]);
  return kept;
}

// A measured point with its 2-D covariance, e.g. the mast top's back-projection.
struct Anchor {
  Vector2d p{0, 0};
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  // Squared Mahalanobis distance of x, allowing for a slack of 2 cm in x itself.
  double chi2(const Vector2d& x) const {
    const Eigen::Matrix2d c = cov + Eigen::Matrix2d::Identity() * (0.02 * 0.02);
    return (x - p).dot(c.inverse() * (x - p));
  }
};
constexpr double kAnchorChi2 = 9.0;  // 3 sigma

// Covariance with sigma `along` in the unit direction e and `across` normal to it.
Eigen::Matrix2d directed_cov(const Vector2d& e, double along, double across) {
  const Vector2d n(-e.y(), e.x());
  return along * along * e * e.transpose() + across * across * n * n.transpose();
}

// Horizontal unit direction from below the camera to p (the direction in which a height
// error moves a back-projected point).
Vector2d radial_dir(const PinholeCamera& cam, const Vector2d& p) {
  const Vector2d d = p - cam.centre_W().head<2>();
  return d.norm() > 1e-6 ? Vector2d(d.normalized()) : Vector2d(1, 0);
}

// Information-weighted mean of two estimates.
Vector2d fuse(const Anchor& a, const Anchor& b) {
  const Eigen::Matrix2d ia = a.cov.inverse(), ib = b.cov.inverse();
  return (ia + ib).inverse() * (ia * a.p + ib * b.p);
}

// The feet fit as an estimate: three feet fix the point (about 1.5 cm); two feet and the
// hub leave it open along the hub's line of sight (the bisector of the two feet is nearly
// that line when the third foot hides under the mast).
Anchor feet_anchor(const PinholeCamera& cam, const TripodFit& fit) {
  Anchor a;
  a.p = fit.p_W;
  a.cov = fit.feet.size() >= 3 ? Eigen::Matrix2d(Eigen::Matrix2d::Identity() * (0.015 * 0.015))
                               : directed_cov(radial_dir(cam, fit.p_W), 0.07, 0.015);
  return a;
}

// The mast's top: a dark cap (what the mast holds) of radius P.mast_top_radius_m at the
// mast height P.mast_height_m, right above the obstacle point. Searched within
// P.mast_top_search_m (in the point's terms) of where it shows for the point c0; its centre
// back-projected at the mast height is the point. The core of the dark region (pixels at
// least half a cap radius from its edge) gives the centre, so that a cable or marking
// touching the cap does not pull it. A mast-height error dH moves the point along the line
// of sight by r * dH / (Hc - H) (r: horizontal distance from below the camera, Hc: camera
// height, H: mast height; 1.5 m out, 4 m camera, 1.8 m mast: 0.7 cm per cm), which the
// covariance carries. Nothing when the cap is (partly) outside the photo or not found.
std::optional<Anchor> mast_top_point(const cv::Mat& hsv, const PinholeCamera& cam, const Vector2d& c0,
                                     const DetectorParams& P) {
  const double H = P.mast_height_m, Hc = cam.centre_W().z();
  if (H <= 0.0 || H >= Hc - 0.1) return std::nullopt;
  const auto u0 = cam.project(Vector3d(c0.x(), c0.y(), H));
  if (!u0) return std::nullopt;
  const double mpp = local_mpp(cam, *u0, H);
  const double r_px = P.mast_top_radius_m / mpp, search_px = P.mast_top_search_m / mpp;
  if (r_px < 3.0 || !cam.in_image(*u0, 1.2 * r_px)) return std::nullopt;
  const int half = static_cast<int>(std::ceil(search_px + 1.5 * r_px));
  const cv::Rect roi = cv::Rect(static_cast<int>(std::lround(u0->x())) - half, static_cast<int>(std::lround(u0->y())) - half,
                                2 * half + 1, 2 * half + 1) &
                       cv::Rect(0, 0, hsv.cols, hsv.rows);
  if (roi.area() < 16) return std::nullopt;
  cv::Mat v;
  cv::extractChannel(hsv(roi), v, 2);
  int hist[256] = {0};
  for (int r = 0; r < v.rows; ++r)
    for (int c = 0; c < v.cols; ++c) ++hist[v.at<uchar>(r, c)];
  const int med = histogram_median(hist, 256, roi.area());
  cv::Mat dark, dist;
  cv::threshold(v, dark, P.mast_top_dark_ratio * med, 255, cv::THRESH_BINARY_INV);
  cv::distanceTransform(dark, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);  // exact: the roundness test below squares its error
  cv::Mat core = dist >= 0.5 * r_px;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(core, labels, stats, centroids, 8, CV_32S);
  const double core_area = kPi * 0.25 * r_px * r_px;
  std::optional<Vector2d> best;
  double best_d = search_px + 0.5 * r_px;
  for (int k = 1; k < n; ++k) {
    const double area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < 0.3 * core_area || area > 2.5 * core_area) continue;
    double max_dist = 0;
    cv::minMaxLoc(dist, nullptr, &max_dist, nullptr, nullptr, labels == k);
    if (max_dist < 0.7 * r_px || max_dist > 1.4 * r_px) continue;  // not a cap of the expected size
    // Round: a disc's core is the disc shrunk by the core margin; more is a dark region
    // merged with it (a shaded box side), whose centroid would be off.
    const double disc_core = kPi * std::pow(std::max(1.0, max_dist - 0.5 * r_px), 2.0);
    if (area > 1.5 * disc_core || area < 0.5 * disc_core) continue;
    const Vector2d c(centroids.at<double>(k, 0) + roi.x, centroids.at<double>(k, 1) + roi.y);
    const double d = (c - *u0).norm();
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (!best) return std::nullopt;
  const auto p = cam.pixel_to_world(*best, H);
  if (!p) return std::nullopt;
  Anchor a;
  a.p = p->head<2>();
  const double r = (a.p - cam.centre_W().head<2>()).norm();
  const double along = std::hypot(r * P.mast_height_sigma_m / (Hc - H), mpp), across = mpp;
  a.cov = directed_cov(radial_dir(cam, a.p), along, across);
  return a;
}

void detect_tripods(const cv::Mat& hsv, MaskCache& masks, const PinholeCamera& cam, const ObjectDescription& d, const std::string& role,
                    const DetectorParams& P, std::vector<Detection>& out) {
  const std::string color = d.color.empty() ? "red" : d.color;
  const cv::Mat& raw = masks.get(color);
  cv::Mat mask, score_mask;
  cv::morphologyEx(raw, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::dilate(mask, score_mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  const double mpp_c = centre_mpp(cam, 0.0);
  // Group pieces that an occluder (the mast, a cable) cut apart.
  const int gap_px = std::max(3, static_cast<int>(std::lround(P.group_gap_m / mpp_c)));
  cv::Mat grouped;
  cv::dilate(mask, grouped, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(gap_px + 1, gap_px + 1)));
  for (const Blob& blob : blobs_of(grouped, 0.2 / mpp_c)) {
    const cv::Mat inside = mask(blob.bb) & blob.roi;
    const cv::Moments mo = cv::moments(inside, true);
    if (mo.m00 <= 0) continue;
    const Vector2d cc(mo.m10 / mo.m00 + blob.bb.x, mo.m01 / mo.m00 + blob.bb.y);
    const double mpp = local_mpp(cam, cc, 0.0);
    if (mo.m00 * mpp * mpp < P.min_tripod_area_m2) continue;
    std::vector<std::vector<cv::Point>> parts;
    cv::findContours(inside, parts, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, blob.bb.tl());
    std::vector<cv::Point> all;
    for (const auto& c : parts) all.insert(all.end(), c.begin(), c.end());
    if (all.size() < 3) continue;
    std::vector<cv::Point> hull;
    cv::convexHull(all, hull);
    std::vector<FootTip> tips = foot_tips(mask, hull, cam, mpp);
    const int nt = static_cast<int>(tips.size());
    std::vector<bool> used(nt, false);
    std::vector<Vector2d> red_px;
    {
      std::vector<cv::Point> nz;
      cv::findNonZero(inside, nz);
      red_px.reserve(nz.size());
      for (const auto& q : nz) red_px.emplace_back(q.x + blob.bb.x, q.y + blob.bb.y);
    }
    // The hub's pixel: where the feet's leg lines meet, if near the guess.
    const auto hub_pixel = [&](const std::vector<int>& feet, const Vector2d& guess) {
      std::vector<const LegLine*> lines;
      for (int f : feet) lines.push_back(tips[f].leg ? &*tips[f].leg : nullptr);
      const auto h = lines_meet(lines, guess);
      return h && (*h - guess).norm() <= 0.15 / mpp ? *h : guess;
    };
    // The fit drawn as the photo shows it (nothing without a hub pixel), and the red
    // pixels around its hub.
    const auto view_of = [&](const TripodFit& fit, std::vector<Vector2d>& near) -> std::optional<StandView> {
      const auto hub = cam.project(Vector3d(fit.p_W.x(), fit.p_W.y(), fit.hub_m));
      if (!hub) return std::nullopt;
      const double Hc = cam.centre_W().z();
      const double top_h = std::min(P.mast_height_m > 0 ? P.mast_height_m : 0.75 * Hc, Hc - 0.2);
      const auto top = cam.project(Vector3d(fit.p_W.x(), fit.p_W.y(), std::max(top_h, fit.hub_m)));
      StandView v;
      v.score_mask = &score_mask;
      v.hub = hub_pixel(fit.feet, *hub);
      v.top = top ? Vector2d(*top + (v.hub - *hub)) : v.hub;
      std::vector<double> ws;
      for (int f : fit.feet) {
        const auto w = leg_widths(mask, tips[f].px, v.hub);
        ws.insert(ws.end(), w.begin(), w.end());
      }
      const double mpp_hub = local_mpp(cam, *hub, fit.hub_m);
      if (ws.empty()) {
        v.w = 0.025 / mpp_hub;
      } else {
        std::nth_element(ws.begin(), ws.begin() + ws.size() / 2, ws.end());
        v.w = ws[ws.size() / 2];
      }
      v.hub_r = P.hub_radius_m / mpp_hub + 1.0;
      v.mast_half = 0.5 * P.mast_width_m / local_mpp(cam, v.top, top_h) + 0.5 * v.w + 1.0;
      near.clear();
      const double reach = 0.5 / mpp;
      for (const auto& q : red_px)
        if ((q - v.hub).squaredNorm() <= reach * reach) near.push_back(q);
      return v;
    };
    // Red around the hub that the fit does not explain (in pixels, legs' missing samples
    // counted by area), and the unexplained pixels alone.
    struct Misfit {
      double total = 0;
      std::size_t unexplained = 0;
    };
    const auto misfit_of = [&](const TripodFit& fit) -> std::optional<Misfit> {
      std::vector<Vector2d> near;
      const auto v = view_of(fit, near);
      if (!v) return std::nullopt;
      std::vector<Vector2d> feet;
      for (int f : fit.feet) feet.push_back(tips[f].px);
      if (fit.hidden_px) feet.push_back(*fit.hidden_px);
      Misfit m;
      m.unexplained = v->unexplained(near, feet).size();
      m.total = static_cast<double>(m.unexplained);
      for (const auto& f : feet) m.total += v->missing(f);
      return m;
    };
    // A "foot" within 8 cm of the hub's pixel is a hull corner of the hub, not a foot.
    const auto foot_at_hub = [&](const std::vector<int>& feet, const Vector2d& hub) {
      return std::any_of(feet.begin(), feet.end(), [&](int f) { return (tips[f].px - hub).norm() * mpp < 0.08; });
    };
    // How well the legs from `feet` reach a hub at height hh above pw (nothing: no hub pixel,
    // or a foot at the hub).
    const auto legs_score = [&](const Vector2d& pw, const std::vector<int>& feet, double hh) -> std::optional<double> {
      const auto hub = cam.project(Vector3d(pw.x(), pw.y(), hh));
      if (!hub || foot_at_hub(feet, *hub)) return std::nullopt;
      double s = 0, smin = 1;
      for (int f : feet) {
        const double q = segment_score(score_mask, tips[f].px, *hub);
        s += q;
        smin = std::min(smin, q);
      }
      return s / feet.size() * (0.5 + 0.5 * smin);
    };
    const auto hub_scan = [&](const Vector2d& pw, const std::vector<int>& feet, double h_lo, double h_hi, double h_step,
                              double& best_h) {
      double best = -1;
      for (double hh = h_lo; hh <= h_hi + 1e-9; hh += h_step) {
        const auto s = legs_score(pw, feet, hh);
        if (!s) continue;
        const double prior = 0.03 * std::abs(hh - P.hub_height_prior_m) / 0.15;
        if (*s - prior > best) {
          best = *s - prior;
          best_h = hh;
        }
      }
      return best;
    };
    const auto gaps_within = [&](const Vector2d& c, const std::vector<Vector2d>& feet, double lo_deg, double hi_deg) {
      std::vector<double> a;
      for (const auto& f : feet) a.push_back(std::atan2(f.y() - c.y(), f.x() - c.x()));
      std::sort(a.begin(), a.end());
      for (std::size_t k = 0; k < a.size(); ++k) {
        const double g = (k + 1 < a.size() ? a[k + 1] - a[k] : a[0] + 2 * kPi - a[k]) * 180.0 / kPi;
        if (g < lo_deg || g > hi_deg) return false;
      }
      return true;
    };
    const auto gaps_ok = [&](const Vector2d& c, const std::vector<Vector2d>& feet) {
      return gaps_within(c, feet, P.foot_gap_min_deg, P.foot_gap_max_deg);
    };
    // The chord between feet a and b: its midpoint, unit normal and length. A centre on its
    // bisector that sees the feet al degrees apart has radius and offset from the midpoint
    // apart(len, al).
    struct Chord {
      Vector2d mid, nrm;
      double len;
    };
    const auto chord_of = [&](int a, int b) {
      const Vector2d ab = tips[b].W - tips[a].W;
      const double len = ab.norm();
      return Chord{0.5 * (tips[a].W + tips[b].W), Vector2d(-ab.y() / len, ab.x() / len), len};
    };
    const auto apart = [](double len, double al_deg) {
      const double half = al_deg * kPi / 360.0;
      return std::pair<double, double>(len / (2.0 * std::sin(half)), len / (2.0 * std::tan(half)));
    };
    // Two feet and the hub leave the centre open along the feet's bisector when the third
    // foot hides under the mast (the bisector is then nearly the line of sight): a ridge of
    // (central angle, hub height) pairs puts the hub on the same pixel, every leg shown
    // (scene 1's second stand: 103° with the hub at 0.50 m to 141° at 0.80 m, 11 cm of
    // centres). The stands' specification (P.stand_*: foot radius, hub height, angles
    // between feet, the hidden foot's included) cuts the ridge; the middle of what is left
    // is the centre, off by at most half of it. (The hub-height prior alone picked an end:
    // 8 cm off.) Nothing changes when no point of the ridge meets the specification.
    const auto ridge_middle = [&](TripodFit& fit, const auto& fits) {
      const int a = fit.feet[0], b = fit.feet[1];
      const Chord ch = chord_of(a, b);
      if (ch.len < 1e-6) return;
      const double sgn = (fit.p_W - ch.mid).dot(ch.nrm) >= 0 ? 1.0 : -1.0;
      std::vector<Vector2d> near;
      const auto view = view_of(fit, near);
      if (!view) return;
      const Vector3d C = cam.centre_W(), ray = cam.ray_W(view->hub);
      if (ray.head<2>().squaredNorm() < 1e-12) return;  // a hub right under the camera: no ridge
      // What the two legs leave unexplained; the third leg must explain it (and be red or
      // hidden along its length).
      const std::vector<Vector2d> rest = view->unexplained(near, {tips[a].px, tips[b].px});
      // How many of them a third leg ending at e explains.
      const auto explained_by = [&](const Vector2d& e) {
        return static_cast<int>(std::count_if(rest.begin(), rest.end(), [&](const Vector2d& q) { return view->on_leg(q, e); }));
      };
      struct Row {
        double off, s, m, perp;
        bool ok;  // still a candidate after the filters so far
        Vector2d hidden;
        double al, rad;
        Vector2d ctr;
      };
      std::vector<Row> rows;
      double top = -1;
      const Vector2d ray_dir = ray.head<2>().normalized();
      for (double al = P.foot_gap_min_deg; al <= P.foot_gap_max_deg + 1e-9; al += 0.5) {
        const auto [rad, off] = apart(ch.len, al);
        const Vector2d ctr = ch.mid + sgn * off * ch.nrm;
        // The hub height that puts the hub where the fit has it (the point of its pixel's
        // ray above ctr), and the legs' score there.
        const double lam = (ctr - C.head<2>()).dot(ray.head<2>()) / ray.head<2>().squaredNorm();
        const double h_at = C.z() + lam * ray.z();
        double s = -1;
        for (double hh = h_at - 0.02; h_at > 0 && hh <= h_at + 0.02 + 1e-9; hh += 0.01)
          if (const auto q = legs_score(ctr, {a, b}, hh)) s = std::max(s, *q);
        const bool h_ok = h_at >= P.stand_hub_height_min_m - 0.005 && h_at <= P.stand_hub_height_max_m + 0.005;
        // How far the centre is from below the hub's pixel ray (the ray is known to a pixel).
        const Vector2d rel = ctr - C.head<2>();
        const double perp = std::abs(rel.x() * ray_dir.y() - rel.y() * ray_dir.x());
        const bool al_ok = al >= P.stand_foot_gap_min_deg - 1e-9 && al <= P.stand_foot_gap_max_deg + 1e-9;
        const bool ok = al_ok && h_ok && rad >= P.stand_foot_radius_min_m && rad <= P.stand_foot_radius_max_m && fits(ctr);
        rows.push_back({off, s, std::numeric_limits<double>::infinity(), perp, ok, Vector2d(0, 0), al, rad, ctr});
        top = std::max(top, s);
      }
      // Rows the specification allows and the legs reach; of these the ones nearest below
      // the hub's ray (all of them where the feet's bisector runs along it), and of those
      // the ones whose third leg explains the red best.
      for (Row& r : rows) r.ok = r.ok && r.s >= top - 0.03;
      double p0 = std::numeric_limits<double>::infinity();
      for (const Row& r : rows)
        if (r.ok) p0 = std::min(p0, r.perp);
      for (Row& r : rows) r.ok = r.ok && r.perp <= p0 + P.stand_ray_tolerance_m;
      // The third foot for the rows left: where the specification allows it (past b,
      // away from a, at gaps to both within the stands' angles), the one that explains
      // most; every 4 degrees, then by 1 degree around the best.
      for (Row& row : rows) {
        if (!row.ok) continue;
        const double al = row.al, rad = row.rad;
        const Vector2d ctr = row.ctr;
        const double th_a = std::atan2(tips[a].W.y() - ctr.y(), tips[a].W.x() - ctr.x());
        const double th_b = std::atan2(tips[b].W.y() - ctr.y(), tips[b].W.x() - ctr.x());
        const double turn = std::remainder(th_b - th_a, 2.0 * kPi) >= 0 ? 1.0 : -1.0;  // a -> b, the short way
        const double g_lo = std::max(P.stand_foot_gap_min_deg, 360.0 - al - P.stand_foot_gap_max_deg);
        const double g_hi = std::min(P.stand_foot_gap_max_deg, 360.0 - al - P.stand_foot_gap_min_deg);
        double best_g = 0;
        const auto try_gap = [&](double g) {
          if (g < g_lo - 1e-9 || g > g_hi + 1e-9) return;
          const double th = th_b + turn * g * kPi / 180.0;
          const Vector2d f3 = ctr + rad * Vector2d(std::cos(th), std::sin(th));
          const auto e = cam.project(Vector3d(f3.x(), f3.y(), 0.0));
          if (!e) return;
          const double m = view->missing(*e) + static_cast<double>(rest.size()) - explained_by(*e);
          if (m < row.m) {
            row.m = m;
            row.hidden = *e;
            best_g = g;
          }
        };
        for (double g = g_lo; g <= g_hi + 1e-9; g += 4.0) try_gap(g);
        row.ok = std::isfinite(row.m);
        if (row.ok) {
          const double g0 = best_g;
          for (double dg = -3.0; dg <= 3.0 + 1e-9; dg += 1.0)
            if (dg != 0.0) try_gap(g0 + dg);
        }
      }
      double m0 = std::numeric_limits<double>::infinity();
      for (const Row& r : rows)
        if (r.ok) m0 = std::min(m0, r.m);
      for (Row& r : rows) r.ok = r.ok && r.m <= m0 + 0.5 * view->w;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Row& r : rows)
        if (r.ok) {
          lo = std::min(lo, r.off);
          hi = std::max(hi, r.off);
        }
      if (lo > hi) return;
      const double mid = 0.5 * (lo + hi);
      const Vector2d ctr = ch.mid + sgn * mid * ch.nrm;
      double hh = fit.hub_m;
      if (hub_scan(ctr, {a, b}, P.hub_height_min_m, P.hub_height_max_m, 0.01, hh) < 0) return;
      fit.p_W = ctr;
      fit.hub_m = hh;
      const Row* nearest = nullptr;
      for (const Row& r : rows)
        if (r.ok && (!nearest || std::abs(r.off - mid) < std::abs(nearest->off - mid))) nearest = &r;
      if (nearest) fit.hidden_px = nearest->hidden;
    };
    // The best feet hypothesis; with an anchor (the mast top's point) only centres consistent
    // with it count.
    const auto search = [&](const std::optional<Anchor>& anchor) {
      const auto fits = [&](const Vector2d& ctr) { return !anchor || anchor->chi2(ctr) <= kAnchorChi2; };
      TripodFit best;
      for (int a = 0; a < nt; ++a)
        for (int b = a + 1; b < nt; ++b)
          for (int c = b + 1; c < nt; ++c) {
            if (used[a] || used[b] || used[c]) continue;
            Vector2d ctr;
            double rad;
            if (!circumcircle(tips[a].W, tips[b].W, tips[c].W, ctr, rad)) continue;
            if (rad < P.foot_radius_min_m || rad > P.foot_radius_max_m) continue;
            if (!gaps_ok(ctr, {tips[a].W, tips[b].W, tips[c].W}) || !fits(ctr)) continue;
            double hh = 0;
            const double s = hub_scan(ctr, {a, b, c}, P.hub_height_min_m, P.hub_height_max_m, 0.02, hh);
            if (s <= best.score) continue;
            // The same test at where the legs' lines meet (the scan's hub is coarse).
            if (const auto guess = cam.project(Vector3d(ctr.x(), ctr.y(), hh)))
              if (foot_at_hub({a, b, c}, hub_pixel({a, b, c}, *guess))) continue;
            best = {s, ctr, hh, {a, b, c}, std::nullopt};
          }
      // Three feet that leave red around the hub unexplained (a leg pointing to the nadir
      // shows no hull tip, and a hull corner of the hub passed for a foot): two feet and
      // that leg may explain it better.
      std::optional<Misfit> best_m;
      if (best.feet.size() == 3) best_m = misfit_of(best);
      const bool three_short = best_m && static_cast<double>(best_m->unexplained) * mpp * mpp > P.stand_unexplained_m2;
      if (best.score < 0.8 || three_short) {
        // Two feet visible (the third hidden): the centre lies on their bisector at the
        // central angle whose hub the legs reach.
        TripodFit pair_best;
        const double chord_min = 2.0 * P.foot_radius_min_m * std::sin(P.foot_gap_min_deg * kPi / 360.0);
        const double chord_max = 2.0 * P.foot_radius_max_m * std::sin(std::min(90.0, P.foot_gap_max_deg / 2.0) * kPi / 180.0);
        // Score of a centre at central angle al on side sgn of the chord a-b; coarse grid, then refined.
        const auto pair_eval = [&](int a, int b, int sgn, double al, double h_lo, double h_hi, double h_step, TripodFit& fit) {
          const Chord ch = chord_of(a, b);
          const auto [rad, off] = apart(ch.len, al);
          if (rad < P.foot_radius_min_m || rad > P.foot_radius_max_m) return;
          const Vector2d ctr = ch.mid + sgn * ch.nrm * off;
          if (!fits(ctr)) return;
          // The third foot is most likely hidden under the mast, i.e. on the floor line from
          // the camera through the centre, on the far side: its gaps must be plausible then.
          const Vector2d away = radial_dir(cam, ctr);
          const bool hidden_ok = gaps_ok(ctr, {tips[a].W, tips[b].W, ctr + rad * away});
          double hh = 0;
          const double sc = hub_scan(ctr, {a, b}, h_lo, h_hi, h_step, hh) * 0.95 - 0.02 * std::abs(al - 120.0) / 20.0 -
                            (hidden_ok ? 0.0 : 0.1);
          if (sc > fit.score) fit = {sc, ctr, hh, {a, b}, std::nullopt};
        };
        struct Coarse {
          double score;
          int a, b, sgn;
          double al;
        };
        std::vector<Coarse> coarse;
        for (int a = 0; a < nt; ++a)
          for (int b = a + 1; b < nt; ++b) {
            if (used[a] || used[b]) continue;
            const double c = (tips[b].W - tips[a].W).norm();
            if (c < chord_min * 0.9 || c > chord_max * 1.1) continue;
            for (int sgn = -1; sgn <= 1; sgn += 2)
              for (double al = P.foot_gap_min_deg; al <= P.foot_gap_max_deg + 1e-9; al += 6.0) {
                TripodFit f;
                pair_eval(a, b, sgn, al, P.hub_height_min_m, P.hub_height_max_m, 0.06, f);
                if (f.score > 0) coarse.push_back({f.score, a, b, sgn, al});
              }
          }
        std::sort(coarse.begin(), coarse.end(), [](const Coarse& x, const Coarse& y) { return x.score > y.score; });
        for (std::size_t k = 0; k < std::min<std::size_t>(4, coarse.size()); ++k) {
          const Coarse& c = coarse[k];
          for (double al = c.al - 5.0; al <= c.al + 5.0 + 1e-9; al += 1.0) {
            if (al < P.foot_gap_min_deg || al > P.foot_gap_max_deg) continue;
            pair_eval(c.a, c.b, c.sgn, al, P.hub_height_min_m, P.hub_height_max_m, 0.02, pair_best);
          }
        }
        if (pair_best.feet.size() == 2) ridge_middle(pair_best, fits);
        if (!three_short) {
          if (pair_best.score > best.score) best = pair_best;
        } else if (pair_best.score >= 0.6) {
          const auto pm = misfit_of(pair_best);
          if (pm && pm->total < best_m->total) best = pair_best;
        }
      }
      return best;
    };
    for (int round = 0; round < 4; ++round) {  // several tripods may touch in the photo
      TripodFit best = search(std::nullopt);
      if (best.score < (round == 0 ? 0.6 : 0.8) || (round > 0 && best.feet.size() < 3)) break;
      // The mast's top, right above the point at the mast height, measures the point too:
      // decisive where the feet leave it open (a hidden foot), a check on three feet.
      if (const std::optional<Anchor> top = mast_top_point(hsv, cam, best.p_W, P)) {
        if (top->chi2(best.p_W) > kAnchorChi2) {
          // The feet disagree with the top: a hull corner taken for a foot, or a hidden foot
          // placed on the wrong side. The best hypothesis consistent with the top, else the top.
          const TripodFit alt = search(top);
          if (alt.score >= 0.6) {
            best = alt;
          } else {
            best.p_W = top->p;
            best.score = std::min(best.score, 0.7);
          }
        }
        if (top->chi2(best.p_W) <= kAnchorChi2) best.p_W = fuse(feet_anchor(cam, best), *top);
      }
      for (int f : best.feet) used[f] = true;
      bool duplicate = false;
      for (const auto& o : out)
        if (o.point == kPointFeetCenter && (o.p_W - best.p_W).norm() < 0.5) duplicate = true;
      if (duplicate) continue;
      const double conf = std::clamp(best.score * (best.feet.size() == 3 ? 1.0 : 0.85), 0.0, 1.0);
      if (conf < P.min_confidence) continue;
      Detection det;
      det.role = role;
      det.label = label_of(d);
      det.point = kPointFeetCenter;
      det.p_W = best.p_W;
      det.z_m = 0.0;
      const auto uv = cam.project(Vector3d(best.p_W.x(), best.p_W.y(), 0.0));
      det.uv_px = uv ? *uv : cc;
      det.confidence = conf;
      for (int f : best.feet) det.outline_px.push_back(tips[f].px);
      if (const auto hub = cam.project(Vector3d(best.p_W.x(), best.p_W.y(), best.hub_m))) det.outline_px.push_back(*hub);
      out.push_back(det);
    }
  }
}

// ---------------- plain blobs ----------------

void detect_blobs(MaskCache& masks, const PinholeCamera& cam, const ObjectDescription& d, const std::string& role,
                  const DetectorParams& P, std::vector<Detection>& out) {
  if (d.color.empty()) throw CommandError("cannot detect '" + describe(d) + "': a plain object needs a colour");
  cv::Mat mask;
  cv::morphologyEx(masks.get(d.color), mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  for (const Blob& blob : blobs_of(mask, 3.0)) {
    const cv::Mat inside = mask(blob.bb) & blob.roi;
    const cv::Moments mo = cv::moments(inside, true);
    if (mo.m00 <= 0) continue;
    const Vector2d c(mo.m10 / mo.m00 + blob.bb.x, mo.m01 / mo.m00 + blob.bb.y);
    const double mpp = local_mpp(cam, c, P.object_height_m);
    const double area = mo.m00 * mpp * mpp;
    if (area < P.min_blob_area_m2) continue;
    const auto p = cam.pixel_to_world(c, P.object_height_m);
    if (!p) continue;
    const double fill = mo.m00 / static_cast<double>(blob.bb.area());
    Detection det;
    det.role = role;
    det.label = label_of(d);
    det.point = kPointCenter;
    det.uv_px = c;
    det.p_W = p->head<2>();
    det.z_m = P.object_height_m;
    det.confidence = std::clamp(0.4 + fill * 0.6, 0.0, 1.0);
    if (det.confidence >= P.min_confidence) out.push_back(det);
  }
}

}  // namespace

cv::Mat load_image(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ImageError(path + ": cannot open image file");
  f.seekg(0, std::ios::end);
  if (f.tellg() <= 0) throw ImageError(path + ": image file is empty");
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw ImageError(path + ": not a readable image (corrupt or unknown format)");
  return img;
}

std::vector<Detection> detect(const cv::Mat& bgr, const PinholeCamera& cam, const TaskSpec& task,
                              const DetectorParams& params) {
  if (bgr.empty()) throw ImageError("image is empty");
  if (bgr.type() != CV_8UC3) throw ImageError("image must be 8-bit, 3-channel BGR (got type " + std::to_string(bgr.type()) + ")");
  if (bgr.cols != cam.width() || bgr.rows != cam.height())
    throw ImageError("image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " px but the camera is " +
                     std::to_string(cam.width()) + "x" + std::to_string(cam.height()) + " px");
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  MaskCache masks(hsv);
  std::vector<Detection> out;
  const auto run = [&](const ObjectDescription& d, const std::string& role) {
    if (!d.color.empty() && !is_color_name(d.color)) throw CommandError("unknown colour '" + d.color + "' in '" + describe(d) + "'");
    if (d.point == kPointXCenter)
      detect_marked_boxes(hsv, masks, cam, d, role, params, out);
    else if (d.point == kPointFeetCenter)
      detect_tripods(hsv, masks, cam, d, role, params, out);
    else if (d.point == kPointCenter && (d.object == "box" || d.object == "object"))
      detect_marked_boxes(hsv, masks, cam, d, role, params, out);  // a box's hull centre
    else if (d.point == kPointCenter)
      detect_blobs(masks, cam, d, role, params, out);
    else
      throw CommandError("no detection method for the point '" + d.point + "' of '" + describe(d) + "'");
  };
  for (const auto& d : task.targets) run(d, "target");
  for (const auto& d : task.obstacles) run(d, "obstacle");
  return out;
}

cv::Mat annotate(const cv::Mat& bgr, const std::vector<Detection>& dets) {
  if (bgr.empty()) throw ImageError("image is empty");
  cv::Mat img = bgr.clone();
  for (const auto& d : dets) {
    const bool target = d.role == "target";
    const cv::Scalar col = target ? cv::Scalar(255, 80, 0) : cv::Scalar(255, 0, 255);
    std::vector<cv::Point> poly;
    for (const auto& p : d.outline_px) poly.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    if (target && poly.size() >= 3) cv::polylines(img, poly, true, col, 2, cv::LINE_AA);
    if (!target)
      for (const auto& p : poly) cv::circle(img, p, 6, col, 2, cv::LINE_AA);
    const cv::Point c(static_cast<int>(std::lround(d.uv_px.x())), static_cast<int>(std::lround(d.uv_px.y())));
    cv::drawMarker(img, c, col, target ? cv::MARKER_CROSS : cv::MARKER_TILTED_CROSS, 22, 2, cv::LINE_AA);
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(2);
    s << (target ? "T " : "O ") << "(" << d.p_W.x() << ", " << d.p_W.y() << ") " << d.confidence;
    cv::putText(img, s.str(), c + cv::Point(12, -10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(img, s.str(), c + cv::Point(12, -10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace vlrr::perception
