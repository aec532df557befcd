// Colour names shared by the renderer (albedo) and the detector (HSV ranges).
//
// HSV is OpenCV's 8-bit convention: H in [0, 180), S and V in [0, 255]. A colour may
// need two hue intervals (red wraps around 0).
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vlrr::perception {

struct HsvRange {
  int h_lo = 0, h_hi = 179;  // inclusive
  int s_lo = 0, s_hi = 255;
  int v_lo = 0, v_hi = 255;
};

// Known colour names, lower case ("yellow", "red", "blue", "green", "orange", "white",
// "black", "purple", "grey"; "gray" and "violet" are aliases).
const std::vector<std::string>& color_names();
bool is_color_name(const std::string& name);
// Canonical name for an alias ("gray" -> "grey"); the input if unknown.
std::string canonical_color(const std::string& name);
// HSV intervals of a colour; throws std::invalid_argument for an unknown name.
std::vector<HsvRange> hsv_ranges(const std::string& name);
// The hues (inclusive) that the median pixel of an object of the colour has, where that is
// narrower than the pixel ranges: a neighbouring colour's clipped highlights fall inside
// the pixel range (an overexposed orange box reads as yellow pixel by pixel), not its
// median. Nothing: no such test. Throws std::invalid_argument for an unknown name.
std::optional<std::pair<int, int>> median_hue_range(const std::string& name);
// A typical albedo of the colour (BGR, 0..255) for rendering; throws for unknown names.
cv::Scalar color_bgr(const std::string& name);

// Binary mask (CV_8U, 255 inside) of the pixels of an HSV image inside a colour's ranges.
void color_mask(const cv::Mat& hsv, const std::string& name, cv::Mat& mask);

}  // namespace vlrr::perception
