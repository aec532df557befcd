#include "participants/lib/perception/vlm.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <map>
#include <regex>

namespace vlrr::perception {

namespace {

bool parse_number(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}

// Attributes name="value" of one tag.
std::map<std::string, std::string> attributes(const std::string& tag) {
  static const std::regex attr(R"re(([A-Za-z_][A-Za-z0-9_]*)\s*=\s*"([^"]*)")re");
  std::map<std::string, std::string> out;
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attr); it != std::sregex_iterator(); ++it)
    out[(*it)[1].str()] = (*it)[2].str();
  return out;
}

VlmReply fail(const std::string& msg) {
  VlmReply r;
  r.error = msg;
  return r;
}

}  // namespace

VlmReply parse_molmo_reply(const std::string& text, int w, int h) {
  if (w <= 0 || h <= 0) return fail("image size must be positive");
  static const std::regex tag(R"re(<(points?)\b([^>]*)>([\s\S]*?)</\1\s*>)re", std::regex::icase);
  VlmReply r;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::string kind = (*it)[1].str();
    auto a = attributes((*it)[2].str());
    std::string label = (*it)[3].str();
    if (label.empty() && a.count("alt")) label = a["alt"];
    const auto add = [&](const std::string& kx, const std::string& ky) -> bool {
      double x = 0, y = 0;
      if (!a.count(kx) || !a.count(ky)) return false;
      if (!parse_number(a[kx], x) || !parse_number(a[ky], y)) {
        r.error = "Molmo reply: " + kx + "/" + ky + " are not numbers ('" + a[kx] + "', '" + a[ky] + "')";
        return false;
      }
      if (x < 0 || x > 100 || y < 0 || y > 100) {
        r.error = "Molmo reply: point (" + a[kx] + ", " + a[ky] + ") is outside 0..100 percent";
        return false;
      }
      r.points.push_back({Eigen::Vector2d(x / 100.0 * w - 0.5, y / 100.0 * h - 0.5), label});
      return true;
    };
    if (kind == "point" || kind == "POINT") {
      if (!add("x", "y")) {
        if (r.error.empty()) r.error = "Molmo reply: <point> without x and y";
        return fail(r.error);
      }
    } else {
      int n = 0;
      for (int i = 1; i < 1000; ++i) {
        const std::string kx = "x" + std::to_string(i), ky = "y" + std::to_string(i);
        if (!a.count(kx) && !a.count(ky)) break;
        if (!add(kx, ky)) {
          if (r.error.empty()) r.error = "Molmo reply: <points> has " + kx + " without " + ky + " or the reverse";
          return fail(r.error);
        }
        ++n;
      }
      if (n == 0) return fail("Molmo reply: <points> without x1, y1");
    }
  }
  if (r.points.empty()) return fail("Molmo reply holds no <point> or <points> tag: '" + text.substr(0, 120) + "'");
  return r;
}

VlmReply parse_qwen_reply(const std::string& text, int w, int h, int seen_w, int seen_h) {
  if (w <= 0 || h <= 0) return fail("image size must be positive");
  const double sx = seen_w > 0 ? static_cast<double>(w) / seen_w : 1.0;
  const double sy = seen_h > 0 ? static_cast<double>(h) / seen_h : 1.0;
  nlohmann::json j;
  try {
    j = extract_json(text);
  } catch (const LlmError& e) {
    return fail(std::string("Qwen reply: ") + e.what());
  }
  if (j.is_object()) j = nlohmann::json::array({j});
  if (!j.is_array()) return fail("Qwen reply: expected a JSON list of {point_2d|bbox_2d, label}");
  VlmReply r;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    const std::string at = "Qwen reply [" + std::to_string(i) + "]";
    if (!e.is_object()) return fail(at + ": not an object");
    std::string label = e.contains("label") && e["label"].is_string() ? e["label"].get<std::string>() : "";
    const auto numbers = [&](const char* key, std::size_t n, std::vector<double>& v) -> std::string {
      const auto& a = e[key];
      if (!a.is_array() || a.size() != n) return at + ": " + key + " must be a list of " + std::to_string(n) + " numbers";
      for (const auto& x : a) {
        if (!x.is_number()) return at + ": " + key + " must hold numbers";
        v.push_back(x.get<double>());
        if (!std::isfinite(v.back())) return at + ": " + key + " holds a non-finite number";
      }
      return "";
    };
    std::vector<double> v;
    Eigen::Vector2d uv;
    if (e.contains("point_2d")) {
      const std::string err = numbers("point_2d", 2, v);
      if (!err.empty()) return fail(err);
      uv = Eigen::Vector2d(v[0] * sx, v[1] * sy);
    } else if (e.contains("bbox_2d")) {
      const std::string err = numbers("bbox_2d", 4, v);
      if (!err.empty()) return fail(err);
      if (v[2] < v[0] || v[3] < v[1]) return fail(at + ": bbox_2d must be [x1, y1, x2, y2] with x1 <= x2, y1 <= y2");
      uv = Eigen::Vector2d((v[0] + v[2]) / 2.0 * sx, (v[1] + v[3]) / 2.0 * sy);
    } else {
      return fail(at + ": neither point_2d nor bbox_2d");
    }
    if (uv.x() < -0.5 || uv.y() < -0.5 || uv.x() > w + 0.5 || uv.y() > h + 0.5)
      return fail(at + ": point outside the " + std::to_string(w) + "x" + std::to_string(h) + " image");
    r.points.push_back({uv, label});
  }
  if (r.points.empty()) return fail("Qwen reply: empty list (nothing found)");
  return r;
}

VlmReply parse_vlm_reply(const std::string& text, int w, int h) {
  static const std::regex tag(R"re(<points?\b)re", std::regex::icase);
  if (std::regex_search(text, tag)) return parse_molmo_reply(text, w, h);
  return parse_qwen_reply(text, w, h);
}

std::string base64_encode(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string image_data_url(const cv::Mat& bgr, const std::string& format) {
  if (bgr.empty()) throw ImageError("image is empty");
  const bool png = format == "png";
  std::vector<uchar> buf;
  const std::vector<int> params = png ? std::vector<int>{} : std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 92};
  if (!cv::imencode(png ? ".png" : ".jpg", bgr, buf, params)) throw ImageError("cannot encode the image as " + format);
  return std::string("data:image/") + (png ? "png" : "jpeg") + ";base64," +
         base64_encode(std::string(buf.begin(), buf.end()));
}

std::string vlm_prompt(const ObjectDescription& d) {
  const std::string what = (d.color.empty() ? "" : d.color + " ") + (d.object == "tripod" ? "tripod stand" : d.object);
  if (d.point == kPointXCenter) return "Point to the center of the X on each " + what + ".";
  if (d.point == kPointFeetCenter) return "Point to the center of the three legs of each " + what + ".";
  return "Point to each " + what + ".";
}

nlohmann::json build_vlm_request(const LlmConfig& cfg, const std::string& prompt, const std::string& data_url) {
  return nlohmann::json{
      {"model", cfg.model},
      {"temperature", cfg.temperature},
      {"messages",
       {{{"role", "user"},
         {"content",
          {{{"type", "text"}, {"text", prompt}}, {{"type", "image_url"}, {"image_url", {{"url", data_url}}}}}}}}}};
}

std::vector<Detection> detect_with_vlm(const cv::Mat& bgr, const PinholeCamera& cam, const TaskSpec& task,
                                       const LlmConfig& cfg, HttpTransport& http, const DetectorParams& params) {
  if (bgr.empty()) throw ImageError("image is empty");
  const std::string url = image_data_url(bgr);
  std::vector<Detection> out;
  const auto run = [&](const ObjectDescription& d, const std::string& role) {
    const std::string content = chat_content(post_chat(build_vlm_request(cfg, vlm_prompt(d), url), cfg, http));
    const VlmReply r = parse_vlm_reply(content, bgr.cols, bgr.rows);
    if (!r.ok()) throw LlmError(r.error);
    const double z = d.point == kPointXCenter ? params.target_height_m
                     : d.point == kPointFeetCenter ? 0.0 : params.object_height_m;
    for (const auto& p : r.points) {
      const auto w = cam.pixel_to_world(p.uv_px, z);
      if (!w) continue;
      Detection det;
      det.role = role;
      det.label = p.label.empty() ? describe(d) : p.label;
      det.point = d.point;
      det.uv_px = p.uv_px;
      det.p_W = w->head<2>();
      det.z_m = z;
      det.confidence = 0.5;  // VLM points carry no score
      out.push_back(det);
    }
  };
  for (const auto& d : task.targets) run(d, "target");
  for (const auto& d : task.obstacles) run(d, "obstacle");
  return out;
}

}  // namespace vlrr::perception
