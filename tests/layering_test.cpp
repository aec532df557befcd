// The layers, enforced: reads every #include "..." of models/ and participants/ (tests,
// benchmarks and development tools aside) and checks
// - models/world/ includes nothing of the project but itself (the lowest layer);
// - models/ includes nothing from participants/;
// - a library folder (participants/common, bag, security, lib) includes no participant;
// - a participant (participants/<name>/, core/ included) includes no other participant;
// - no two library folders (models/world, models, common, bag, security, lib/*) include
//   each other (a cycle).
// Edges that break a rule today are listed in tests/layering_allowlist.txt; a new one
// fails here, and so does a listed one that is gone (the list only shrinks).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "tests/support/process.hpp"

namespace vlrr {
namespace {

namespace fs = std::filesystem;
using Edge = std::pair<std::string, std::string>;  // file -> included file

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// "models/world", "models", "lib:common", "lib:lib/<name>", or "p:<participant>".
std::string component(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string s; std::getline(ss, s, '/');) parts.push_back(s);
  if (parts.size() < 2) return parts.empty() ? "" : parts[0];
  if (parts[0] == "models") return parts[1] == "world" ? "models/world" : "models";
  if (parts[0] != "participants") return parts[0];
  const std::string& p = parts[1];
  if (p == "lib" && parts.size() > 2) return "lib:lib/" + parts[2];
  if (p == "common" || p == "bag" || p == "security") return "lib:" + p;
  return "p:" + p;
}

bool is_library(const std::string& c) { return c.rfind("models", 0) == 0 || c.rfind("lib:", 0) == 0; }

bool skipped(const std::string& path) {
  return ends_with(path, "_test.cpp") || ends_with(path, "_bench.cpp") || ends_with(path, "test_support.hpp") ||
         ends_with(path, "fly_main.cpp");
}

std::vector<Edge> project_includes(const std::string& root) {
  static const std::regex inc(R"re(^\s*#\s*include\s*"((models|participants)/[^"]+)")re");
  std::vector<Edge> edges;
  for (const char* top : {"models", "participants"}) {
    for (const auto& e : fs::recursive_directory_iterator(root + "/" + top)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
      const std::string rel = fs::relative(e.path(), root).string();
      if (skipped(rel)) continue;
      std::ifstream in(e.path());
      std::smatch m;
      for (std::string line; std::getline(in, line);)
        if (std::regex_search(line, m, inc)) edges.emplace_back(rel, m[1].str());
    }
  }
  return edges;
}

std::string rule_broken(const Edge& e) {
  const std::string from = component(e.first), to = component(e.second);
  if (from == to) return "";
  if (from == "models/world") return "the world model includes only itself";
  if (from == "models" && to.rfind("models", 0) != 0) return "models/ includes nothing from participants/";
  if (from.rfind("lib:", 0) == 0 && to.rfind("p:", 0) == 0) return "a library includes no participant";
  if (from.rfind("p:", 0) == 0 && to.rfind("p:", 0) == 0) return "a participant includes no other participant";
  return "";
}

std::set<Edge> allowlist(const std::string& path) {
  std::set<Edge> out;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto arrow = line.find(" -> ");
    EXPECT_NE(arrow, std::string::npos) << path << ": not 'FILE -> FILE': " << line;
    if (arrow != std::string::npos) out.emplace(line.substr(0, arrow), line.substr(arrow + 4));
  }
  return out;
}

TEST(Layering, GivenTheSourceTreeThenEveryIncludeKeepsTheLayersOrIsListed) {
  const std::string root = testing::source_dir();
  const std::vector<Edge> edges = project_includes(root);
  ASSERT_GT(edges.size(), 200u) << "the include scan found too little: wrong root " << root;
  const std::set<Edge> allowed = allowlist(root + "/tests/layering_allowlist.txt");

  // Folder-level graph between libraries, for cycles.
  std::map<std::string, std::set<std::string>> lib_graph;
  std::set<Edge> broken;
  for (const Edge& e : edges) {
    const std::string why = rule_broken(e);
    if (!why.empty()) {
      broken.insert(e);
      EXPECT_TRUE(allowed.count(e)) << e.first << " -> " << e.second << ": " << why;
    }
    const std::string from = component(e.first), to = component(e.second);
    if (from != to && is_library(from) && is_library(to)) lib_graph[from].insert(to);
  }
  for (const Edge& e : edges) {
    const std::string from = component(e.first), to = component(e.second);
    if (from == to || !is_library(from) || !is_library(to) || !lib_graph[to].count(from)) continue;
    broken.insert(e);
    EXPECT_TRUE(allowed.count(e)) << e.first << " -> " << e.second << ": library folders " << from << " and " << to
                                  << " include each other";
  }
  for (const Edge& e : allowed)
    EXPECT_TRUE(broken.count(e)) << "tests/layering_allowlist.txt: '" << e.first << " -> " << e.second
                                 << "' no longer breaks a layer (or is gone): delete the line";
}

TEST(Layering, GivenPathsThenComponentsAreTheFolders) {
  EXPECT_EQ(component("models/world/world.hpp"), "models/world");
  EXPECT_EQ(component("models/plant.hpp"), "models");
  EXPECT_EQ(component("participants/common/dds.hpp"), "lib:common");
  EXPECT_EQ(component("participants/lib/cascade/pilot.hpp"), "lib:lib/cascade");
  EXPECT_EQ(component("participants/nmpc/core/ocp.hpp"), "p:nmpc");
  EXPECT_EQ(rule_broken({"participants/simulator/core/sim_core.cpp", "participants/mocap_ingest/core/vicon.hpp"}),
            "a participant includes no other participant");
  EXPECT_EQ(rule_broken({"participants/nmpc/node.hpp", "participants/common/dds.hpp"}), "");
  EXPECT_EQ(rule_broken({"models/world/world.cpp", "models/plant.hpp"}), "the world model includes only itself");
}

}  // namespace
}  // namespace vlrr
