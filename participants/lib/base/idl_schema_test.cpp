#include "participants/lib/base/idl_schema.hpp"

#include <gtest/gtest.h>

#include "participants/lib/base/topics.hpp"

namespace vlrr::idl {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const IdlError& e) {
    return e.what();
  }
  return "";
}

TEST(IdlSchema, GivenProjectIdlThenEveryRegistryTypeIsDefinedAndComplete) {
  const Schema& s = Schema::builtin();
  EXPECT_TRUE(s.complete());
  for (const auto& t : topics::all()) EXPECT_NE(s.find(topics::dds_type_name(t.ros_type)), nullptr) << t.ros_type;
  const Struct* odom = s.find("nav_msgs::msg::dds_::Odometry_");
  ASSERT_NE(odom, nullptr);
  ASSERT_EQ(odom->fields.size(), 4u);
  EXPECT_EQ(odom->fields[0].name, "header");
  EXPECT_EQ(odom->fields[1].name, "child_frame_id");
  const Struct* marker = s.find("visualization_msgs::msg::dds_::Marker_");
  ASSERT_NE(marker, nullptr);
  EXPECT_EQ(marker->fields.size(), 19u);  // the full Humble layout
  EXPECT_EQ(marker->fields.back().name, "mesh_use_embedded_materials");
}

TEST(IdlSchema, GivenHandWrittenCdrThenDecodesWithAlignment) {
  // std_msgs/Header: Time{int32 sec, uint32 nanosec}, string frame_id ("w")
  const std::vector<uint8_t> b = {0x00, 0x01, 0x00, 0x00,  // CDR_LE
                                  0x07, 0x00, 0x00, 0x00,  // sec 7
                                  0x09, 0x00, 0x00, 0x00,  // nanosec 9
                                  0x02, 0x00, 0x00, 0x00, 'w', 0x00};
  const YAML::Node n = Schema::builtin().decode("std_msgs::msg::dds_::Header_", b.data(), b.size());
  EXPECT_EQ(n["stamp"]["sec"].as<int>(), 7);
  EXPECT_EQ(n["stamp"]["nanosec"].as<unsigned>(), 9u);
  EXPECT_EQ(n["frame_id"].as<std::string>(), "w");
}

TEST(IdlSchema, GivenBigEndianCdrThenDecodes) {
  const std::vector<uint8_t> b = {0x00, 0x00, 0x00, 0x00, 0, 0, 0, 0x07, 0, 0, 0, 0x09};
  const YAML::Node n = Schema::builtin().decode("builtin_interfaces::msg::dds_::Time_", b.data(), b.size());
  EXPECT_EQ(n["sec"].as<int>(), 7);
}

TEST(IdlSchema, GivenYamlWhenEncodedAndDecodedThenValuesSurvive) {
  const Schema& s = Schema::builtin();
  const YAML::Node in = YAML::Load(
      "header: {stamp: {sec: 3, nanosec: 4}, frame_id: world}\nchild_frame_id: base_link\n"
      "pose: {pose: {position: {x: 1.5, y: -2, z: 0.25}, orientation: {w: 1}}}\n"
      "twist: {twist: {linear: {x: 0.5}}}\n");
  const auto bytes = s.encode("nav_msgs::msg::dds_::Odometry_", in);
  const YAML::Node out = s.decode("nav_msgs::msg::dds_::Odometry_", bytes.data(), bytes.size());
  EXPECT_EQ(out["header"]["frame_id"].as<std::string>(), "world");
  EXPECT_DOUBLE_EQ(out["pose"]["pose"]["position"]["y"].as<double>(), -2.0);
  EXPECT_DOUBLE_EQ(out["pose"]["pose"]["orientation"]["w"].as<double>(), 1.0);
  EXPECT_EQ(out["pose"]["covariance"].size(), 36u);
  EXPECT_DOUBLE_EQ(out["twist"]["twist"]["linear"]["x"].as<double>(), 0.5);
}

TEST(IdlSchema, GivenLongSequenceWithLimitThenElided) {
  const Schema& s = Schema::builtin();
  YAML::Node in;
  for (int i = 0; i < 100; ++i) in["data"].push_back(i);
  in["format"] = "png";
  const auto bytes = s.encode("sensor_msgs::msg::dds_::CompressedImage_", in);
  const YAML::Node out = s.decode("sensor_msgs::msg::dds_::CompressedImage_", bytes.data(), bytes.size(), 10);
  EXPECT_EQ(out["data"].as<std::string>(), "<sequence of 100 elements>");
  EXPECT_EQ(out["format"].as<std::string>(), "png");
}

TEST(IdlSchema, GivenCorruptCdrThenErrorNamesFieldNeverCrash) {
  const Schema& s = Schema::builtin();
  const std::string t = "nav_msgs::msg::dds_::Path_";
  const auto good = s.encode(t, YAML::Load("poses: [{}, {}]"));
  // every truncation is an error, never a crash or a read out of bounds
  for (std::size_t n = 0; n < good.size(); ++n) EXPECT_NE(error_of([&] { s.decode(t, good.data(), n); }), "") << n;
  // a sequence count far beyond the bytes left
  std::vector<uint8_t> huge = good;
  const std::size_t count_at = good.size() - 1;  // find the poses count: after the header
  (void)count_at;
  const std::vector<uint8_t> bad = {0x00, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0,
                                    0,    0,    0,    0xff, 0xff, 0xff, 0x7f};
  EXPECT_NE(error_of([&] { s.decode(t, bad.data(), bad.size()); }).find("cannot fit"), std::string::npos);
  const std::vector<uint8_t> enc = {0x00, 0x07, 0x00, 0x00};
  EXPECT_NE(error_of([&] { s.decode(t, enc.data(), enc.size()); }).find("encapsulation"), std::string::npos);
  EXPECT_NE(error_of([&] { s.decode("no::Such_", good.data(), good.size()); }).find("unknown type"), std::string::npos);
}

TEST(IdlSchema, GivenBadYamlWhenEncodedThenErrorNamesField) {
  const Schema& s = Schema::builtin();
  EXPECT_NE(error_of([&] { s.encode("geometry_msgs::msg::dds_::Point_", YAML::Load("{q: 1}")); }).find("q: no such field"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.encode("geometry_msgs::msg::dds_::Point_", YAML::Load("{x: abc}")); }).find("x: cannot read"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              s.encode("geometry_msgs::msg::dds_::PoseWithCovariance_", YAML::Load("{covariance: [1, 2]}"));
            }).find("expected a list of 36"),
            std::string::npos);
}

TEST(IdlSchema, GivenRosStyleIdlWithTypedefsAndRelativeNamesThenParses) {
  Schema s;
  s.parse(R"(
    module pkg { module msg {
      typedef double double__9[9];
      module Thing_Constants { const uint8 A = 1; };
      @verbatim (language="comment", text="x")
      struct Inner { int16 a; };
      struct Thing {
        Inner inner;                 // relative name in the same module
        double__9 m;                 // typedef'd array
        sequence<pkg::msg::Inner, 3> few;
        string<10> s;
        uint64 big, other;
      };
    }; };)",
          "ros.idl");
  ASSERT_TRUE(s.complete());
  const Struct* t = s.find("pkg::msg::Thing");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->fields.size(), 6u);
  EXPECT_EQ(t->fields[0].type.struct_name, "pkg::msg::Inner");
  EXPECT_EQ(t->fields[1].type.kind, Type::Kind::Array);
  EXPECT_EQ(t->fields[1].type.length, 9u);
  EXPECT_EQ(t->fields[2].type.length, 3u);
}

TEST(IdlSchema, GivenMalformedIdlThenErrorNamesFileAndLine) {
  Schema s;
  EXPECT_NE(error_of([&] { s.parse("module a {\n struct B { long; };\n};", "bad.idl"); }).find("bad.idl:2"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.parse("module a { enum E { X }; };", "e.idl"); }).find("unsupported IDL construct 'enum'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.parse("module a { struct B { long x; }", "t.idl"); }).find("t.idl"), std::string::npos);
  EXPECT_NE(error_of([&] { s.parse("/* open", "c.idl"); }).find("unterminated comment"), std::string::npos);
}

}  // namespace
}  // namespace vlrr::idl
