// VLM backend: pointing replies of Molmo and Qwen2.5-VL -> pixels, and the image request.
//
// Inputs:  the text a VLM replied (the chat-completions content), the photo's size.
// Outputs: points in pixels of the photo (u right, v down), or an error value.
// Formats:
//  - Molmo: <point x="61.5" y="40.2" alt="...">text</point> and
//    <points x1=".." y1=".." x2=".." y2=".." ... alt="...">text</points>, in percent of
//    the image width and height;
//  - Qwen2.5-VL: JSON [{"point_2d": [x, y], "label": ..}] or {"bbox_2d": [x1, y1, x2, y2],
//    "label": ..} (a box gives its centre), absolute pixels of the image the model saw,
//    often in a ```json fence.
// A malformed reply is an error value (VlmReply::error), never an exception or a crash.
#pragma once

#include "participants/lib/perception/camera.hpp"
#include "participants/lib/perception/command.hpp"
#include "participants/lib/perception/detect.hpp"
#include "participants/lib/perception/llm.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace vlrr::perception {

struct VlmPoint {
  Eigen::Vector2d uv_px{0, 0};  // [px] in the photo
  std::string label;
};

struct VlmReply {
  std::vector<VlmPoint> points;
  std::string error;  // empty when the reply parsed
  bool ok() const { return error.empty(); }
};

VlmReply parse_molmo_reply(const std::string& text, int width_px, int height_px);
// `seen_w/h`: the size of the image the model saw (Qwen2.5-VL resizes to multiples of 28);
// 0 means the photo's size.
VlmReply parse_qwen_reply(const std::string& text, int width_px, int height_px, int seen_w = 0, int seen_h = 0);
// Molmo tags if present, otherwise Qwen JSON.
VlmReply parse_vlm_reply(const std::string& text, int width_px, int height_px);

// "data:image/jpeg;base64,..." (or png) of a photo. Throws ImageError for an empty image.
std::string image_data_url(const cv::Mat& bgr, const std::string& format = "jpeg");
std::string base64_encode(const std::string& bytes);
// The question for one description, e.g. "Point to the center of the X on each yellow box."
std::string vlm_prompt(const ObjectDescription& d);
// Chat-completions body with the prompt and the image attached (OpenAI vision format).
nlohmann::json build_vlm_request(const LlmConfig& cfg, const std::string& prompt, const std::string& data_url);

// Asks the VLM for every description of the task; points become Detections at the
// point's height (params.target_height_m for an X, the floor for feet). Throws LlmError
// when a reply is malformed or the server fails.
std::vector<Detection> detect_with_vlm(const cv::Mat& bgr, const PinholeCamera& camera, const TaskSpec& task,
                                       const LlmConfig& cfg, HttpTransport& http, const DetectorParams& params = {});

}  // namespace vlrr::perception
