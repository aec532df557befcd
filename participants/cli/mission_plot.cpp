// The plots of `vlrr mission run --out`: a top-down trajectory (like the paper's flight-path
// figures: path coloured by speed, true targets with their acceptance circles, detected
// targets, obstacles with their keep-out circles) and a time plot of position, speed and
// motor forces. Drawn with OpenCV, no plotting library.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "participants/cli/mission.hpp"

namespace vlrr::mission {

namespace {

const cv::Scalar kBlack(30, 30, 30), kGrid(225, 225, 225), kWhite(255, 255, 255);

// v with `decimals` digits after the point, then `unit`.
std::string fmt(double v, int decimals, const std::string& unit = "") {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << v << unit;
  return o.str();
}

void dashed_circle(cv::Mat& img, cv::Point c, int radius, const cv::Scalar& color) {
  for (int a = 0; a < 360; a += 20) cv::ellipse(img, c, cv::Size(radius, radius), 0, a, a + 11, color, 2, cv::LINE_AA);
}

// Speed 0 (blue) .. vmax (red).
cv::Scalar speed_color(double v, double vmax) {
  const double s = std::clamp(vmax > 0 ? v / vmax : 0.0, 0.0, 1.0);
  return cv::Scalar(255 * (1 - s), 60 + 80 * (1 - std::abs(2 * s - 1)), 255 * s);
}

struct Series {
  std::vector<double> t, y;
  cv::Scalar color;
  std::string name;
};

void panel(cv::Mat& img, cv::Rect box, const std::string& title, const std::vector<Series>& series, double t_max) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : series)
    for (double v : s.y) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi - lo < 1e-6) hi = lo + 1.0;
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
  const cv::Rect plot(box.x + 70, box.y + 28, box.width - 90, box.height - 58);
  auto X = [&](double t) { return plot.x + static_cast<int>(std::lround(t / t_max * plot.width)); };
  auto Y = [&](double v) { return plot.y + plot.height - static_cast<int>(std::lround((v - lo) / (hi - lo) * plot.height)); };
  cv::rectangle(img, plot, kBlack, 1);
  for (int i = 0; i <= 4; ++i) {
    const double v = lo + (hi - lo) * i / 4.0;
    cv::line(img, {plot.x, Y(v)}, {plot.x + plot.width, Y(v)}, kGrid, 1);
    cv::putText(img, fmt(v, 2), {box.x + 4, Y(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42, kBlack, 1, cv::LINE_AA);
  }
  const double tick = t_max > 20 ? 5.0 : (t_max > 8 ? 2.0 : 1.0);
  for (double t = 0; t <= t_max + 1e-9; t += tick) {
    cv::line(img, {X(t), plot.y}, {X(t), plot.y + plot.height}, kGrid, 1);
    cv::putText(img, fmt(t, 0), {X(t) - 6, plot.y + plot.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.42, kBlack, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, plot, kBlack, 1);
  cv::putText(img, title, {box.x + 70, box.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack, 1, cv::LINE_AA);
  int lx = box.x + box.width - 20;
  for (auto it = series.rbegin(); it != series.rend(); ++it) {
    lx -= 12 + 9 * static_cast<int>(it->name.size()) + 24;
    cv::line(img, {lx, box.y + 15}, {lx + 18, box.y + 15}, it->color, 3);
    cv::putText(img, it->name, {lx + 22, box.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kBlack, 1, cv::LINE_AA);
  }
  for (const auto& s : series) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < s.t.size(); ++i)
      if (s.t[i] >= 0 && s.t[i] <= t_max) pts.emplace_back(X(s.t[i]), Y(s.y[i]));
    if (pts.size() > 1) cv::polylines(img, pts, false, s.color, 2, cv::LINE_AA);
  }
}

}  // namespace

std::vector<std::string> write_plots(const Scene& scene, const MissionResult& r, double vehicle_radius_m,
                                     double keep_out_margin_m, double acceptance_radius_m, const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  // Top-down.
  {
    const double scale = 160.0;  // [px/m]
    const int margin = 70;
    const double w_m = scene.arena.x[1] - scene.arena.x[0], h_m = scene.arena.y[1] - scene.arena.y[0];
    const int W = static_cast<int>(w_m * scale) + 2 * margin, H = static_cast<int>(h_m * scale) + 2 * margin + 40;
    cv::Mat img(H, W, CV_8UC3, kWhite);
    auto P = [&](double x, double y) {
      return cv::Point(margin + static_cast<int>(std::lround((x - scene.arena.x[0]) * scale)),
                       margin + 40 + static_cast<int>(std::lround((scene.arena.y[1] - y) * scale)));
    };
    for (double x = std::ceil(scene.arena.x[0] * 2) / 2; x <= scene.arena.x[1] + 1e-9; x += 0.5) {
      cv::line(img, P(x, scene.arena.y[0]), P(x, scene.arena.y[1]), kGrid, 1);
      cv::putText(img, fmt(x, 1), P(x, scene.arena.y[0]) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.42, kBlack,
                  1, cv::LINE_AA);
    }
    for (double y = std::ceil(scene.arena.y[0] * 2) / 2; y <= scene.arena.y[1] + 1e-9; y += 0.5) {
      cv::line(img, P(scene.arena.x[0], y), P(scene.arena.x[1], y), kGrid, 1);
      cv::putText(img, fmt(y, 1), P(scene.arena.x[0], y) + cv::Point(-42, 5), cv::FONT_HERSHEY_SIMPLEX, 0.42, kBlack,
                  1, cv::LINE_AA);
    }
    cv::rectangle(img, P(scene.arena.x[0], scene.arena.y[1]), P(scene.arena.x[1], scene.arena.y[0]), kBlack, 1);
    for (const auto& o : scene.obstacles) {
      cv::circle(img, P(o.x, o.y), static_cast<int>(o.radius_m * scale), cv::Scalar(80, 80, 220), cv::FILLED, cv::LINE_AA);
      dashed_circle(img, P(o.x, o.y),
                    static_cast<int>(world::keep_out_radius_m(o.obstacle(), vehicle_radius_m, keep_out_margin_m) * scale),
                    cv::Scalar(60, 60, 200));
    }
    for (const auto& o : r.plan_obstacles)
      cv::drawMarker(img, P(o.p_W.x(), o.p_W.y()), cv::Scalar(0, 0, 120), cv::MARKER_TILTED_CROSS, 10, 2);
    for (std::size_t i = 0; i < scene.targets.size(); ++i) {
      const auto& t = scene.targets[i];
      cv::circle(img, P(t.x, t.y), static_cast<int>(acceptance_radius_m * scale), cv::Scalar(60, 160, 60), 1, cv::LINE_AA);
      cv::drawMarker(img, P(t.x, t.y), kBlack, cv::MARKER_TILTED_CROSS, 18, 2);
    }
    for (std::size_t i = 0; i < r.plan_targets.size(); ++i) {
      const auto& t = r.plan_targets[i];
      cv::circle(img, P(t.p_W.x(), t.p_W.y()), 4, cv::Scalar(0, 160, 0), cv::FILLED);
      cv::putText(img, std::to_string(i + 1), P(t.p_W.x(), t.p_W.y()) + cv::Point(10, -10), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                  cv::Scalar(0, 120, 0), 2, cv::LINE_AA);
    }
    double vmax = 0.1;
    for (const auto& s : r.trajectory) vmax = std::max(vmax, s.v_W.norm());
    for (std::size_t i = 1; i < r.trajectory.size(); ++i)
      cv::line(img, P(r.trajectory[i - 1].p_W.x(), r.trajectory[i - 1].p_W.y()),
               P(r.trajectory[i].p_W.x(), r.trajectory[i].p_W.y()), speed_color(r.trajectory[i].v_W.norm(), vmax), 3,
               cv::LINE_AA);
    cv::drawMarker(img, P(scene.start[0], scene.start[1]), kBlack, cv::MARKER_TRIANGLE_UP, 16, 2);
    const std::string title = scene.name + " / " + r.controller + " (" + r.preset + "): flight " +
                              fmt(r.flight_s, 2, " s") + ", min clearance " + fmt(r.min_clearance_m, 3, " m") +
                              ", max speed " + fmt(vmax, 2, " m/s");
    cv::putText(img, title, {12, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack, 1, cv::LINE_AA);
    cv::putText(img, "x [m] right, y [m] up; path blue (slow) to red (fast); dashed: keep-out; X: true targets", {12, 48},
                cv::FONT_HERSHEY_SIMPLEX, 0.42, kBlack, 1, cv::LINE_AA);
    const std::string path = (fs::path(dir) / "trajectory.png").string();
    if (cv::imwrite(path, img)) files.push_back(path);
  }
  // Time plot.
  {
    double t_max = 1.0;
    for (const auto& s : r.trajectory) t_max = std::max(t_max, s.t_s);
    Series x{{}, {}, cv::Scalar(200, 80, 0), "x"}, y{{}, {}, cv::Scalar(0, 150, 0), "y"}, z{{}, {}, cv::Scalar(0, 0, 200), "z"};
    Series v{{}, {}, cv::Scalar(120, 0, 120), "speed"};
    for (const auto& s : r.trajectory) {
      for (Series* se : {&x, &y, &z, &v}) se->t.push_back(s.t_s);
      x.y.push_back(s.p_W.x());
      y.y.push_back(s.p_W.y());
      z.y.push_back(s.p_W.z());
      v.y.push_back(s.v_W.norm());
    }
    std::vector<Series> motors(4);
    const cv::Scalar mc[4] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 150, 0), cv::Scalar(0, 0, 200), cv::Scalar(0, 160, 200)};
    for (int i = 0; i < 4; ++i) {
      motors[static_cast<std::size_t>(i)].color = mc[i];
      motors[static_cast<std::size_t>(i)].name = "u" + std::to_string(i + 1);
    }
    for (const auto& c : r.commands)
      for (int i = 0; i < 4; ++i) {
        motors[static_cast<std::size_t>(i)].t.push_back(c.t_s);
        motors[static_cast<std::size_t>(i)].y.push_back(c.force_N[i]);
      }
    const int W = 1000, h = 250;
    cv::Mat img(3 * h + 30, W, CV_8UC3, kWhite);
    panel(img, cv::Rect(0, 0, W, h), "position [m]", {x, y, z}, t_max);
    panel(img, cv::Rect(0, h, W, h), "speed [m/s]", {v}, t_max);
    panel(img, cv::Rect(0, 2 * h, W, h), "approved motor forces [N]", motors, t_max);
    cv::putText(img, "time since the plan arrived [s]", {W / 2 - 120, 3 * h + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1,
                cv::LINE_AA);
    const std::string path = (fs::path(dir) / "timeplot.png").string();
    if (cv::imwrite(path, img)) files.push_back(path);
  }
  return files;
}

}  // namespace vlrr::mission
