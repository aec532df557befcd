// Cross-vendor interop: Fast DDS here, Eclipse Cyclone DDS in another process (its own
// types from idl/ by idlc), on qos/udp_only.xml and a domain of this test's own. Samples
// cross both ways and arrive with every field equal: each side decodes with its own code
// (Cyclone's generated C; our IDL schema reader), and the test compares field by field.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"

namespace vlrr {
namespace {

using nlohmann::json;
using testing::Process;

dds::QosOptions udp_qos() {
  dds::QosOptions q;
  q.qos_file = testing::source_dir() + "/qos/udp_only.xml";
  q.domain = testing::test_domain();
  return q;
}

std::vector<std::string> peer_argv(std::vector<std::string> extra = {}) {
  std::vector<std::string> a{VLRR_CYCLONE_PEER, "--config", VLRR_CYCLONE_CONFIG, "--domain",
                             std::to_string(testing::test_domain())};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// A YAML value of `type` (scalars as text) to typed JSON, guided by the IDL schema.
json to_json(const idl::Schema& schema, const idl::Type& t, const YAML::Node& n) {
  using K = idl::Type::Kind;
  using P = idl::Prim;
  switch (t.kind) {
    case K::Struct: {
      json o = json::object();
      for (const auto& f : schema.find(t.struct_name)->fields) o[f.name] = to_json(schema, f.type, n[f.name]);
      return o;
    }
    case K::Sequence:
    case K::Array: {
      json a = json::array();
      for (std::size_t i = 0; i < n.size(); ++i) a.push_back(to_json(schema, *t.element, n[i]));
      return a;
    }
    case K::Primitive: break;
  }
  switch (t.prim) {
    case P::String: return n.as<std::string>();
    case P::Bool: return n.as<bool>();
    case P::Float:
    case P::Double: return n.as<double>();
    case P::Int8:
    case P::Int16:
    case P::Int32:
    case P::Int64: return n.as<int64_t>();
    default: return n.as<uint64_t>();
  }
}
json to_json(const std::string& ros_type, const YAML::Node& n) {
  const auto& schema = idl::Schema::builtin();
  idl::Type t;
  t.kind = idl::Type::Kind::Struct;
  t.struct_name = topics::dds_type_name(ros_type);
  return to_json(schema, t, n);
}

// The peer's JSON lines so far (a partial last line is skipped).
std::vector<json> lines_of(const std::string& out) {
  std::vector<json> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_discarded()) v.push_back(j);
  }
  return v;
}
std::optional<json> first_on(const Process& peer, const std::string& topic) {
  for (const auto& j : lines_of(peer.out()))
    if (j.value("topic", "") == topic) return j.at("data");
  return std::nullopt;
}

// GIVEN Fast DDS writers of odometry (best effort, streaming), the mission plan and the
// safety status (reliable, transient local, written before the peer exists) WHEN a
// Cyclone DDS process subscribes THEN it receives each, every field equal to what was sent.
TEST(CycloneInterop, GivenFastDdsWritersThenCyclonePeerReceivesIdenticalSamples) {
  const auto& schema = idl::Schema::builtin();
  dds::Participant p("fast_writer", udp_qos());
  struct Stream {
    explicit Stream(const topics::TopicSpec& s) : spec(s) {}
    const topics::TopicSpec& spec;
    dds::Writer<dds::RawSample>* writer = nullptr;
    YAML::Node value;
    dds::RawSample bytes;
  };
  std::vector<Stream> streams{Stream(topics::odom()), Stream(topics::mission_plan()), Stream(topics::safety_status())};
  uint32_t seed = 11;
  for (auto& s : streams) {
    const std::string type = topics::dds_type_name(s.spec.ros_type);
    s.value = schema.example(type, seed++, 3);
    s.bytes.bytes = schema.encode(type, s.value);
    s.writer = &p.raw_writer(s.spec);
  }
  streams[1].writer->write(streams[1].bytes);  // late joiner gets these by durability
  streams[2].writer->write(streams[2].bytes);

  Process peer(peer_argv());
  ASSERT_TRUE(testing::eventually(
      [&] {
        streams[0].writer->write(streams[0].bytes);  // best effort: keep sending
        for (const auto& s : streams)
          if (!first_on(peer, s.spec.ros_name)) return false;
        return true;
      },
      30.0))
      << "peer stdout:\n" << peer.out() << "\npeer stderr:\n" << peer.err();
  for (const auto& s : streams) {
    const json want = to_json(s.spec.ros_type, s.value);
    const json got = *first_on(peer, s.spec.ros_name);
    EXPECT_EQ(got, want) << s.spec.ros_name << "\n got: " << got.dump() << "\nwant: " << want.dump();
  }
  peer.signal(SIGTERM);
  ASSERT_TRUE(peer.wait(10.0));
  EXPECT_EQ(peer.exit_code(), 0) << peer.err();
}

// GIVEN a Cyclone DDS process publishing a MissionRequest (reliable, transient local, a
// 150 kB photo: fragmented on the wire) WHEN a Fast DDS reader subscribes THEN it
// receives it and every field, every photo byte included, equals what the peer was given.
TEST(CycloneInterop, GivenCycloneWriterThenFastDdsReaderReceivesIdenticalMissionRequest) {
  const auto& spec = topics::mission_request();
  json want = to_json(spec.ros_type, idl::Schema::builtin().example(topics::dds_type_name(spec.ros_type), 21, 2));
  std::vector<uint8_t> photo(150000);
  for (std::size_t i = 0; i < photo.size(); ++i) photo[i] = static_cast<uint8_t>((i * 7 + i / 251) & 0xff);
  want["image"]["data"] = photo;
  const std::string file = "/tmp/vlrr_cyclone_request_" + std::to_string(getpid()) + ".json";
  std::ofstream(file) << want.dump();

  dds::Participant p("fast_reader", udp_qos());
  std::mutex m;
  std::vector<std::vector<uint8_t>> got;
  p.raw_reader(spec, [&](const dds::RawSample& s, const dds::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    got.push_back(s.bytes);
  });
  Process peer(peer_argv({"--request", file}));
  const bool arrived = testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return !got.empty();
      },
      30.0);
  std::remove(file.c_str());
  ASSERT_TRUE(arrived) << "peer stdout:\n" << peer.out() << "\npeer stderr:\n" << peer.err();
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(got.size(), 1u);
  const auto& bytes = got.front();
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);  // CDR_LE, plain XCDR1 as ROS 2 sends
  EXPECT_EQ(bytes[1], 0x01);
  const json have = to_json(spec.ros_type, idl::Schema::builtin().decode(topics::dds_type_name(spec.ros_type),
                                                                        bytes.data(), bytes.size()));
  EXPECT_EQ(have["image"]["data"].size(), photo.size());
  EXPECT_EQ(have, want);
  peer.signal(SIGTERM);
  ASSERT_TRUE(peer.wait(10.0));
  EXPECT_EQ(peer.exit_code(), 0) << peer.err();
}

// GIVEN a bad request file WHEN the peer starts THEN it exits 2 naming the file and field.
TEST(CycloneInterop, GivenMalformedRequestFileThenPeerExitsWithClearError) {
  const std::string file = "/tmp/vlrr_cyclone_bad_" + std::to_string(getpid()) + ".json";
  std::ofstream(file) << R"({"request_id": "r1"})";
  Process peer(peer_argv({"--request", file}));
  ASSERT_TRUE(peer.wait(20.0));
  std::remove(file.c_str());
  EXPECT_EQ(peer.exit_code(), 2);
  EXPECT_NE(peer.err().find(file), std::string::npos) << peer.err();
  EXPECT_NE(peer.err().find("'stamp'"), std::string::npos) << peer.err();
}

}  // namespace
}  // namespace vlrr
