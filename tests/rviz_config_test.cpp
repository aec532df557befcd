// The shipped rviz2 config (rviz/vlrr.rviz) names only registry topics, and asks for a QoS
// their writers offer (a RELIABLE display on a BEST_EFFORT writer would show nothing).
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"

namespace vlrr {
namespace {

struct Subscription {
  std::string display, topic, reliability, durability;
};

void collect(const YAML::Node& n, const std::string& display, std::vector<Subscription>& out) {
  if (n.IsSequence()) {
    for (const auto& e : n) collect(e, display, out);
  } else if (n.IsMap()) {
    const std::string name = n["Name"] && n["Name"].IsScalar() ? n["Name"].as<std::string>() : display;
    if (n["Topic"] && n["Topic"].IsMap() && n["Topic"]["Value"]) {
      const auto& t = n["Topic"];
      out.push_back({name, t["Value"].as<std::string>(), t["Reliability Policy"].as<std::string>(""),
                     t["Durability Policy"].as<std::string>("")});
    }
    for (const auto& kv : n) collect(kv.second, name, out);
  }
}

TEST(RvizConfig, GivenShippedConfigThenEveryTopicIsInTheRegistryWithACompatibleQos) {
  const YAML::Node cfg = YAML::LoadFile(testing::source_dir() + "/rviz/vlrr.rviz");
  ASSERT_TRUE(dds::load_profiles(testing::source_dir() + "/qos/topics.xml"));
  std::vector<Subscription> subs;
  collect(cfg, "", subs);
  ASSERT_GE(subs.size(), 5u);
  for (const auto& s : subs) {
    const auto spec = topics::find(s.topic);
    ASSERT_TRUE(spec) << s.display << ": " << s.topic << " is not a registry topic";
    eprosima::fastrtps::PublisherAttributes w;
    ASSERT_EQ(eprosima::fastrtps::xmlparser::XMLProfileManager::fillPublisherAttributes(spec->profile, w, false),
              eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK);
    const bool reliable = w.qos.m_reliability.kind == eprosima::fastrtps::RELIABLE_RELIABILITY_QOS;
    const bool transient = w.qos.m_durability.kind != eprosima::fastrtps::VOLATILE_DURABILITY_QOS;
    EXPECT_TRUE(s.reliability == "Best Effort" || (s.reliability == "Reliable" && reliable))
        << s.display << ": asks '" << s.reliability << "' of " << s.topic << " (" << spec->profile << ")";
    EXPECT_TRUE(s.durability == "Volatile" || (s.durability == "Transient Local" && transient))
        << s.display << ": asks '" << s.durability << "' of " << s.topic << " (" << spec->profile << ")";
  }
  // The TF display reads /tf and /tf_static; the fixed frame is the stack's world frame.
  EXPECT_TRUE(topics::find("/tf"));
  EXPECT_TRUE(topics::find("/tf_static"));
  EXPECT_EQ(cfg["Visualization Manager"]["Global Options"]["Fixed Frame"].as<std::string>(), "world");
}

}  // namespace
}  // namespace vlrr
