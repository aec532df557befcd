// The layers, enforced: reads every #include "..." of models/ and participants/ (tests,
// benchmarks and development tools aside) and checks
// - models/world/ includes nothing of the project but itself (the lowest layer, with base);
// - participants/lib/base/ (config, clock, logging, registry) includes nothing but itself;
// - models/ includes only models/ and participants/lib/base/;
// - a library (participants/lib/<name>/) includes no participant;
// - a participant (participants/<name>/) includes no other participant;
// - the library folders (models/world, models, participants/lib/*) include each other
//   without a cycle;
// - a participant folder holds only its main and its node (the CLI aside): its logic is a
//   library.
// Edges that break a rule are listed in tests/layering_allowlist.txt; a new one fails here,
// and so does a listed one that is gone (the list only shrinks).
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

// "models/world", "models", "lib:lib/<name>", or "p:<participant>".
std::string component(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string s; std::getline(ss, s, '/');) parts.push_back(s);
  if (parts.size() < 2) return parts.empty() ? "" : parts[0];
  if (parts[0] == "models") return parts[1] == "world" ? "models/world" : "models";
  if (parts[0] != "participants") return parts[0];
  const std::string& p = parts[1];
  if (p == "lib" && parts.size() > 2) return "lib:lib/" + parts[2];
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
  if (from == "lib:lib/base") return "the base layer includes only itself";
  if (from == "models" && to.rfind("models", 0) != 0 && to != "lib:lib/base")
    return "models/ includes only models/ and participants/lib/base/";
  if (from.rfind("lib:", 0) == 0 && to.rfind("p:", 0) == 0) return "a library includes no participant";
  if (from.rfind("p:", 0) == 0 && to.rfind("p:", 0) == 0) return "a participant includes no other participant";
  return "";
}

// Whether `to` reaches `from` in the folder graph (so from -> to closes a cycle).
bool reaches(const std::map<std::string, std::set<std::string>>& graph, const std::string& to, const std::string& from) {
  std::set<std::string> seen;
  std::vector<std::string> stack{to};
  while (!stack.empty()) {
    const std::string c = stack.back();
    stack.pop_back();
    if (c == from) return true;
    if (!seen.insert(c).second) continue;
    const auto it = graph.find(c);
    if (it != graph.end()) stack.insert(stack.end(), it->second.begin(), it->second.end());
  }
  return false;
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
    if (from == to || !is_library(from) || !is_library(to) || !reaches(lib_graph, to, from)) continue;
    broken.insert(e);
    EXPECT_TRUE(allowed.count(e)) << e.first << " -> " << e.second << ": library folders " << from << " and " << to
                                  << " are in a cycle";
  }
  for (const Edge& e : allowed)
    EXPECT_TRUE(broken.count(e)) << "tests/layering_allowlist.txt: '" << e.first << " -> " << e.second
                                 << "' no longer breaks a layer (or is gone): delete the line";
}

TEST(Layering, GivenAParticipantFolderThenItHoldsOnlyItsMainAndItsNode) {
  const std::string root = testing::source_dir();
  const std::set<std::string> allowed{"CMakeLists.txt", "main.cpp", "node.hpp", "node.cpp"};
  int participants = 0;
  for (const auto& dir : fs::directory_iterator(root + "/participants")) {
    const std::string name = dir.path().filename().string();
    if (!dir.is_directory() || name == "lib" || name == "cli") continue;
    ++participants;
    for (const auto& f : fs::directory_iterator(dir.path()))
      EXPECT_TRUE(allowed.count(f.path().filename().string()))
          << "participants/" << name << "/" << f.path().filename().string()
          << ": a participant folder holds its main and its node; move the rest to participants/lib/";
  }
  EXPECT_GE(participants, 7);
}

TEST(Layering, GivenPathsThenComponentsAreTheFolders) {
  EXPECT_EQ(component("models/world/world.hpp"), "models/world");
  EXPECT_EQ(component("models/plant.hpp"), "models");
  EXPECT_EQ(component("participants/lib/dds/dds.hpp"), "lib:lib/dds");
  EXPECT_EQ(component("participants/lib/cascade/pilot.hpp"), "lib:lib/cascade");
  EXPECT_EQ(component("participants/nmpc/node.hpp"), "p:nmpc");
  EXPECT_EQ(rule_broken({"participants/simulator/node.cpp", "participants/mocap_ingest/node.hpp"}),
            "a participant includes no other participant");
  EXPECT_EQ(rule_broken({"participants/lib/nmpc/ocp.hpp", "participants/nmpc/node.hpp"}),
            "a library includes no participant");
  EXPECT_EQ(rule_broken({"participants/nmpc/node.hpp", "participants/lib/dds/dds.hpp"}), "");
  EXPECT_EQ(rule_broken({"models/params.hpp", "participants/lib/base/config.hpp"}), "");
  EXPECT_EQ(rule_broken({"models/plant.hpp", "participants/lib/scene/scene.hpp"}),
            "models/ includes only models/ and participants/lib/base/");
  EXPECT_EQ(rule_broken({"participants/lib/base/config.hpp", "models/params.hpp"}),
            "the base layer includes only itself");
  EXPECT_EQ(rule_broken({"models/world/world.cpp", "models/plant.hpp"}), "the world model includes only itself");
}

TEST(Layering, GivenAFolderGraphThenACycleOfThreeIsFound) {
  const std::map<std::string, std::set<std::string>> g{{"a", {"b"}}, {"b", {"c"}}, {"c", {"a"}}, {"d", {"a"}}};
  EXPECT_TRUE(reaches(g, "b", "a"));   // a -> b closes a -> b -> c -> a
  EXPECT_FALSE(reaches(g, "a", "d"));  // d -> a: nothing leads back to d
}

}  // namespace
}  // namespace vlrr
