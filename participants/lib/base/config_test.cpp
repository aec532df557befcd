#include "participants/lib/base/config.hpp"

#include <gtest/gtest.h>

namespace vlrr {
namespace {

struct Inner {
  int N = 12;
  double dt_s = 0.1;
  template <class V>
  void visit(V& v) {
    v("N", N, in_range(1, 200));
    v("dt_s", dt_s, greater_than(0.0));
  }
};

struct Outer {
  std::string mode = "paper";
  bool enabled = true;
  std::array<double, 3> start{0, 0, 1};
  std::vector<double> weights{1, 2};
  Inner horizon;
  template <class V>
  void visit(V& v) {
    v("mode", mode, one_of({"paper", "default"}));
    v("enabled", enabled);
    v("start", start);
    v("weights", weights, at_least(0.0));
    v("horizon", horizon);
  }
  void validate(const ConfigPath& at) const {
    if (weights.empty()) at.child("weights").fail("must not be empty");
  }
};

std::string error_of(const std::string& text) {
  try {
    load_config<Outer>(load_yaml_string(text, "t.yaml"), "t.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, GivenEmptyDocumentWhenLoadedThenDefaultsStand) {
  const Outer o = load_config<Outer>(load_yaml_string("", "t.yaml"), "t.yaml");
  EXPECT_EQ(o.mode, "paper");
  EXPECT_EQ(o.horizon.N, 12);
  EXPECT_DOUBLE_EQ(o.start[2], 1.0);
}

TEST(Config, GivenValuesWhenLoadedThenFieldsSet) {
  const Outer o = load_config<Outer>(
      load_yaml_string("mode: default\nenabled: false\nstart: [1, 2, 3]\nweights: [4]\nhorizon: {N: 40, dt_s: 0.05}\n",
                       "t.yaml"),
      "t.yaml");
  EXPECT_EQ(o.mode, "default");
  EXPECT_FALSE(o.enabled);
  EXPECT_DOUBLE_EQ(o.start[1], 2.0);
  ASSERT_EQ(o.weights.size(), 1u);
  EXPECT_EQ(o.horizon.N, 40);
  EXPECT_DOUBLE_EQ(o.horizon.dt_s, 0.05);
}

TEST(Config, GivenUnknownKeyThenErrorNamesKeyAndLine) {
  const std::string e = error_of("mode: paper\nhorizon:\n  N: 3\n  dtt: 0.1\n");
  EXPECT_NE(e.find("t.yaml: horizon.dtt: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
}

TEST(Config, GivenBadValuesThenErrorNamesKey) {
  EXPECT_NE(error_of("horizon: {N: 0}").find("horizon.N: must be >= 1, got 0"), std::string::npos);
  EXPECT_NE(error_of("horizon: {dt_s: -1}").find("horizon.dt_s: must be > 0"), std::string::npos);
  EXPECT_NE(error_of("horizon: {dt_s: .nan}").find("horizon.dt_s: must be a finite number"), std::string::npos);
  EXPECT_NE(error_of("horizon: {N: abc}").find("horizon.N: expected an integer"), std::string::npos);
  EXPECT_NE(error_of("mode: fast").find("mode: must be one of {paper, default}"), std::string::npos);
  EXPECT_NE(error_of("enabled: maybe").find("enabled: expected true or false"), std::string::npos);
  EXPECT_NE(error_of("start: [1, 2]").find("start: expected a list of 3 values"), std::string::npos);
  EXPECT_NE(error_of("weights: [1, -2]").find("weights[1]: must be >= 0"), std::string::npos);
  EXPECT_NE(error_of("weights: []").find("weights: must not be empty"), std::string::npos);
  EXPECT_NE(error_of("horizon: 5").find("horizon: expected a map"), std::string::npos);
  EXPECT_NE(error_of("mode: [a: b").find("YAML syntax error"), std::string::npos);
}

TEST(Config, GivenMissingFileThenErrorNamesFile) {
  try {
    load_config_file<Outer>("/nonexistent/x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml: cannot open file"), std::string::npos);
  }
}

TEST(Config, GivenStructWhenDumpedThenReloadsEqual) {
  Outer o;
  o.horizon.N = 7;
  o.mode = "default";
  const Outer back = load_config<Outer>(load_yaml_string(dump_config(o), "dump"), "dump");
  EXPECT_EQ(back.horizon.N, 7);
  EXPECT_EQ(back.mode, "default");
}

TEST(Config, GivenSectionWhenLoadedThenOnlySectionRead) {
  const Inner i = load_config<Inner>(load_yaml_string("other: 1\nnmpc: {N: 5}\n", "t.yaml"), "t.yaml", "nmpc");
  EXPECT_EQ(i.N, 5);
}

// GIVEN a file whose map lacks the section THEN the defaults, not yaml-cpp's InvalidNode.
TEST(Config, GivenMissingSectionThenDefaults) {
  const Inner def{};
  const Inner i = load_config<Inner>(load_yaml_string("other: 1\n", "t.yaml"), "t.yaml", "nmpc");
  EXPECT_EQ(i.N, def.N);
  EXPECT_THROW(load_config<Inner>(load_yaml_string("[1, 2]\n", "t.yaml"), "t.yaml", "nmpc"), ConfigError);
}

}  // namespace
}  // namespace vlrr
