// vlrr-foxglove-bridge judged by Foxglove's own client (tests/npm/foxglove_check.mjs:
// @foxglove/ws-protocol, @foxglove/rosmsg, @foxglove/rosmsg2-serialization) during a real
// mission over DDS, with a second client that hangs; and the Foxglove layout of the
// repository (foxglove/vlrr.json) names only registry topics and panels Foxglove has.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"

namespace vlrr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Process;

// A TCP port nobody listens on now.
int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return json::parse(in, nullptr, false);
}

// The JSON on the last line of a mission's stdout.
json mission_json(const std::string& out) {
  const auto nl = out.rfind("\n{");
  return json::parse(nl == std::string::npos ? out : out.substr(nl + 1), nullptr, false);
}

// GIVEN `vlrr mission run --foxglove-port P` of scene 1 over DDS WHEN Foxglove's client
// watches /vlrr/odom, /vlrr/markers, /vlrr/control/approved and /vlrr/sim/truth, and a second
// client subscribes to everything and stops reading THEN the mission flies every target, the
// bridge offers no capability, every channel's schema parses and every frame decodes, odometry
// comes near its 200 Hz and matches the simulator's truth at the same stamps, the markers are
// perception's, the approved commands reach the client near their 100 Hz; and the vehicle's
// approved commands keep their rate with no gap while the hanging client is connected.
// (The slowest part: one mission, about 12 s.)
TEST(FoxgloveBridge, GivenMissionWhenWatchedThenFoxgloveClientDecodesLiveTopicsAndAHangingClientCostsNothing) {
  const std::string root = "/tmp/vlrr_foxglove_" + std::to_string(getpid());
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string port = std::to_string(free_tcp_port());
  const std::string url = "ws://127.0.0.1:" + port;
  Process mission({"vlrr", "mission", "run", "--scene", testing::source_dir() + "/scenes/scene1.yaml", "--out",
                   root + "/mission", "--domain", std::to_string(testing::test_domain()), "--json", "--no-plots",
                   "--timeout", "40", "--foxglove-port", port});
  const std::string script = testing::source_dir() + "/tests/npm/foxglove_check.mjs";
  Process watcher({VLRR_NODE, script, "--url", url, "--out", root + "/watcher.json", "--topics",
                   "/vlrr/odom,/vlrr/markers,/vlrr/control/approved,/vlrr/sim/truth", "--max-seconds", "150"});
  Process hanging({VLRR_NODE, script, "--url", url, "--out", root + "/hanging.json", "--stall", "--max-seconds", "150"});
  ASSERT_TRUE(mission.wait(180.0)) << "vlrr mission run did not finish";
  ASSERT_TRUE(watcher.wait(30.0)) << "the watching client did not see the bridge close";
  hanging.signal(SIGTERM);
  hanging.wait(10.0);

  const json m = mission_json(mission.out());
  ASSERT_TRUE(m.is_object()) << mission.out() << mission.err();
  EXPECT_TRUE(m.value("success", false)) << m.dump(2);
  EXPECT_EQ(m.value("targets_reached", -1), 3);
  EXPECT_EQ(m.value("collisions", -1), 0);
  // The vehicle's commands, with the hanging client connected all along: 100 Hz, no gap.
  EXPECT_GT(m.value("approved_rate_hz", 0.0), 90.0) << m.dump(2);
  EXPECT_LT(m.value("approved_max_gap_s", 9.0), 0.1) << m.dump(2);

  EXPECT_EQ(watcher.exit_code(), 0) << watcher.out() << watcher.err();
  const json w = read_json(root + "/watcher.json");
  ASSERT_TRUE(w.is_object()) << watcher.err();
  EXPECT_EQ(w["server"]["capabilities"], json::array());
  const std::set<std::string> channels = w["channels"].get<std::set<std::string>>();
  for (const char* t : {"/vlrr/odom", "/vlrr/markers", "/vlrr/control/approved", "/vlrr/sim/truth", "/vlrr/mission/plan",
                        "/vlrr/safety/status", "/vlrr/nmpc/status"})
    EXPECT_TRUE(channels.count(t)) << t << " not advertised; advertised: " << w["channels"].dump();
  const json& topics = w["topics"];
  ASSERT_TRUE(topics.contains("/vlrr/odom")) << w.dump();
  EXPECT_GT(topics["/vlrr/odom"]["count"].get<int>(), 500);
  EXPECT_GT(topics["/vlrr/odom"]["rate_hz"].get<double>(), 150.0);
  EXPECT_LT(topics["/vlrr/odom"]["rate_hz"].get<double>(), 230.0);
  EXPECT_EQ(topics["/vlrr/odom"]["last"]["child_frame_id"], "base_link");
  ASSERT_TRUE(topics.contains("/vlrr/markers")) << w.dump();
  EXPECT_GE(topics["/vlrr/markers"]["last"]["markers"].size(), 4u);  // 3 targets and the obstacles
  ASSERT_TRUE(topics.contains("/vlrr/control/approved")) << w.dump();
  EXPECT_GT(topics["/vlrr/control/approved"]["rate_hz"].get<double>(), 80.0);
  EXPECT_EQ(topics["/vlrr/control/approved"]["last"]["force_newton"].size(), 4u);
  ASSERT_TRUE(w["odom_vs_truth"].is_object()) << w.dump();
  EXPECT_GT(w["odom_vs_truth"]["pairs"].get<int>(), 300);
  EXPECT_LT(w["odom_vs_truth"]["median_m"].get<double>(), 0.02);
  EXPECT_LT(w["odom_vs_truth"]["max_m"].get<double>(), 0.1);

  // The bridge's own account: the hanging client's frames dropped, not waited for.
  std::ifstream log(root + "/mission/logs/foxglove_bridge.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("serving foxglove.websocket.v1 on ws://127.0.0.1:" + port), std::string::npos) << text;
  // Its final account names both clients, still connected at the end. (A mission's traffic,
  // about 1 MB, fits the loopback socket buffers of the hanging client, so nothing needed
  // dropping here; the bounded queue is tested in participants/lib/foxglove.)
  const std::regex line(R"(client \S+: \d+ subscriptions, \d+ sent, \d+ dropped)");
  const auto accounts = std::distance(std::sregex_iterator(text.begin(), text.end(), line), std::sregex_iterator());
  EXPECT_EQ(accounts, 2) << text;
  if (!HasFailure()) fs::remove_all(root);
}

// Every topic a layout names, with the panel it is in: "topic", "imageTopic", "topicPath" and
// "value" (message paths "/topic.field") anywhere in a panel's config.
void collect_topics(const json& v, const std::string& panel, std::vector<std::pair<std::string, std::string>>& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (it.value().is_string() &&
          (it.key() == "topic" || it.key() == "imageTopic" || it.key() == "topicPath" || it.key() == "value")) {
        const std::string s = it.value().get<std::string>();
        if (!s.empty() && s[0] == '/') out.emplace_back(panel, s.substr(0, s.find_first_of(".{[")));
      }
      collect_topics(it.value(), panel, out);
    }
    // The 3D panel keys its topics by name.
    if (v.contains("topics") && v["topics"].is_object())
      for (auto it = v["topics"].begin(); it != v["topics"].end(); ++it) out.emplace_back(panel, it.key());
  } else if (v.is_array()) {
    for (const auto& e : v) collect_topics(e, panel, out);
  }
}

// GIVEN foxglove/vlrr.json THEN it is a Foxglove layout whose panels are of types Foxglove has,
// each placed in the layout tree, and every topic it names is a registry topic.
TEST(FoxgloveLayout, GivenTheLayoutThenOnlyRegistryTopicsAndKnownPanels) {
  const json l = read_json(testing::source_dir() + "/foxglove/vlrr.json");
  ASSERT_TRUE(l.is_object()) << "foxglove/vlrr.json is not JSON";
  ASSERT_TRUE(l.contains("configById") && l["configById"].is_object());
  ASSERT_TRUE(l.contains("layout"));
  const std::set<std::string> panels = {"3D", "Plot", "Image", "RawMessages", "StateTransitions", "Table", "Log",
                                        "Indicator", "Gauge", "DiagnosticSummary", "TopicGraph"};
  std::set<std::string> registry;
  for (const auto& t : topics::all()) registry.insert(t.ros_name);
  std::vector<std::pair<std::string, std::string>> named;
  std::set<std::string> types;
  for (auto it = l["configById"].begin(); it != l["configById"].end(); ++it) {
    const std::string type = it.key().substr(0, it.key().find('!'));
    EXPECT_TRUE(panels.count(type)) << it.key() << ": not a Foxglove panel type";
    types.insert(type);
    EXPECT_NE(l["layout"].dump().find("\"" + it.key() + "\""), std::string::npos) << it.key() << " is not in the layout";
    collect_topics(it.value(), it.key(), named);
  }
  for (const char* t : {"3D", "Plot", "Image"}) EXPECT_TRUE(types.count(t)) << "no " << t << " panel";
  ASSERT_FALSE(named.empty());
  for (const auto& [panel, topic] : named) EXPECT_TRUE(registry.count(topic)) << panel << " names " << topic << ", not a registry topic";
}

}  // namespace
}  // namespace vlrr
