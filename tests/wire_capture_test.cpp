// Wire capture: what a ROS 2 tool (or Wireshark) sees of the stack's discovery. tshark
// captures loopback UDP on this test's own domain's ports while a participant of our runtime
// offers a writer and a reader of every registry topic (qos/udp_only.xml: nothing in
// shared memory) and `vlrr topic echo` in another process discovers them. The RTPS
// dissector's SEDP data must show each topic as rt/<name> with its ROS 2 DDS type name
// and the reliability and durability of its profile in qos/topics.xml. Prints the table.
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <iomanip>
#include <thread>
#include <iostream>
#include <nlohmann/json.hpp>

#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"

namespace vlrr {
namespace {

using nlohmann::json;
using testing::Process;

// One endpoint announced by SEDP, as the dissector decoded it.
struct Announced {
  std::string topic, type;
  bool writer = false;
  int reliability = -1;  // RTPS: 1 best effort, 2 reliable; -1 absent
  int durability = -1;   // RTPS: 0 volatile, 1 transient local; -1 absent
};

// The first value of `key` anywhere under `n` (tshark -T json, --no-duplicate-keys).
const json* find_key(const json& n, const std::string& key) {
  if (n.is_object()) {
    if (auto it = n.find(key); it != n.end()) return &*it;
    for (const auto& [k, v] : n.items())
      if (const json* f = find_key(v, key)) return f;
  } else if (n.is_array()) {
    for (const auto& v : n)
      if (const json* f = find_key(v, key)) return f;
  }
  return nullptr;
}
std::string text(const json* v) {
  if (!v) return {};
  return v->is_array() ? v->front().get<std::string>() : v->get<std::string>();
}

// Every submessage tree (rtps.sm.id_tree) of every packet that carries a topic name.
void collect(const json& n, std::vector<Announced>& out) {
  if (n.is_array()) {
    for (const auto& v : n) collect(v, out);
    return;
  }
  if (!n.is_object()) return;
  for (const auto& [k, v] : n.items()) {
    if (k != "rtps.sm.id_tree") {
      collect(v, out);
      continue;
    }
    for (const auto& sm : v.is_array() ? v : json::array({v})) {
      Announced a;
      a.topic = text(find_key(sm, "rtps.param.topicName"));
      if (a.topic.empty()) continue;
      a.type = text(find_key(sm, "rtps.param.typeName"));
      const std::string wr = text(find_key(sm, "rtps.sm.wrEntityId"));
      a.writer = wr == "0x000003c2";  // SEDP publications writer; 0x000004c2: subscriptions
      if (const json* r = find_key(sm, "rtps.reliability_kind")) a.reliability = std::stoi(text(r), nullptr, 0);
      if (const json* d = find_key(sm, "rtps.durability")) a.durability = std::stoi(text(d), nullptr, 0);
      out.push_back(a);
    }
  }
}

// What qos/topics.xml promises for a profile, in RTPS wire values.
std::pair<int, int> promised(const std::string& profile, bool writer) {
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  using eprosima::fastrtps::xmlparser::XMLP_ret;
  int rel = -1, dur = -1;
  if (writer) {
    eprosima::fastrtps::PublisherAttributes a;
    EXPECT_EQ(XMLProfileManager::fillPublisherAttributes(profile, a, false), XMLP_ret::XML_OK) << profile;
    rel = a.qos.m_reliability.kind == eprosima::fastrtps::RELIABLE_RELIABILITY_QOS ? 2 : 1;
    dur = a.qos.m_durability.kind == eprosima::fastrtps::VOLATILE_DURABILITY_QOS ? 0 : 1;
  } else {
    eprosima::fastrtps::SubscriberAttributes a;
    EXPECT_EQ(XMLProfileManager::fillSubscriberAttributes(profile, a, false), XMLP_ret::XML_OK) << profile;
    rel = a.qos.m_reliability.kind == eprosima::fastrtps::RELIABLE_RELIABILITY_QOS ? 2 : 1;
    dur = a.qos.m_durability.kind == eprosima::fastrtps::VOLATILE_DURABILITY_QOS ? 0 : 1;
  }
  return {rel, dur};
}

const char* rel_name(int r) { return r == 2 ? "RELIABLE" : r == 1 ? "BEST_EFFORT" : "?"; }
const char* dur_name(int d) { return d == 1 ? "TRANSIENT_LOCAL" : d == 0 ? "VOLATILE" : "?"; }

// GIVEN a writer and a reader of every registry topic WHEN tshark decodes the discovery
// traffic on loopback THEN every topic appears as rt/<name> with its type, reliability and
// durability as its profile says, for writers and readers alike.
TEST(WireCapture, GivenEveryRegistryTopicThenSedpOnTheWireMatchesRegistryAndProfiles) {
  const int domain = testing::test_domain();
  const int base = 7400 + 250 * domain;  // RTPS port mapping: PB + DG * domain
  const std::string pcap = "/tmp/vlrr_wire_" + std::to_string(getpid()) + ".pcapng";
  const std::string filter = "udp portrange " + std::to_string(base) + "-" + std::to_string(base + 249);
  Process capture({"/usr/bin/tshark", "-i", "lo", "-f", filter, "-w", pcap});
  ASSERT_TRUE(testing::eventually([&] { return capture.err().find("Capturing on") != std::string::npos; }, 20.0))
      << "tshark did not start capturing: " << capture.err();

  dds::QosOptions q;
  q.qos_file = testing::source_dir() + "/qos/udp_only.xml";
  q.domain = domain;
  {
    dds::Participant p("wire_probe", q);
    dds::Writer<dds::RawSample>* odom = nullptr;
    for (const auto& t : topics::all()) {
      auto& w = p.raw_writer(t);
      if (t.ros_name == topics::odom().ros_name) odom = &w;
      p.raw_reader(t, [](const dds::RawSample&, const dds::SampleMeta&) {});
    }
    // A ROS-style tool in another process: once it matched, SEDP has crossed the wire.
    Process echo({"vlrr", "topic", "echo", topics::odom().ros_name, "--qos", q.qos_file, "--domain",
                  std::to_string(domain), "--count", "1", "--timeout", "30"});
    ASSERT_TRUE(odom->wait_for_matched(1, 30.0)) << echo.err();
    dds::RawSample sample;
    sample.bytes = idl::Schema::builtin().encode(topics::dds_type_name(topics::odom().ros_type), YAML::Node());
    ASSERT_TRUE(testing::eventually(
        [&] {
          odom->write(sample);  // best effort: until the echo has one
          return !echo.running();
        },
        30.0));
    EXPECT_EQ(echo.exit_code(), 0) << echo.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last acknowledgements
  }
  capture.signal(SIGINT);
  ASSERT_TRUE(capture.wait(20.0));

  Process decode({"/usr/bin/tshark", "-r", pcap, "--enable-heuristic", "rtps_udp", "-Y", "rtps.param.topicName",
                  "-T", "json", "--no-duplicate-keys"});
  ASSERT_TRUE(decode.wait(60.0));
  std::remove(pcap.c_str());
  ASSERT_EQ(decode.exit_code(), 0) << decode.err();
  const json packets = json::parse(decode.out(), nullptr, false);
  ASSERT_FALSE(packets.is_discarded()) << "tshark -T json output does not parse";
  std::vector<Announced> seen;
  collect(packets, seen);

  std::ostringstream table;
  table << std::left << std::setw(34) << "DDS topic" << std::setw(44) << "type" << std::setw(8) << "kind"
        << std::setw(13) << "reliability" << "durability\n";
  for (const auto& t : topics::all()) {
    for (bool writer : {true, false}) {
      const std::string dds_topic = topics::dds_topic_name(t.ros_name);
      const auto it = std::find_if(seen.begin(), seen.end(),
                                   [&](const Announced& a) { return a.topic == dds_topic && a.writer == writer; });
      ASSERT_NE(it, seen.end()) << dds_topic << (writer ? " writer" : " reader") << " not in the capture";
      const auto [rel, dur] = promised(t.profile, writer);
      EXPECT_EQ(it->type, topics::dds_type_name(t.ros_type)) << dds_topic;
      EXPECT_EQ(it->reliability, rel) << dds_topic << (writer ? " writer" : " reader") << " (" << t.profile << ")";
      EXPECT_EQ(it->durability, dur) << dds_topic << " (" << t.profile << ")";
      table << std::setw(34) << it->topic << std::setw(44) << it->type << std::setw(8) << (writer ? "writer" : "reader")
            << std::setw(13) << rel_name(it->reliability) << dur_name(it->durability) << "\n";
    }
  }
  std::cout << "SEDP on the wire (tshark, domain " << domain << "):\n" << table.str();
}

}  // namespace
}  // namespace vlrr
