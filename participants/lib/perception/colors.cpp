#include "participants/lib/perception/colors.hpp"

#include <opencv2/core.hpp>

#include <stdexcept>

namespace vlrr::perception {

namespace {
struct ColorDef {
  const char* name;
  cv::Scalar bgr;
  std::vector<HsvRange> ranges;
  int median_h_lo = -1, median_h_hi = -1;  // see median_hue_range(); -1: no test
};

const std::vector<ColorDef>& table() {
  static const std::vector<ColorDef> t = {
      // name, albedo BGR, HSV ranges {h_lo, h_hi, s_lo, s_hi, v_lo, v_hi}
      // Yellow's albedo has hue 25.6; orange's (13.6) moves up to 21 where a highlight clips
      // its red channel, inside yellow's pixel range; a yellow box's median is 25-30 (renders).
      {"yellow", cv::Scalar(30, 205, 235), {{19, 40, 125, 255, 50, 255}}, 23, 40},
      {"red", cv::Scalar(45, 35, 200), {{0, 6, 100, 255, 45, 255}, {166, 179, 100, 255, 45, 255}}},
      {"orange", cv::Scalar(20, 120, 240), {{8, 17, 110, 255, 60, 255}}},
      {"green", cv::Scalar(60, 160, 50), {{40, 85, 80, 255, 40, 255}}},
      {"blue", cv::Scalar(200, 110, 30), {{95, 130, 90, 255, 40, 255}}},
      {"purple", cv::Scalar(150, 50, 120), {{131, 162, 80, 255, 40, 255}}},
      {"white", cv::Scalar(235, 238, 240), {{0, 179, 0, 40, 200, 255}}},
      {"black", cv::Scalar(28, 28, 30), {{0, 179, 0, 255, 0, 60}}},
      {"grey", cv::Scalar(128, 128, 128), {{0, 179, 0, 40, 70, 190}}},
  };
  return t;
}

const ColorDef& find(const std::string& name) {
  const std::string c = canonical_color(name);
  for (const auto& d : table())
    if (c == d.name) return d;
  std::string known;
  for (const auto& d : table()) known += (known.empty() ? "" : ", ") + std::string(d.name);
  throw std::invalid_argument("unknown colour '" + name + "' (known: " + known + ")");
}
}  // namespace

const std::vector<std::string>& color_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& d : table()) n.emplace_back(d.name);
    return n;
  }();
  return names;
}

std::string canonical_color(const std::string& name) {
  if (name == "gray") return "grey";
  if (name == "violet") return "purple";
  return name;
}

bool is_color_name(const std::string& name) {
  const std::string c = canonical_color(name);
  for (const auto& d : table())
    if (c == d.name) return true;
  return false;
}

std::vector<HsvRange> hsv_ranges(const std::string& name) { return find(name).ranges; }
cv::Scalar color_bgr(const std::string& name) { return find(name).bgr; }

std::optional<std::pair<int, int>> median_hue_range(const std::string& name) {
  const ColorDef& d = find(name);
  if (d.median_h_lo < 0) return std::nullopt;
  return std::make_pair(d.median_h_lo, d.median_h_hi);
}

void color_mask(const cv::Mat& hsv, const std::string& name, cv::Mat& mask) {
  const auto& ranges = find(name).ranges;
  cv::Mat part;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const auto& r = ranges[i];
    cv::inRange(hsv, cv::Scalar(r.h_lo, r.s_lo, r.v_lo), cv::Scalar(r.h_hi, r.s_hi, r.v_hi), i == 0 ? mask : part);
    if (i > 0) cv::bitwise_or(mask, part, mask);
  }
}

}  // namespace vlrr::perception
