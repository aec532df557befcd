#include "participants/lib/mocap/vicon.hpp"

#include "participants/lib/mocap/test_bytes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vlrr::mocap {
namespace {

using test::Bytes;
constexpr double kPi = 3.14159265358979323846;

// One item laid out as INTEROP.md documents it: id, size 72, char[24] name, 6 float64.
Bytes& item(Bytes& b, const std::string& name, double tx, double ty, double tz, double rx, double ry, double rz) {
  return b.u8(0).u16(72).chars(name, 24).f64(tx).f64(ty).f64(tz).f64(rx).f64(ry).f64(rz);
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

TEST(MocapVicon, GivenHandBuiltOneItemDatagramWhenParsedThenFrameAndRawValuesMatch) {
  Bytes b;
  b.u32(123456).u8(1);
  item(b, "vlrr_quad", 1000.0, -2500.0, 1500.0, 0.0, 0.0, kPi / 2);
  ASSERT_EQ(b.size(), 5u + 75u);

  const auto r = parse_vicon(b.vec().data(), b.size());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().frame_number, 123456u);
  ASSERT_EQ(r.value().items.size(), 1u);
  const ViconItem& it = r.value().items[0];
  EXPECT_EQ(it.name, "vlrr_quad");
  EXPECT_EQ(it.translation_mm[1], -2500.0);
  EXPECT_EQ(it.rotation_rad[2], kPi / 2);
  EXPECT_EQ(r.value().padding_bytes, 0u);
}

TEST(MocapVicon, GivenItemWhenConvertedThenMetresAndQuaternionInWorldFrame) {
  ViconItem it;
  it.name = "b";
  it.translation_mm = {1000.0, -2500.0, 1500.0};
  it.rotation_rad = {0.0, 0.0, kPi / 2};  // yaw 90 deg: same in both conventions
  const BodyPose p = to_body_pose(it);
  ASSERT_TRUE(p.seen);
  EXPECT_NEAR(p.p_W.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.p_W.y(), -2.5, 1e-12);
  EXPECT_NEAR(p.p_W.z(), 1.5, 1e-12);
  EXPECT_NEAR(p.q_WB.w(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(p.q_WB.z(), std::sqrt(0.5), 1e-12);
  // body x axis points along world +y
  EXPECT_TRUE((p.q_WB * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(MocapVicon, GivenRollAndYawWhenConvertedThenConventionDecidesTheOrder) {
  ViconItem it;
  it.translation_mm = {1, 2, 3};
  it.rotation_rad = {kPi / 2, 0.0, kPi / 2};
  // intrinsic: R = Rx(90) Rz(90): R e_x = Rx(90) e_y = e_z
  const BodyPose in = to_body_pose(it, EulerConvention::kIntrinsicXYZ);
  EXPECT_TRUE((in.q_WB * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  // extrinsic: R = Rz(90) Rx(90): R e_x = Rz(90) e_x = e_y
  const BodyPose ex = to_body_pose(it, EulerConvention::kExtrinsicXYZ);
  EXPECT_TRUE((ex.q_WB * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(MocapVicon, GivenThreeItemsWhenParsedThenEachBodyIsFoundByName) {
  Bytes b;
  b.u32(7).u8(3);
  item(b, "alpha", 1, 2, 3, 0.1, 0, 0);
  item(b, "bravo", 10, 20, 30, 0, 0.2, 0);
  item(b, "charlie", -100, -200, -300, 0, 0, 0.3);
  const auto r = parse_vicon(b.vec().data(), b.size());
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r.value().items.size(), 3u);
  const ViconItem* c = find_vicon_item(r.value(), "charlie");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->translation_mm[2], -300.0);
  EXPECT_EQ(find_vicon_item(r.value(), "bravo")->rotation_rad[1], 0.2);
  EXPECT_EQ(find_vicon_item(r.value(), "delta"), nullptr);
  EXPECT_EQ(find_vicon_item(r.value(), "alph"), nullptr);  // exact names only
}

TEST(MocapVicon, GivenZeroPaddingToBufferSizeWhenParsedThenAccepted) {
  Bytes b;
  b.u32(1).u8(1);
  item(b, "quad", 1, 2, 3, 0, 0, 0);
  while (b.size() < 256) b.u8(0);
  const auto r = parse_vicon(b.vec().data(), b.size());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().padding_bytes, 256u - 80u);
}

TEST(MocapVicon, GivenTwentyFourCharacterNameWithoutNulWhenParsedThenNameIsWhole) {
  Bytes b;
  b.u32(1).u8(1);
  item(b, "abcdefghijklmnopqrstuvwx", 1, 2, 3, 0, 0, 0);
  const auto r = parse_vicon(b.vec().data(), b.size());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().items[0].name, "abcdefghijklmnopqrstuvwx");
}

TEST(MocapVicon, GivenEveryTruncationWhenParsedThenRejectedAsTruncated) {
  Bytes b;
  b.u32(9).u8(2);
  item(b, "a", 1, 2, 3, 0, 0, 0);
  item(b, "b", 4, 5, 6, 0, 0, 0);
  for (std::size_t n = 0; n < b.size(); ++n) {
    const auto r = parse_vicon(b.vec().data(), n);
    ASSERT_FALSE(r.ok()) << "length " << n;
    EXPECT_EQ(r.error().reason, ParseReason::kTruncated) << n;
    EXPECT_FALSE(r.error().message.empty());
  }
  EXPECT_EQ(parse_vicon(b.vec().data(), 3).error().field, "frame_number");
  EXPECT_EQ(parse_vicon(b.vec().data(), 4).error().field, "item_count");
  const auto r = parse_vicon(b.vec().data(), 40);
  EXPECT_EQ(r.error().field, "item_count");
  EXPECT_NE(r.error().message.find("2 items need 150 bytes"), std::string::npos) << r.error().message;
}

TEST(MocapVicon, GivenOversizedDatagramWhenParsedThenRejected) {
  std::vector<std::uint8_t> big(1025, 0);
  const auto r = parse_vicon(big.data(), big.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, ParseReason::kOversized);
  EXPECT_NE(r.error().message.find("1025 bytes"), std::string::npos);
  std::vector<std::uint8_t> max(1024, 0);  // 1024 zero bytes: frame 0, no items, padding
  EXPECT_TRUE(parse_vicon(max.data(), max.size()).ok());
}

TEST(MocapVicon, GivenItemSizeOtherThan72WhenParsedThenRejectedNamingField) {
  Bytes b;
  b.u32(1).u8(1).u8(0).u16(80).chars("x", 24);
  for (int k = 0; k < 6; ++k) b.f64(0);
  for (int k = 0; k < 8; ++k) b.u8(0);
  const auto r = parse_vicon(b.vec().data(), b.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, ParseReason::kBadItemSize);
  EXPECT_EQ(r.error().field, "items[0].item_size");
  EXPECT_EQ(r.error().offset, 6u);
  EXPECT_EQ(r.error().message, "items[0].item_size at offset 6: expected 72, got 80");
}

TEST(MocapVicon, GivenNullDataWhenParsedThenTruncatedNotCrash) {
  EXPECT_EQ(parse_vicon(nullptr, 0).error().reason, ParseReason::kTruncated);
  EXPECT_EQ(parse_vicon(nullptr, 100).error().reason, ParseReason::kTruncated);
}

TEST(MocapVicon, GivenNaNOrAllZeroItemWhenConvertedThenNotSeen) {
  ViconItem nan_item;
  nan_item.translation_mm = {std::numeric_limits<double>::quiet_NaN(), 0, 0};
  nan_item.rotation_rad = {0.1, 0.2, 0.3};
  EXPECT_FALSE(to_body_pose(nan_item).seen);
  ViconItem inf_item;
  inf_item.translation_mm = {1, 2, 3};
  inf_item.rotation_rad = {0, std::numeric_limits<double>::infinity(), 0};
  EXPECT_FALSE(to_body_pose(inf_item).seen);
  ViconItem zero;
  EXPECT_FALSE(to_body_pose(zero).seen);
  ViconItem origin_tilted;  // at the origin but rotated: seen
  origin_tilted.rotation_rad = {0.1, 0, 0};
  EXPECT_TRUE(to_body_pose(origin_tilted).seen);
}

TEST(MocapVicon, GivenPoseWhenEncodedThenBytesMatchTheDocumentedLayout) {
  BodyPose p;
  p.name = "quad";
  p.seen = true;
  p.p_W = {0.5, -1.25, 2.0};
  p.q_WB = Eigen::Quaterniond::Identity();
  Bytes want;
  want.u32(42).u8(1);
  item(want, "quad", 500.0, -1250.0, 2000.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(encode_vicon(42, {p}), want.vec());
}

TEST(MocapVicon, GivenOccludedPoseWhenEncodedThenWrittenAsAllZeroAndParsedAsNotSeen) {
  BodyPose p;
  p.name = "quad";
  p.seen = false;
  p.p_W = {1, 2, 3};
  const auto bytes = encode_vicon(1, {p});
  const auto r = parse_vicon(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(to_body_pose(r.value().items[0]).seen);
}

TEST(MocapVicon, GivenRandomPosesWhenEncodedAndParsedThenRoundTripHoldsInBothConventions) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (EulerConvention c : {EulerConvention::kIntrinsicXYZ, EulerConvention::kExtrinsicXYZ}) {
    for (int i = 0; i < 500; ++i) {
      std::vector<BodyPose> bodies(3);
      for (std::size_t k = 0; k < bodies.size(); ++k) {
        BodyPose& b = bodies[k];
        b.name = "body" + std::to_string(k);
        b.seen = true;
        b.p_W = {5 * u(rng), 5 * u(rng), 3 * u(rng)};
        b.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
      }
      // include exact gimbal-lock attitudes (ry = +-90 deg) now and then
      if (i % 50 == 0) bodies[1].q_WB = euler_xyz_to_quaternion({0.3, (i % 100 ? 1 : -1) * kPi / 2, 0.0}, c);
      const auto bytes = encode_vicon(static_cast<std::uint32_t>(i), bodies, c);
      const auto r = parse_vicon(bytes.data(), bytes.size());
      ASSERT_TRUE(r.ok()) << r.error().message;
      ASSERT_EQ(r.value().items.size(), bodies.size());
      for (std::size_t k = 0; k < bodies.size(); ++k) {
        const BodyPose back = to_body_pose(r.value().items[k], c);
        ASSERT_TRUE(back.seen);
        EXPECT_EQ(back.name, bodies[k].name);
        EXPECT_LT((back.p_W - bodies[k].p_W).norm(), 1e-12);
        EXPECT_LT(angle_between(back.q_WB, bodies[k].q_WB), 1e-7) << to_string(c) << " case " << i;
      }
    }
  }
}

TEST(MocapVicon, GivenEulerAnglesInsideTheCanonicalRangeWhenRoundTrippedThenAnglesReturn) {
  for (EulerConvention c : {EulerConvention::kIntrinsicXYZ, EulerConvention::kExtrinsicXYZ}) {
    const Eigen::Vector3d r(0.4, -1.1, 2.9);
    EXPECT_TRUE(quaternion_to_euler_xyz(euler_xyz_to_quaternion(r, c), c).isApprox(r, 1e-12)) << to_string(c);
  }
}

TEST(MocapVicon, GivenTooManyBodiesOrLongNameWhenEncodedThenInvalidArgument) {
  std::vector<BodyPose> many(kViconMaxItems + 1);
  EXPECT_THROW(encode_vicon(1, many), std::invalid_argument);
  many.resize(kViconMaxItems);
  const auto bytes = encode_vicon(1, many);
  EXPECT_LE(bytes.size(), kViconMaxDatagram);
  BodyPose longname;
  longname.name = std::string(25, 'n');
  EXPECT_THROW(encode_vicon(1, {longname}), std::invalid_argument);
}

}  // namespace
}  // namespace vlrr::mocap
