#include "participants/lib/perception/eval.hpp"

#include "participants/lib/perception/test_util.hpp"

#include <gtest/gtest.h>

namespace vlrr::perception {
namespace {

using testing::paper_scene;

Detection det(const std::string& role, double x, double y) {
  Detection d;
  d.role = role;
  d.p_W = Eigen::Vector2d(x, y);
  d.confidence = 0.9;
  return d;
}

TEST(Eval, GivenDetectionsWhenMatchedThenErrorsMissesAndFalseDetections) {
  const Scene s = paper_scene(1);  // targets (-1.42,-1.39) (1.43,0.13) (-1.76,1.82); obstacles (-0.41,-0.72) (-0.85,1.31)
  const std::vector<Detection> d{det("target", -1.40, -1.39), det("target", 1.43, 0.33), det("obstacle", -0.41, -0.72),
                                 det("obstacle", 2.0, 2.0)};
  const SceneEval e = match_detections(s, d);
  ASSERT_EQ(e.objects.size(), 6u);  // 3 targets, 2 obstacles, 1 false obstacle
  EXPECT_NEAR(*e.objects[0].error_m, 0.02, 1e-9);
  EXPECT_NEAR(*e.objects[1].error_m, 0.20, 1e-9);
  EXPECT_FALSE(e.objects[2].detected);
  EXPECT_FALSE(e.objects[5].gt);
  EXPECT_EQ(e.missed, 2);
  EXPECT_EQ(e.false_detections, 1);
  EXPECT_DOUBLE_EQ(e.within_25cm, 3.0 / 5.0);
  EXPECT_FALSE(std::isfinite(e.max_error_m));
}

TEST(Eval, GivenPaperScenesWhenEvaluatedThenJsonHasTheArchitectureKeys) {
  EvalOptions o;
  std::vector<SceneEval> all{evaluate_scene(paper_scene(1), o), evaluate_scene(paper_scene(2), o)};
  const auto j = eval_to_json(all);
  ASSERT_EQ(j["scenes"].size(), 2u);
  for (const auto& s : j["scenes"]) {
    std::set<std::string> keys;
    for (auto it = s.begin(); it != s.end(); ++it) keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"name", "objects", "max_error_m", "within_25cm", "latency_ms"}));
    for (const auto& ob : s["objects"]) {
      std::set<std::string> ok;
      for (auto it = ob.begin(); it != ob.end(); ++it) ok.insert(it.key());
      EXPECT_EQ(ok, (std::set<std::string>{"kind", "gt", "detected", "error_m"}));
      EXPECT_EQ(ob["gt"].size(), 2u);
    }
    EXPECT_DOUBLE_EQ(s["within_25cm"].get<double>(), 1.0);
    EXPECT_LE(s["max_error_m"].get<double>(), 0.05);  // the goal of issue 5
    EXPECT_GT(s["latency_ms"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["scenes"][0]["name"], "scene1");
  EXPECT_EQ(j["scenes"][1]["objects"].size(), 7u);
  const std::string table = eval_table(all);
  EXPECT_NE(table.find("scene scene2"), std::string::npos);
  EXPECT_NE(table.find("within 25 cm 100%"), std::string::npos);
  EXPECT_NE(table.find("obstacle 3"), std::string::npos);
}

TEST(Eval, GivenSeedsWhenVariedThenConditionsDifferButRepeat) {
  const RenderOptions a = varied_render_options(RenderOptions{}, 3), b = varied_render_options(RenderOptions{}, 3);
  const RenderOptions c = varied_render_options(RenderOptions{}, 4);
  EXPECT_EQ(a.noise_sigma, b.noise_sigma);
  EXPECT_EQ(a.distractor_boxes, b.distractor_boxes);
  EXPECT_NE(a.noise_sigma, c.noise_sigma);
  EXPECT_NE(a.light_gradient, c.light_gradient);
  a.validate(ConfigPath("varied"));  // within the options' own ranges
  c.validate(ConfigPath("varied"));
}

TEST(Eval, GivenPaperScene2WhenSweptOverSeedsAndConditionsThenEveryObjectWithin5cm) {
  SweepOptions sw;
  sw.seeds = 4;
  sw.first_seed = 21;
  const SceneSweep r = sweep_scene(paper_scene(2), EvalOptions{}, sw);
  EXPECT_EQ(r.renders, 4);
  EXPECT_EQ(r.missed, 0) << eval_table({r.worst});
  EXPECT_EQ(r.false_detections, 0) << eval_table({r.worst});
  EXPECT_EQ(r.failed, 0);
  EXPECT_LE(r.max_error_m, 0.05) << "worst seed " << r.worst_seed << "\n" << eval_table({r.worst});
  EXPECT_DOUBLE_EQ(r.within_25cm, 1.0);
  EXPECT_LE(r.mean_error_m, r.max_error_m);
  EXPECT_LE(r.latency_p50_ms, r.latency_max_ms);
  const auto j = sweep_to_json({r});
  std::set<std::string> keys;
  for (auto it = j["scenes"][0].begin(); it != j["scenes"][0].end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"name", "objects", "max_error_m", "within_25cm", "latency_ms", "renders",
                                         "worst_seed", "mean_error_m", "missed", "false_detections",
                                         "latency_max_ms"}));
  EXPECT_EQ(j["scenes"][0]["objects"].size(), 7u);
  EXPECT_NE(sweep_table({r}).find("scene2"), std::string::npos);
  sw.seeds = 0;
  EXPECT_THROW(sweep_scene(paper_scene(2), EvalOptions{}, sw), std::invalid_argument);
}

TEST(Eval, GivenMissedObjectWhenJsonThenDetectedAndErrorNull) {
  const Scene s = paper_scene(1);
  const SceneEval e = match_detections(s, {det("target", -1.42, -1.39)});
  const auto j = eval_to_json({e});
  EXPECT_TRUE(j["scenes"][0]["objects"][1]["detected"].is_null());
  EXPECT_TRUE(j["scenes"][0]["objects"][1]["error_m"].is_null());
  EXPECT_TRUE(j["scenes"][0]["max_error_m"].is_null());
}

TEST(Eval, GivenUnmappableCommandThenErrorReportedNotThrown) {
  Scene s = paper_scene(1);
  s.command = "Make me a sandwich.";
  const SceneEval e = evaluate_scene(s, EvalOptions{});
  EXPECT_NE(e.error.find("cannot map the command"), std::string::npos);
  EXPECT_EQ(e.missed, 5);
}

}  // namespace
}  // namespace vlrr::perception
