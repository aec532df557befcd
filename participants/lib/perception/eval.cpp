#include "participants/lib/perception/eval.hpp"

#include "participants/lib/perception/command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <sstream>

namespace vlrr::perception {

namespace {

void match_kind(const std::string& kind, const std::vector<Eigen::Vector2d>& gt, const std::vector<const Detection*>& det,
                double radius, SceneEval& out) {
  struct Pair {
    double d;
    std::size_t g, k;
  };
  std::vector<Pair> pairs;
  for (std::size_t g = 0; g < gt.size(); ++g)
    for (std::size_t k = 0; k < det.size(); ++k) {
      const double d = (gt[g] - det[k]->p_W).norm();
      if (d <= radius) pairs.push_back({d, g, k});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> g_to(gt.size(), -1), k_used(det.size(), 0);
  for (const auto& p : pairs)
    if (g_to[p.g] < 0 && !k_used[p.k]) {
      g_to[p.g] = static_cast<int>(p.k);
      k_used[p.k] = 1;
    }
  for (std::size_t g = 0; g < gt.size(); ++g) {
    EvalObject o;
    o.kind = kind;
    o.gt = gt[g];
    if (g_to[g] >= 0) {
      const Detection* d = det[static_cast<std::size_t>(g_to[g])];
      o.detected = d->p_W;
      o.error_m = (gt[g] - d->p_W).norm();
      o.confidence = d->confidence;
    }
    out.objects.push_back(o);
  }
  for (std::size_t k = 0; k < det.size(); ++k)
    if (!k_used[k]) {
      EvalObject o;
      o.kind = kind;
      o.detected = det[k]->p_W;
      o.confidence = det[k]->confidence;
      out.objects.push_back(o);
    }
}

nlohmann::json xy(const std::optional<Eigen::Vector2d>& p) {
  if (!p) return nullptr;
  return nlohmann::json::array({std::round(p->x() * 1e4) / 1e4, std::round(p->y() * 1e4) / 1e4});
}

nlohmann::json rounded(double v, double scale) {
  return std::isfinite(v) ? nlohmann::json(std::round(v * scale) / scale) : nlohmann::json();
}

nlohmann::json scene_json(const SceneEval& s) {
  nlohmann::json js{{"name", s.name}, {"objects", nlohmann::json::array()}};
  for (const auto& o : s.objects)
    js["objects"].push_back({{"kind", o.kind},
                             {"gt", xy(o.gt)},
                             {"detected", xy(o.detected)},
                             {"error_m", o.error_m ? rounded(*o.error_m, 1e4) : nlohmann::json()}});
  js["max_error_m"] = rounded(s.max_error_m, 1e4);
  js["within_25cm"] = s.within_25cm;
  js["latency_ms"] = rounded(s.latency_ms, 100.0);
  return js;
}

// Worse: more objects missed or falsely detected, then the larger error.
bool worse(const SceneEval& a, const SceneEval& b) {
  if (a.missed + a.false_detections != b.missed + b.false_detections)
    return a.missed + a.false_detections > b.missed + b.false_detections;
  return a.max_error_m > b.max_error_m;
}

}  // namespace

SceneEval match_detections(const Scene& scene, const std::vector<Detection>& dets, double radius, double within) {
  SceneEval e;
  e.name = scene.name;
  std::vector<Eigen::Vector2d> gt_t, gt_o;
  for (const auto& t : scene.targets) gt_t.emplace_back(t.x, t.y);
  for (const auto& o : scene.obstacles) gt_o.emplace_back(o.x, o.y);
  std::vector<const Detection*> dt, dob;
  for (const auto& d : dets) (d.role == "target" ? dt : dob).push_back(&d);
  match_kind("target", gt_t, dt, radius, e);
  match_kind("obstacle", gt_o, dob, radius, e);
  int total = 0, good = 0;
  for (const auto& o : e.objects) {
    if (!o.gt) {
      ++e.false_detections;
      continue;
    }
    ++total;
    if (!o.detected) {
      ++e.missed;
      continue;
    }
    e.max_error_m = std::max(e.max_error_m, *o.error_m);
    if (*o.error_m <= within) ++good;
  }
  if (e.missed > 0) e.max_error_m = std::numeric_limits<double>::infinity();
  e.within_25cm = total ? static_cast<double>(good) / total : 0.0;
  return e;
}

SceneEval evaluate_scene(const Scene& scene, const EvalOptions& opt, cv::Mat* image_out,
                         std::vector<Detection>* detections_out) {
  const PinholeCamera cam(camera_from_scene(scene.camera));
  const cv::Mat img = render_scene(scene, cam, opt.render, opt.seed);
  if (image_out) *image_out = img;
  DetectorParams dp = opt.detector;
  if (opt.detector_height_from_scene && !scene.targets.empty()) {
    double h = 0;
    for (const auto& t : scene.targets) h += t.height_m;
    dp.target_height_m = h / static_cast<double>(scene.targets.size());
  }
  if (opt.detector_height_from_scene && !scene.obstacles.empty() && dp.mast_height_m > 0) {
    double h = 0;
    for (const auto& o : scene.obstacles) h += o.height_m;
    dp.mast_height_m = h / static_cast<double>(scene.obstacles.size());
  }
  std::vector<Detection> dets;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const TaskSpec task = interpret_command(scene.command);
    dets = detect(img, cam, task, dp);
  } catch (const std::exception& ex) {
    error = ex.what();
  }
  const auto t1 = std::chrono::steady_clock::now();
  SceneEval e = match_detections(scene, dets, opt.match_radius_m, opt.accurate_within_m);
  e.latency_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  e.error = error;
  if (detections_out) *detections_out = std::move(dets);
  return e;
}

nlohmann::json eval_to_json(const std::vector<SceneEval>& scenes) {
  nlohmann::json out{{"scenes", nlohmann::json::array()}};
  for (const auto& s : scenes) out["scenes"].push_back(scene_json(s));
  return out;
}

std::string eval_table(const std::vector<SceneEval>& scenes) {
  std::ostringstream s;
  char buf[256];
  for (const auto& sc : scenes) {
    s << "scene " << sc.name << "\n";
    std::snprintf(buf, sizeof buf, "  %-12s %16s %16s %9s %6s\n", "object", "ground truth", "detected", "error cm", "conf");
    s << buf;
    int nt = 0, no = 0;
    for (const auto& o : sc.objects) {
      std::string name = o.gt ? (o.kind + " " + std::to_string(o.kind == "target" ? ++nt : ++no)) : ("false " + o.kind);
      std::string gt = o.gt ? "" : "-", det = o.detected ? "" : "missed", err = o.error_m ? "" : "-";
      if (o.gt) {
        std::snprintf(buf, sizeof buf, "(%6.2f, %6.2f)", o.gt->x(), o.gt->y());
        gt = buf;
      }
      if (o.detected) {
        std::snprintf(buf, sizeof buf, "(%6.2f, %6.2f)", o.detected->x(), o.detected->y());
        det = buf;
      }
      if (o.error_m) {
        std::snprintf(buf, sizeof buf, "%.1f", *o.error_m * 100.0);
        err = buf;
      }
      std::snprintf(buf, sizeof buf, "  %-12s %16s %16s %9s %6.2f\n", name.c_str(), gt.c_str(), det.c_str(), err.c_str(),
                    o.confidence);
      s << buf;
    }
    if (std::isfinite(sc.max_error_m))
      std::snprintf(buf, sizeof buf, "  max error %.1f cm, within 25 cm %.0f%%, missed %d, false %d, latency %.1f ms\n",
                    sc.max_error_m * 100.0, sc.within_25cm * 100.0, sc.missed, sc.false_detections, sc.latency_ms);
    else
      std::snprintf(buf, sizeof buf, "  max error - (missed objects), within 25 cm %.0f%%, missed %d, false %d, latency %.1f ms\n",
                    sc.within_25cm * 100.0, sc.missed, sc.false_detections, sc.latency_ms);
    s << buf;
    if (!sc.error.empty()) s << "  error: " << sc.error << "\n";
  }
  return s.str();
}

RenderOptions varied_render_options(const RenderOptions& base, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
  // Portable draws (std::uniform_*_distribution differ between standard libraries).
  const auto uni = [&](double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const auto count = [&](int lo, int hi) { return std::min(hi, lo + static_cast<int>(uni(0.0, 1.0) * (hi - lo + 1))); };
  RenderOptions o = base;
  o.floor_beige = uni(0.0, 1.0);
  o.floor_brightness = uni(0.5, 0.8);
  o.floor_texture = uni(0.0, 0.14);
  o.floor_seams = uni(0.0, 1.0) < 0.7;
  o.exposure = uni(0.75, 1.25);
  o.light_gradient = uni(0.0, 0.6);
  o.light_vignette = uni(0.0, 0.35);
  o.light_spots = count(0, 3);
  o.noise_sigma = uni(0.0, 8.0);
  o.blur_sigma_px = uni(0.0, 1.5);
  o.distractor_boxes = count(0, 10);
  o.tape_marks = count(0, 10);
  o.cables = count(0, 5);
  return o;
}

SceneSweep sweep_scene(const Scene& scene, const EvalOptions& options, const SweepOptions& sweep) {
  if (sweep.seeds < 1) throw std::invalid_argument("sweep of scene " + scene.name + ": seeds must be at least 1");
  SceneSweep r;
  r.name = scene.name;
  std::vector<double> lat;
  double err_sum = 0;
  int err_n = 0;
  for (int i = 0; i < sweep.seeds; ++i) {
    EvalOptions o = options;
    o.seed = sweep.first_seed + static_cast<std::uint64_t>(i);
    if (sweep.vary_conditions) o.render = varied_render_options(options.render, o.seed);
    const SceneEval e = evaluate_scene(scene, o);
    lat.push_back(e.latency_ms);
    for (const auto& ob : e.objects)
      if (ob.error_m) {
        err_sum += *ob.error_m;
        ++err_n;
      }
    r.missed += e.missed;
    r.false_detections += e.false_detections;
    r.failed += e.error.empty() ? 0 : 1;
    r.within_25cm = std::min(r.within_25cm, e.within_25cm);
    r.max_error_m = std::max(r.max_error_m, e.max_error_m);
    if (r.renders == 0 || worse(e, r.worst)) {
      r.worst = e;
      r.worst_seed = o.seed;
    }
    ++r.renders;
  }
  r.mean_error_m = err_n ? err_sum / err_n : 0.0;
  std::sort(lat.begin(), lat.end());
  r.latency_p50_ms = lat[lat.size() / 2];
  r.latency_max_ms = lat.back();
  return r;
}

nlohmann::json sweep_to_json(const std::vector<SceneSweep>& scenes) {
  nlohmann::json out{{"scenes", nlohmann::json::array()}};
  for (const auto& s : scenes) {
    nlohmann::json js = scene_json(s.worst);
    js["max_error_m"] = rounded(s.max_error_m, 1e4);
    js["within_25cm"] = s.within_25cm;
    js["latency_ms"] = rounded(s.latency_p50_ms, 100.0);
    js["renders"] = s.renders;
    js["worst_seed"] = s.worst_seed;
    js["mean_error_m"] = rounded(s.mean_error_m, 1e4);
    js["missed"] = s.missed;
    js["false_detections"] = s.false_detections;
    js["latency_max_ms"] = rounded(s.latency_max_ms, 100.0);
    out["scenes"].push_back(js);
  }
  return out;
}

std::string sweep_table(const std::vector<SceneSweep>& scenes) {
  std::ostringstream s;
  char buf[320];
  std::snprintf(buf, sizeof buf, "%-22s %7s %10s %10s %7s %6s %6s %6s %9s %9s %6s\n", "scene", "renders", "max err cm",
                "mean cm", "<=25cm", "missed", "false", "failed", "p50 ms", "max ms", "worst");
  s << buf;
  for (const auto& sc : scenes) {
    char mx[32] = "-";
    if (std::isfinite(sc.max_error_m)) std::snprintf(mx, sizeof mx, "%.1f", sc.max_error_m * 100.0);
    std::snprintf(buf, sizeof buf, "%-22s %7d %10s %10.2f %6.0f%% %6d %6d %6d %9.1f %9.1f %6llu\n", sc.name.c_str(),
                  sc.renders, mx, sc.mean_error_m * 100.0, sc.within_25cm * 100.0, sc.missed,
                  sc.false_detections, sc.failed, sc.latency_p50_ms, sc.latency_max_ms,
                  static_cast<unsigned long long>(sc.worst_seed));
    s << buf;
  }
  return s.str();
}

}  // namespace vlrr::perception
