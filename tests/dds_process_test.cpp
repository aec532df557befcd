// Multi-process DDS: samples cross real sockets between processes; participants stop
// cleanly on SIGTERM. Each test process uses its own domain id.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <unistd.h>

#include "participants/lib/base/clock.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"
#include "tests/support/type_names.hpp"

#ifndef VLRR_DDS_PEER
#define VLRR_DDS_PEER "vlrr_dds_peer"
#endif

namespace vlrr {
namespace {

using testing::Process;

using testing::local_qos;
std::map<std::string, std::string> test_env() {
  return {{"ROS_DOMAIN_ID", std::to_string(testing::test_domain())}, {"VLRR_QOS_DIR", testing::source_dir() + "/qos"}};
}
dds::QosOptions qos() { return testing::local_qos_options(); }

// GIVEN a peer process publishing every type WHEN typed readers here take them THEN each
// sample arrives and re-serializes to exactly the bytes the peer built from the IDL.
TEST(DdsProcess, GivenPeerPublishingEveryTypeThenTypedReadersReceiveExactContent) {
  dds::Participant p("test_reader", qos());
  std::mutex m;
  std::map<std::string, std::vector<uint8_t>> got;  // ros type -> re-serialized bytes
  auto keep = [&](const std::string& ros_type, std::vector<uint8_t> bytes) {
    std::lock_guard<std::mutex> l(m);
    got.emplace(ros_type, std::move(bytes));
  };
#define VLRR_READ(pkg, Name)                                                                        \
  p.reader<VLRR_PST(pkg, Name)>(topics::probe(#pkg "/msg/" #Name),                                  \
                                [&](const pkg::msg::dds_::Name##_& s, const dds::SampleMeta&) {     \
                                  VLRR_PST(pkg, Name) pst;                                          \
                                  auto& sample = const_cast<pkg::msg::dds_::Name##_&>(s);           \
                                  eprosima::fastrtps::rtps::SerializedPayload_t out(                \
                                      pst.getSerializedSizeProvider(&sample)());                    \
                                  pst.serialize(&sample, &out);                                     \
                                  keep(#pkg "/msg/" #Name, std::vector<uint8_t>(out.data, out.data + out.length)); \
                                });
  VLRR_ALL_TYPES(VLRR_READ)
#undef VLRR_READ
  Process peer({VLRR_DDS_PEER, local_qos()}, test_env());
  const std::size_t n = testing::all_ros_types().size();
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return got.size() == n;
      },
      30.0))
      << "received " << got.size() << " of " << n << " types; peer stderr: " << peer.err();
  const idl::Schema& schema = idl::Schema::builtin();
  uint32_t seed = 1;
  for (const auto& t : testing::all_ros_types()) {
    const auto want = schema.encode(topics::dds_type_name(t), schema.example(topics::dds_type_name(t), seed++));
    std::lock_guard<std::mutex> l(m);
    const auto& have = got[t];
    ASSERT_GE(have.size(), want.size()) << t;
    EXPECT_EQ(std::vector<uint8_t>(have.begin(), have.begin() + static_cast<long>(want.size())), want) << t;
  }
  peer.signal(SIGTERM);
  EXPECT_TRUE(peer.wait(5.0));
  EXPECT_EQ(peer.exit_code(), 0);
}

// GIVEN a typed odometry writer here WHEN `vlrr topic echo /vlrr/odom` runs in another
// process THEN it prints the sample's values as YAML.
TEST(DdsProcess, GivenOdomPublisherThenTopicEchoInAnotherProcessShowsIt) {
  dds::Participant p("test_writer", qos());
  auto& w = p.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom());
  nav_msgs::msg::dds_::Odometry_ odom;
  odom.header().frame_id("world");
  odom.child_frame_id("base_link");
  odom.pose().pose().position().x(-1.42);
  odom.pose().pose().position().y(-1.39);
  odom.pose().pose().position().z(1.0);
  odom.pose().pose().orientation().w(1.0);
  odom.twist().twist().linear().x(0.75);
  Process echo({"vlrr", "topic", "echo", "/vlrr/odom", "--qos", local_qos(), "--count", "1", "--timeout", "30"},
               test_env());
  ASSERT_TRUE(w.wait_for_matched(1, 30.0)) << echo.err();
  // best effort: keep sending until the echo has printed one and exited
  ASSERT_TRUE(testing::eventually(
      [&] {
        w.write(odom);
        return !echo.running();
      },
      30.0));
  EXPECT_EQ(echo.exit_code(), 0) << echo.err();
  const std::string out = echo.out();
  const YAML::Node doc = YAML::Load(out.substr(0, out.find("\n---")));
  EXPECT_EQ(doc["header"]["frame_id"].as<std::string>(), "world");
  EXPECT_EQ(doc["child_frame_id"].as<std::string>(), "base_link");
  EXPECT_DOUBLE_EQ(doc["pose"]["pose"]["position"]["x"].as<double>(), -1.42);
  EXPECT_DOUBLE_EQ(doc["pose"]["pose"]["position"]["y"].as<double>(), -1.39);
  EXPECT_DOUBLE_EQ(doc["twist"]["twist"]["linear"]["x"].as<double>(), 0.75);
}

// GIVEN `vlrr topic pub` in another process WHEN a typed reader here listens THEN the
// YAML values arrive in the typed sample (reliable, transient local: the plan's QoS).
TEST(DdsProcess, GivenTopicPubInAnotherProcessThenTypedReaderReceives) {
  dds::Participant p("test_plan_reader", qos());
  std::mutex m;
  std::vector<vlrr_msgs::msg::dds_::MissionPlan_> plans;
  p.reader<vlrr_msgs::msg::dds_::MissionPlan_PubSubType>(
      topics::mission_plan(), [&](const vlrr_msgs::msg::dds_::MissionPlan_& s, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(m);
        plans.push_back(s);
      });
  Process pub({"vlrr", "topic", "pub", "/vlrr/mission/plan",
               "{request_id: r1, targets: [{label: t1, position: {x: 1.43, y: 0.13, z: 1.0}}], obstacles: [{}, {}]}",
               "--qos", local_qos(), "--once", "--wait", "30"},
              test_env());
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return !plans.empty();
      },
      30.0))
      << pub.err();
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(plans[0].request_id(), "r1");
  ASSERT_EQ(plans[0].targets().size(), 1u);
  EXPECT_DOUBLE_EQ(plans[0].targets()[0].position().x(), 1.43);
  EXPECT_EQ(plans[0].obstacles().size(), 2u);
  EXPECT_TRUE(pub.wait(10.0));
  EXPECT_EQ(pub.exit_code(), 0);
}

// GIVEN a running participant process WHEN it gets SIGTERM (or SIGINT) THEN it exits
// with code 0 within 1 s.
TEST(DdsProcess, GivenRunningParticipantWhenSigtermThenExitsCleanlyWithinOneSecond) {
  for (int sig : {SIGTERM, SIGINT}) {
    dds::Participant p("test_sig", qos());
    auto& w = p.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom());
    Process echo({"vlrr", "topic", "echo", "/vlrr/odom", "--qos", local_qos()}, test_env());
    ASSERT_TRUE(w.wait_for_matched(1, 30.0)) << echo.err();  // it is up and in the domain
    const double t0 = monotonic_s();
    echo.signal(sig);
    ASSERT_TRUE(echo.wait(5.0));
    const double took = monotonic_s() - t0;
    EXPECT_LT(took, 1.0) << "signal " << sig;
    EXPECT_EQ(echo.exit_code(), 0) << echo.err();
  }
}

// GIVEN each shipped participant profile file THEN it loads beside topics.xml and
// every registry profile exists (one process per file, as Fast DDS requires).
TEST(DdsProcess, GivenEveryShippedQosFileThenQosCheckPasses) {
  for (const char* f : {"default.xml", "local.xml", "udp_only.xml", "lab_unicast.xml", "discovery_client.xml",
                        "discovery_super_client.xml"}) {
    Process check({"vlrr", "qos", "check", testing::source_dir() + "/qos/" + f}, test_env());
    ASSERT_TRUE(check.wait(30.0));
    EXPECT_EQ(check.exit_code(), 0) << f << ": " << check.err();
  }
  Process bad({"vlrr", "qos", "check", testing::source_dir() + "/qos/topics.xml"}, test_env());
  ASSERT_TRUE(bad.wait(30.0));
  EXPECT_EQ(bad.exit_code(), 1);
  EXPECT_NE(bad.err().find("no participant profile"), std::string::npos);
}

// GIVEN bad input to the CLI THEN a clear error and a non-zero exit, never a crash.
TEST(DdsProcess, GivenBadCliInputThenClearErrorAndExitCode) {
  Process unknown({"vlrr", "topic", "echo", "/not/a/topic", "--qos", local_qos(), "--wait", "0.2"}, test_env());
  ASSERT_TRUE(unknown.wait(30.0));
  EXPECT_EQ(unknown.exit_code(), 2);
  EXPECT_NE(unknown.err().find("not in the registry"), std::string::npos) << unknown.err();
  Process badval({"vlrr", "topic", "pub", "/vlrr/odom", "{pose: {pose: {position: {x: abc}}}}", "--qos", local_qos(),
                  "--once"},
                 test_env());
  ASSERT_TRUE(badval.wait(30.0));
  EXPECT_EQ(badval.exit_code(), 2);
  EXPECT_NE(badval.err().find("pose.pose.position.x"), std::string::npos) << badval.err();
  Process baddomain({"vlrr", "topic", "list", "--qos", local_qos(), "--wait", "0"},
                    {{"ROS_DOMAIN_ID", "banana"}, {"VLRR_QOS_DIR", testing::source_dir() + "/qos"}});
  ASSERT_TRUE(baddomain.wait(30.0));
  EXPECT_EQ(baddomain.exit_code(), 2);
  EXPECT_NE(baddomain.err().find("ROS_DOMAIN_ID"), std::string::npos) << baddomain.err();
}

// GIVEN an NMPC configuration whose solves cannot fit the 10 ms period (horizon 48: every
// solve stops at the CPU cap) THEN vlrr-nmpc refuses at start, exit code 2, naming the
// measured figures, instead of flying into the cap (issue 18: 2 of 3 targets and 2070 vetoes).
TEST(DdsProcess, GivenNmpcHorizonThatCannotFitThePeriodThenRefusedAtStartWithTheFigures) {
  const std::string cfg = "/tmp/vlrr_test_" + std::to_string(getpid()) + "_nmpc_n48.yaml";
  { std::ofstream(cfg) << "nmpc:\n  ocp:\n    N: 48\n"; }
  Process nmpc({"vlrr-nmpc", "--qos", local_qos(), "--config", cfg}, test_env());
  ASSERT_TRUE(nmpc.wait(60.0));
  EXPECT_EQ(nmpc.exit_code(), 2);
  EXPECT_NE(nmpc.err().find("refused at start"), std::string::npos) << nmpc.err();
  EXPECT_NE(nmpc.err().find("N 48"), std::string::npos) << nmpc.err();
  EXPECT_NE(nmpc.err().find("control period"), std::string::npos) << nmpc.err();
  std::remove(cfg.c_str());
}

}  // namespace
}  // namespace vlrr
