// Optional backends over an OpenAI-compatible chat-completions server (LLM for the
// command, VLM for the photo).
//
// Inputs:  server URL, model and key (from the environment or given), a transport.
// Outputs: request bodies (JSON) and validated replies.
// The HTTP transport is an interface: the real one uses libcurl (when the build found
// it), tests use recorded replies in the real response format. No call here retries or
// blocks beyond the transport's timeout; every failure is an LlmError saying what failed.
#pragma once

#include "participants/lib/perception/command.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vlrr::perception {

class LlmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LlmConfig {
  std::string url;      // e.g. http://gpu-server:8000/v1/chat/completions (a base ending in /v1 gets the path added)
  std::string model;    // e.g. gpt-4o, allenai/Molmo-7B-D-0924
  std::string api_key;  // may be empty for local servers
  double timeout_s = 60.0;
  double temperature = 0.0;
  // VLRR_LLM_URL, VLRR_LLM_MODEL, VLRR_LLM_API_KEY (then OPENAI_API_KEY); `prefix`
  // "VLRR_VLM" reads VLRR_VLM_URL and so on. Throws LlmError if URL or model is unset.
  static LlmConfig from_env(const std::string& prefix = "VLRR_LLM");
  std::string endpoint() const;  // the full chat-completions URL
};

struct HttpResponse {
  long status = 0;   // HTTP status; 0 when no answer
  std::string body;
  std::string error;  // transport error text, empty on success
};

class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  virtual HttpResponse post_json(const std::string& url, const std::vector<std::string>& headers,
                                 const std::string& body, double timeout_s) = 0;
};

// The libcurl transport; nullptr when the library was built without libcurl.
std::unique_ptr<HttpTransport> make_curl_transport();

// The assistant's text of a chat-completions response body (choices[0].message.content,
// also when content is a list of parts). Throws LlmError on an error object or bad JSON.
std::string chat_content(const std::string& response_body);
// The JSON inside a reply text, with or without a ```json fence or surrounding prose.
// Throws LlmError when there is none.
nlohmann::json extract_json(const std::string& text);

// Request body asking the LLM to turn the sentence into {targets: [...], obstacles: [...]}.
nlohmann::json build_command_request(const LlmConfig& cfg, const std::string& sentence);
// Validated task from a chat-completions response body. Throws LlmError / CommandError.
TaskSpec parse_command_response(const std::string& response_body);
// Both, over a transport. Throws LlmError / CommandError.
TaskSpec interpret_command_llm(const std::string& sentence, const LlmConfig& cfg, HttpTransport& http);

// Posts a request body; returns the response body or throws LlmError (HTTP status, transport error).
std::string post_chat(const nlohmann::json& request, const LlmConfig& cfg, HttpTransport& http);

}  // namespace vlrr::perception
