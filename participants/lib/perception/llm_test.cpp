#include "participants/lib/perception/llm.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace vlrr::perception {
namespace {

// A recorded OpenAI chat-completions response (gpt-4o), content in a ```json fence.
const char* kRecorded = R"({
  "id": "chatcmpl-B9MBs8CjcvOU2jLn4n570S5qMJKcT",
  "object": "chat.completion",
  "created": 1741569952,
  "model": "gpt-4o-2024-08-06",
  "choices": [
    {
      "index": 0,
      "message": {
        "role": "assistant",
        "content": "```json\n{\n  \"targets\": [\n    {\"color\": \"yellow\", \"object\": \"object\", \"marking\": \"x\", \"point\": \"x_center\"}\n  ],\n  \"obstacles\": [\n    {\"color\": \"red\", \"object\": \"tripod\", \"marking\": \"\", \"point\": \"feet_center\"}\n  ]\n}\n```",
        "refusal": null,
        "annotations": []
      },
      "logprobs": null,
      "finish_reason": "stop"
    }
  ],
  "usage": {"prompt_tokens": 161, "completion_tokens": 58, "total_tokens": 219},
  "service_tier": "default",
  "system_fingerprint": "fp_fc9f1d7035"
})";

class FakeHttp : public HttpTransport {
 public:
  HttpResponse reply;
  std::string url, body;
  std::vector<std::string> headers;
  HttpResponse post_json(const std::string& u, const std::vector<std::string>& h, const std::string& b, double) override {
    url = u;
    headers = h;
    body = b;
    return reply;
  }
};

LlmConfig config() {
  LlmConfig c;
  c.url = "http://gpu:8000/v1";
  c.model = "gpt-4o";
  c.api_key = "sk-test";
  return c;
}

TEST(Llm, GivenRecordedReplyWhenParsedThenTaskOfThePaper) {
  const TaskSpec t = parse_command_response(kRecorded);
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_EQ(t.targets[0].color, "yellow");
  EXPECT_EQ(t.targets[0].point, kPointXCenter);
  ASSERT_EQ(t.obstacles.size(), 1u);
  EXPECT_EQ(t.obstacles[0].point, kPointFeetCenter);
}

TEST(Llm, GivenSentenceWhenRequestBuiltThenChatCompletionsBody) {
  const auto j = build_command_request(config(), "Avoid the red tripods.");
  EXPECT_EQ(j["model"], "gpt-4o");
  ASSERT_EQ(j["messages"].size(), 2u);
  EXPECT_EQ(j["messages"][0]["role"], "system");
  EXPECT_EQ(j["messages"][1]["content"], "Avoid the red tripods.");
  EXPECT_EQ(j["response_format"]["type"], "json_object");
}

TEST(Llm, GivenTransportWhenInterpretedThenPostsToEndpointWithKey) {
  FakeHttp http;
  http.reply = {200, kRecorded, ""};
  const TaskSpec t = interpret_command_llm("Fly around ...", config(), http);
  EXPECT_EQ(http.url, "http://gpu:8000/v1/chat/completions");
  EXPECT_NE(std::find(http.headers.begin(), http.headers.end(), "Authorization: Bearer sk-test"), http.headers.end());
  EXPECT_EQ(nlohmann::json::parse(http.body)["messages"][1]["content"], "Fly around ...");
  EXPECT_EQ(t.targets.size(), 1u);
}

TEST(Llm, GivenFailuresThenLlmErrorSaysWhat) {
  FakeHttp http;
  http.reply = {401, R"({"error": {"message": "Incorrect API key provided", "type": "invalid_request_error"}})", ""};
  try {
    interpret_command_llm("x", config(), http);
    FAIL();
  } catch (const LlmError& e) {
    EXPECT_NE(std::string(e.what()).find("HTTP 401"), std::string::npos);
  }
  http.reply = {0, "", "Couldn't connect to server"};
  EXPECT_THROW(interpret_command_llm("x", config(), http), LlmError);
  EXPECT_THROW(chat_content(R"({"error": {"message": "model overloaded"}})"), LlmError);
  EXPECT_THROW(chat_content("<html>502 Bad Gateway</html>"), LlmError);
  EXPECT_THROW(chat_content(R"({"choices": []})"), LlmError);
  EXPECT_THROW(parse_command_response(
                   R"({"choices": [{"message": {"role": "assistant", "content": "I cannot help with that."}}]})"),
               LlmError);
  EXPECT_THROW(parse_command_response(
                   R"({"choices": [{"message": {"role": "assistant", "content": "{\"targets\": [{\"object\": \"dragon\"}]}"}}]})"),
               CommandError);
}

TEST(Llm, GivenContentAsPartsOrProseWhenExtractedThenJson) {
  EXPECT_EQ(chat_content(R"({"choices": [{"message": {"content": [{"type": "text", "text": "hi"}]}}]})"), "hi");
  EXPECT_EQ(extract_json("Sure! Here it is: {\"targets\": []} Hope this helps.")["targets"].size(), 0u);
  EXPECT_EQ(extract_json("```\n[1, 2]\n```").size(), 2u);
}

TEST(Llm, GivenEnvironmentWhenConfigReadThenValuesOrError) {
  ::setenv("VLRRT_URL", "http://localhost:1234/v1/", 1);
  ::setenv("VLRRT_MODEL", "qwen2.5-vl-7b", 1);
  ::setenv("VLRRT_API_KEY", "k", 1);
  const LlmConfig c = LlmConfig::from_env("VLRRT");
  EXPECT_EQ(c.endpoint(), "http://localhost:1234/v1/chat/completions");
  EXPECT_EQ(c.model, "qwen2.5-vl-7b");
  ::unsetenv("VLRRT_URL");
  EXPECT_THROW(LlmConfig::from_env("VLRRT"), LlmError);
}

}  // namespace
}  // namespace vlrr::perception
