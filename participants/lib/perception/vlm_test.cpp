#include "participants/lib/perception/vlm.hpp"

#include <gtest/gtest.h>

namespace vlrr::perception {
namespace {

TEST(Vlm, GivenMolmoPointWhenParsedThenPercentToPixels) {
  const VlmReply r = parse_molmo_reply(R"( <point x="61.5" y="40.2" alt="yellow object with X">yellow object with X</point>)", 1280, 960);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.points.size(), 1u);
  EXPECT_NEAR(r.points[0].uv_px.x(), 0.615 * 1280 - 0.5, 1e-9);
  EXPECT_NEAR(r.points[0].uv_px.y(), 0.402 * 960 - 0.5, 1e-9);
  EXPECT_EQ(r.points[0].label, "yellow object with X");
}

TEST(Vlm, GivenMolmoPointsWhenParsedThenEveryPoint) {
  const std::string reply =
      R"( <points x1="13.9" y1="80.1" x2="61.5" y2="48.8" x3="20.7" y3="14.2" alt="center of the X on yellow objects">center of the X on yellow objects</points>)";
  const VlmReply r = parse_vlm_reply(reply, 1280, 960);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_NEAR(r.points[2].uv_px.x(), 0.207 * 1280 - 0.5, 1e-9);
  EXPECT_NEAR(r.points[2].uv_px.y(), 0.142 * 960 - 0.5, 1e-9);
}

TEST(Vlm, GivenQwenPointsInFenceWhenParsedThenAbsolutePixels) {
  const std::string reply = "```json\n[\n\t{\"point_2d\": [178, 769], \"label\": \"yellow box with X\"},\n\t{\"point_2d\": [787, 468], \"label\": \"yellow box with X\"}\n]\n```";
  const VlmReply r = parse_vlm_reply(reply, 1280, 960);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_DOUBLE_EQ(r.points[1].uv_px.x(), 787);
  EXPECT_EQ(r.points[0].label, "yellow box with X");
  // The model saw a 1288x952 resize: scaled back to the photo.
  const VlmReply s = parse_qwen_reply(reply, 1280, 960, 1288, 952);
  EXPECT_NEAR(s.points[0].uv_px.x(), 178.0 * 1280 / 1288, 1e-9);
}

TEST(Vlm, GivenQwenBoxWhenParsedThenCentre) {
  const VlmReply r = parse_qwen_reply(R"({"bbox_2d": [100, 200, 180, 260], "label": "red tripod stand"})", 1280, 960);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_DOUBLE_EQ(r.points[0].uv_px.x(), 140);
  EXPECT_DOUBLE_EQ(r.points[0].uv_px.y(), 230);
}

TEST(Vlm, GivenMalformedRepliesThenErrorValueNeverThrow) {
  for (const char* bad : {"", "I see two yellow boxes.", R"(<point x="61.5">box</point>)",
                          R"(<point x="abc" y="10">box</point>)", R"(<point x="161.5" y="10">box</point>)",
                          R"(<points x1="1" y1="2" x2="3">b</points>)", R"(<points alt="a">b</points>)",
                          R"(<point x="5" y="5">unterminated)", "```json\n[{\"point_2d\": [1]}]\n```",
                          R"([{"point_2d": ["a", 2]}])", R"([{"bbox_2d": [10, 10, 5, 5]}])", R"([{"label": "x"}])",
                          R"([{"point_2d": [5000, 10]}])", "[]", R"({"point_2d": [1, 2)", "[1, 2]", "\x01\xff\xfe"}) {
    VlmReply r;
    EXPECT_NO_THROW(r = parse_vlm_reply(bad, 1280, 960)) << bad;
    EXPECT_FALSE(r.ok()) << bad;
    EXPECT_TRUE(r.points.empty()) << bad;
  }
  EXPECT_FALSE(parse_molmo_reply(R"(<point x="5" y="5">a</point>)", 0, 960).ok());
}

TEST(Vlm, GivenBytesWhenBase64ThenStandardAlphabetAndPadding) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\xff\xfe", 2)), "//4=");
}

TEST(Vlm, GivenImageWhenRequestBuiltThenDataUrlAttached) {
  const cv::Mat img(48, 64, CV_8UC3, cv::Scalar(0, 200, 255));
  const std::string url = image_data_url(img);
  EXPECT_EQ(url.rfind("data:image/jpeg;base64,/9j/", 0), 0u);  // JPEG magic FF D8 FF
  LlmConfig c;
  c.model = "allenai/Molmo-7B-D-0924";
  const auto j = build_vlm_request(c, vlm_prompt({"yellow", "object", "x", kPointXCenter, ""}), url);
  EXPECT_EQ(j["messages"][0]["content"][0]["text"], "Point to the center of the X on each yellow object.");
  EXPECT_EQ(j["messages"][0]["content"][1]["type"], "image_url");
  EXPECT_EQ(j["messages"][0]["content"][1]["image_url"]["url"], url);
  EXPECT_THROW(image_data_url(cv::Mat()), ImageError);
}

class RecordedVlm : public HttpTransport {
 public:
  HttpResponse post_json(const std::string&, const std::vector<std::string>&, const std::string& body, double) override {
    const auto j = nlohmann::json::parse(body);
    const std::string q = j["messages"][0]["content"][0]["text"];
    const std::string content = q.find("X") != std::string::npos
                                    ? R"( <point x="50.0" y="50.0" alt="X">X</point>)"
                                    : R"( <points x1="25.0" y1="25.0" x2="75.0" y2="75.0" alt="tripods">tripods</points>)";
    return {200, nlohmann::json{{"choices", {{{"message", {{"role", "assistant"}, {"content", content}}}}}}}.dump(), ""};
  }
};

TEST(Vlm, GivenRecordedServerWhenDetectWithVlmThenPointsInMetres) {
  RecordedVlm http;
  LlmConfig c;
  c.url = "http://x/v1";
  c.model = "molmo";
  const PinholeCamera cam(CameraParams{});
  const cv::Mat img(960, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  TaskSpec t;
  t.targets.push_back({"yellow", "object", "x", kPointXCenter, ""});
  t.obstacles.push_back({"red", "tripod", "", kPointFeetCenter, ""});
  const auto d = detect_with_vlm(img, cam, t, c, http);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].role, "target");
  EXPECT_NEAR(d[0].p_W.norm(), 0.0, 0.01);
  EXPECT_EQ(d[1].role, "obstacle");
  EXPECT_LT(d[1].p_W.x(), -1.0);
  EXPECT_GT(d[1].p_W.y(), 0.9);  // upper left of the photo: -x, +y
}

}  // namespace
}  // namespace vlrr::perception
