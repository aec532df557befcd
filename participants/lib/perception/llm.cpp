#include "participants/lib/perception/llm.hpp"

#include <cstdlib>

namespace vlrr::perception {

namespace {

std::string env(const std::string& name) {
  const char* v = std::getenv(name.c_str());
  return v ? std::string(v) : std::string();
}

const char* kCommandSystemPrompt =
    "You turn a drone operator's command into JSON. The photo shows targets (boxes, possibly marked with an X) "
    "and obstacles (tripod stands). Answer with one JSON object and nothing else: "
    "{\"targets\": [{\"color\": \"yellow\", \"object\": \"box\"|\"object\"|\"tripod\", \"marking\": \"x\"|\"\", "
    "\"point\": \"x_center\"|\"feet_center\"|\"center\"}], \"obstacles\": [same fields]}. "
    "Colours: yellow, red, orange, green, blue, purple, white, black, grey. Use point x_center for the centre of an "
    "X marking, feet_center for the legs or feet of a tripod, center otherwise.";

}  // namespace

LlmConfig LlmConfig::from_env(const std::string& prefix) {
  LlmConfig c;
  c.url = env(prefix + "_URL");
  c.model = env(prefix + "_MODEL");
  c.api_key = env(prefix + "_API_KEY");
  if (c.api_key.empty()) c.api_key = env("OPENAI_API_KEY");
  if (c.url.empty()) throw LlmError(prefix + "_URL is not set (an OpenAI-compatible server, e.g. http://host:8000/v1)");
  if (c.model.empty()) throw LlmError(prefix + "_MODEL is not set");
  return c;
}

std::string LlmConfig::endpoint() const {
  std::string u = url;
  while (!u.empty() && u.back() == '/') u.pop_back();
  if (u.size() >= 17 && u.compare(u.size() - 17, 17, "/chat/completions") == 0) return u;
  return u + "/chat/completions";
}

std::string chat_content(const std::string& body) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body);
  } catch (const nlohmann::json::exception& e) {
    throw LlmError(std::string("server reply is not JSON: ") + e.what());
  }
  if (!j.is_object()) throw LlmError("server reply is not a JSON object");
  if (j.contains("error")) {
    const auto& e = j["error"];
    const std::string msg = e.is_object() && e.contains("message") && e["message"].is_string()
                                ? e["message"].get<std::string>()
                                : e.dump();
    throw LlmError("server error: " + msg);
  }
  if (!j.contains("choices") || !j["choices"].is_array() || j["choices"].empty())
    throw LlmError("server reply has no choices");
  const auto& ch = j["choices"][0];
  if (!ch.is_object() || !ch.contains("message") || !ch["message"].is_object())
    throw LlmError("server reply: choices[0] has no message");
  const auto& content = ch["message"].value("content", nlohmann::json());
  if (content.is_string()) return content.get<std::string>();
  if (content.is_array()) {  // list of parts [{type: text, text: ...}]
    std::string s;
    for (const auto& p : content)
      if (p.is_object() && p.value("type", "") == "text" && p.contains("text") && p["text"].is_string())
        s += p["text"].get<std::string>();
    if (!s.empty()) return s;
  }
  throw LlmError("server reply: choices[0].message.content is empty or not text");
}

nlohmann::json extract_json(const std::string& text) {
  std::string s = text;
  const auto fence = s.find("```");
  if (fence != std::string::npos) {
    auto start = s.find('\n', fence);
    const auto end = start == std::string::npos ? std::string::npos : s.find("```", start);
    if (start != std::string::npos && end != std::string::npos) s = s.substr(start + 1, end - start - 1);
  }
  const auto try_parse = [](const std::string& t, nlohmann::json& out) {
    try {
      out = nlohmann::json::parse(t);
      return true;
    } catch (const nlohmann::json::exception&) {
      return false;
    }
  };
  nlohmann::json j;
  if (try_parse(s, j)) return j;
  // Prose around it: the outermost {...} or [...].
  for (const auto& [open, close] : {std::pair<char, char>{'{', '}'}, {'[', ']'}}) {
    const auto a = s.find(open), b = s.rfind(close);
    if (a != std::string::npos && b != std::string::npos && b > a && try_parse(s.substr(a, b - a + 1), j)) return j;
  }
  throw LlmError("no JSON found in the reply: '" + text.substr(0, 200) + "'");
}

nlohmann::json build_command_request(const LlmConfig& cfg, const std::string& sentence) {
  return nlohmann::json{{"model", cfg.model},
                        {"temperature", cfg.temperature},
                        {"response_format", {{"type", "json_object"}}},
                        {"messages",
                         {{{"role", "system"}, {"content", kCommandSystemPrompt}},
                          {{"role", "user"}, {"content", sentence}}}}};
}

TaskSpec parse_command_response(const std::string& body) { return task_from_json(extract_json(chat_content(body))); }

std::string post_chat(const nlohmann::json& request, const LlmConfig& cfg, HttpTransport& http) {
  std::vector<std::string> headers{"Content-Type: application/json"};
  if (!cfg.api_key.empty()) headers.push_back("Authorization: Bearer " + cfg.api_key);
  const HttpResponse r = http.post_json(cfg.endpoint(), headers, request.dump(), cfg.timeout_s);
  if (!r.error.empty()) throw LlmError("request to " + cfg.endpoint() + " failed: " + r.error);
  if (r.status != 200) {
    std::string detail = r.body.substr(0, 300);
    throw LlmError("request to " + cfg.endpoint() + " returned HTTP " + std::to_string(r.status) + ": " + detail);
  }
  return r.body;
}

TaskSpec interpret_command_llm(const std::string& sentence, const LlmConfig& cfg, HttpTransport& http) {
  return parse_command_response(post_chat(build_command_request(cfg, sentence), cfg, http));
}

}  // namespace vlrr::perception
