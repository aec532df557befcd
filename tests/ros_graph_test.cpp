// The ROS 2 graph: a stack participant in its own process (vlrr-safety-monitor) publishes
// ros_discovery_info as rmw does. A plain Fast DDS participant here, reading it as a ROS 2
// tool would, finds the node's namespace and name, and exactly the Gids of the readers and
// writers that DDS discovery reports for that participant; in both Gid layouts. Also the
// participant's USER_DATA and the layout helpers.
#include <gtest/gtest.h>
#include <signal.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <set>
#include <thread>

#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/dds/ros_graph.hpp"
#include "rmw_dds_common/iron/IronParticipantEntitiesInfoPubSubTypes.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"

namespace vlrr {
namespace {

namespace fdds = eprosima::fastdds::dds;
using testing::Process;
using Prefix = std::array<uint8_t, 12>;

Prefix prefix_of(const dds::Guid& g) {
  Prefix p{};
  std::memcpy(p.data(), g.data(), 12);
  return p;
}

// What a ROS 2 tool sees: discovery (participants, writers, readers) and the last
// ros_discovery_info sample of each participant, Gids cut to their 16 GUID bytes.
struct GraphNode {
  std::string ns, name;
  std::vector<dds::Guid> readers, writers;
  std::vector<uint8_t> gid_padding;  // bytes after the 16 GUID bytes (Humble: 8 zeros)
};
class Observer : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    const auto g = dds::guid_bytes(i.info.m_guid);
    user_data[prefix_of(g)] = std::string(i.info.m_userData.begin(), i.info.m_userData.end());
  }
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    writers[dds::guid_bytes(i.info.guid())] = i.info.topicName().to_string();
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& i) override {
    std::lock_guard<std::mutex> l(m);
    readers[dds::guid_bytes(i.info.guid())] = i.info.topicName().to_string();
  }
  // Entities of the participant with `prefix`, the graph topic's own writer and reader left out.
  std::set<dds::Guid> of(const std::map<dds::Guid, std::string>& all, const Prefix& prefix) const {
    std::set<dds::Guid> s;
    for (const auto& [g, topic] : all)
      if (prefix_of(g) == prefix && topic != dds::kRosDiscoveryInfoTopic) s.insert(g);
    return s;
  }
  // The DDS topic names of those entities.
  std::set<std::string> topics_of(const std::map<dds::Guid, std::string>& all, const Prefix& prefix) const {
    std::set<std::string> s;
    for (const auto& g : of(all, prefix)) s.insert(all.at(g));
    return s;
  }
  bool has_graph_writer(const Prefix& prefix) const {
    for (const auto& [g, topic] : writers)
      if (prefix_of(g) == prefix && topic == dds::kRosDiscoveryInfoTopic) return true;
    return false;
  }
  std::mutex m;
  std::map<Prefix, std::string> user_data;
  std::map<dds::Guid, std::string> writers, readers;
  std::map<Prefix, GraphNode> graph;  // by participant prefix (from the Gid)
};

template <class Info>
class GraphReader : public fdds::DataReaderListener {
 public:
  explicit GraphReader(Observer& o) : o_(o) {}
  void on_data_available(fdds::DataReader* r) override {
    Info info;
    fdds::SampleInfo si;
    while (r->take_next_sample(&info, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data || info.node_entities_info_seq().size() != 1) continue;
      const auto& n = info.node_entities_info_seq()[0];
      GraphNode g;
      g.ns = n.node_namespace().to_string();
      g.name = n.node_name().to_string();
      auto cut = [&](const auto& gid) {
        dds::Guid out{};
        std::memcpy(out.data(), gid.data().data(), 16);
        g.gid_padding.assign(gid.data().begin() + 16, gid.data().end());
        return out;
      };
      for (const auto& x : n.reader_gid_seq()) g.readers.push_back(cut(x));
      for (const auto& x : n.writer_gid_seq()) g.writers.push_back(cut(x));
      const Prefix p = prefix_of(cut(info.gid()));
      std::lock_guard<std::mutex> l(o_.m);
      o_.graph[p] = g;
    }
  }

 private:
  Observer& o_;
};

// A plain Fast DDS participant with a ros_discovery_info reader of layout PST.
template <class PST>
struct Tool {
  Observer observer;
  GraphReader<typename PST::type> listener{observer};
  fdds::DomainParticipant* participant = nullptr;
  Tool() {
    const std::string qos = testing::source_dir() + "/qos";
    EXPECT_TRUE(dds::load_profiles(qos + "/topics.xml"));
    EXPECT_TRUE(dds::load_profiles(qos + "/local.xml"));
    auto* f = fdds::DomainParticipantFactory::get_instance();
    participant = f->create_participant_with_profile(testing::test_domain(), "vlrr_participant", &observer,
                                                     fdds::StatusMask::none());
    EXPECT_NE(participant, nullptr);
    fdds::TypeSupport ts(new PST());
    ts->setName(dds::kParticipantEntitiesInfoType);
    ts->auto_fill_type_information(false);
    ts->auto_fill_type_object(false);
    ts.register_type(participant);
    auto* topic = participant->create_topic(dds::kRosDiscoveryInfoTopic, dds::kParticipantEntitiesInfoType,
                                            fdds::TOPIC_QOS_DEFAULT);
    auto* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    EXPECT_NE(sub->create_datareader_with_profile(topic, "reliable_transient_local", &listener), nullptr);
  }
  ~Tool() {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

std::vector<std::string> monitor_argv(const std::string& layout) {
  return {"vlrr-safety-monitor", "--qos", testing::local_qos(), "--domain",
          std::to_string(testing::test_domain()), "--log-level", "warn", "--ros-graph", layout};
}

// The participant prefix of the process whose USER_DATA says enclave (the stack's, not ours).
std::optional<Prefix> remote_prefix(Observer& o, fdds::DomainParticipant* self) {
  const Prefix mine = prefix_of(dds::guid_bytes(self->guid()));
  std::lock_guard<std::mutex> l(o.m);
  for (const auto& [p, ud] : o.user_data)
    if (p != mine && o.graph.count(p)) return p;
  return std::nullopt;
}

// What the registry says the safety monitor reads and writes (DDS names).
std::pair<std::set<std::string>, std::set<std::string>> monitor_topics() {
  std::set<std::string> readers, writers;
  for (const auto& t : topics::all()) {
    if (t.writer == "safety_monitor") writers.insert(topics::dds_topic_name(t.ros_name));
    if (std::find(t.readers.begin(), t.readers.end(), "safety_monitor") != t.readers.end())
      readers.insert(topics::dds_topic_name(t.ros_name));
  }
  return {readers, writers};
}

template <class PST>
void check_graph(const std::string& layout, std::size_t gid_padding) {
  const auto [want_readers, want_writers] = monitor_topics();
  ASSERT_GE(want_readers.size(), 3u);
  ASSERT_GE(want_writers.size(), 2u);
  Tool<PST> tool;
  Process mon(monitor_argv(layout));
  std::optional<Prefix> prefix;
  // GIVEN the monitor has made every entity the registry gives it WHEN discovery and the
  // graph agree THEN pass.
  const bool agreed = testing::eventually(
      [&] {
        prefix = remote_prefix(tool.observer, tool.participant);
        if (!prefix) return false;
        std::lock_guard<std::mutex> l(tool.observer.m);
        const auto& g = tool.observer.graph.at(*prefix);
        const auto readers = tool.observer.of(tool.observer.readers, *prefix);
        const auto writers = tool.observer.of(tool.observer.writers, *prefix);
        return tool.observer.topics_of(tool.observer.readers, *prefix) == want_readers &&
               tool.observer.topics_of(tool.observer.writers, *prefix) == want_writers &&
               std::set<dds::Guid>(g.readers.begin(), g.readers.end()) == readers &&
               std::set<dds::Guid>(g.writers.begin(), g.writers.end()) == writers;
      },
      30.0);
  ASSERT_TRUE(prefix) << "no ros_discovery_info from the monitor; stderr: " << mon.err();
  std::lock_guard<std::mutex> l(tool.observer.m);
  const auto& g = tool.observer.graph.at(*prefix);
  EXPECT_TRUE(agreed) << "graph lists " << g.readers.size() << " readers, " << g.writers.size()
                      << " writers; discovery: " << tool.observer.of(tool.observer.readers, *prefix).size() << ", "
                      << tool.observer.of(tool.observer.writers, *prefix).size();
  EXPECT_EQ(g.ns, "/vlrr");
  EXPECT_EQ(g.name, "safety_monitor");
  EXPECT_EQ(g.readers.size(), want_readers.size());
  EXPECT_EQ(g.writers.size(), want_writers.size());
  EXPECT_EQ(g.readers.size(), std::set<dds::Guid>(g.readers.begin(), g.readers.end()).size()) << "duplicate gids";
  EXPECT_EQ(g.gid_padding, std::vector<uint8_t>(gid_padding, 0));
  EXPECT_EQ(tool.observer.user_data.at(*prefix), "enclave=/;");
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(10.0));
}

TEST(RosGraph, GivenHumbleLayoutThenPlainReaderSeesNodeAndGidsEqualToDiscoveredGuids) {
  check_graph<rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType>("humble", 8);
}

TEST(RosGraph, GivenIronLayoutThenPlainReaderSeesNodeAndSixteenByteGids) {
  check_graph<rmw_dds_common::iron::dds_::ParticipantEntitiesInfo_PubSubType>("iron", 0);
}

// GIVEN --ros-graph off WHEN the monitor runs THEN its writers are discovered but no graph writer.
TEST(RosGraph, GivenGraphOffThenNoDiscoveryInfoWriter) {
  Tool<rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType> tool;
  Process mon(monitor_argv("off"));
  const Prefix mine = prefix_of(dds::guid_bytes(tool.participant->guid()));
  std::optional<Prefix> other;
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(tool.observer.m);
        for (const auto& [g, topic] : tool.observer.writers)
          if (prefix_of(g) != mine && topic == "rt/vlrr/safety/status") other = prefix_of(g);
        return other.has_value();
      },
      30.0))
      << mon.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::lock_guard<std::mutex> l(tool.observer.m);
  EXPECT_FALSE(tool.observer.has_graph_writer(*other));
  EXPECT_EQ(tool.observer.graph.count(*other), 0u);
  mon.signal(SIGTERM);
  EXPECT_TRUE(mon.wait(10.0));
}

TEST(RosGraph, GivenNamesThenUserDataAndNodeNamesAreRmwStyle) {
  const auto ud = dds::ros_user_data("");
  EXPECT_EQ(std::string(ud.begin(), ud.end()), "enclave=/;");
  const auto ud2 = dds::ros_user_data("/vlrr/nmpc");
  EXPECT_EQ(std::string(ud2.begin(), ud2.end()), "enclave=/vlrr/nmpc;");
  EXPECT_EQ(dds::ros_node_name("mocap-ingest"), "mocap_ingest");
  EXPECT_EQ(dds::ros_node_name("9lives"), "_9lives");
  EXPECT_EQ(dds::ros_node_name(""), "_");
  EXPECT_THROW(dds::RosGraph::layout_of("jazzy"), ConfigError);
  EXPECT_EQ(dds::RosGraph::layout_of("iron"), dds::RosGraph::Layout::Iron);
}

// GIVEN a participant of our runtime in this process WHEN it makes writers and readers
// THEN each one republishes the node (in-process check of the update on every creation).
TEST(RosGraph, GivenParticipantThenEveryEntityCreationIsListed) {
  Tool<rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_PubSubType> tool;
  dds::QosOptions q = testing::local_qos_options();
  q.ros_namespace = "/lab";
  dds::Participant p("graph-probe", q);
  auto& w1 = p.raw_writer(topics::probe("std_msgs/msg/String"));
  auto& w2 = p.raw_writer(topics::odom());
  auto& r1 = p.raw_reader(topics::mission_plan(), [](const dds::RawSample&, const dds::SampleMeta&) {});
  const Prefix prefix = prefix_of(dds::guid_bytes(p.raw()->guid()));
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(tool.observer.m);
        auto it = tool.observer.graph.find(prefix);
        return it != tool.observer.graph.end() && it->second.writers.size() == 2 && it->second.readers.size() == 1;
      },
      20.0));
  std::lock_guard<std::mutex> l(tool.observer.m);
  EXPECT_EQ(tool.observer.graph.at(prefix).ns, "/lab");
  EXPECT_EQ(tool.observer.graph.at(prefix).name, "graph_probe");
  const auto& g = tool.observer.graph.at(prefix);
  EXPECT_EQ(g.writers, (std::vector<dds::Guid>{dds::guid_bytes(w1.raw()->guid()), dds::guid_bytes(w2.raw()->guid())}));
  EXPECT_EQ(g.readers, std::vector<dds::Guid>{dds::guid_bytes(r1.raw()->guid())});
}

}  // namespace
}  // namespace vlrr
