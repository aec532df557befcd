#include "participants/lib/mocap/natnet.hpp"

#include "participants/lib/mocap/test_bytes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace vlrr::mocap {
namespace {

using test::Bytes;

// One 38-byte rigid body: id, x y z, qx qy qz qw, mean error, flags.
Bytes& rb(Bytes& b, std::int32_t id, float x, float y, float z, float qx, float qy, float qz, float qw,
          std::int16_t flags = 1, float err = 0.0005f) {
  return b.i32(id).f32(x).f32(y).f32(z).f32(qx).f32(qy).f32(qz).f32(qw).f32(err).i16(flags);
}

// Trailer of 3.x / 4.0: timecode, subframe, timestamp, 3 x uint64 ticks, flags, end tag.
Bytes& trailer30(Bytes& b, double timestamp_s, bool end_tag = true) {
  b.u32(0x01020304).u32(5).f64(timestamp_s).u64(1000).u64(1100).u64(1250).i16(0x02);
  if (end_tag) b.i32(0);
  return b;
}

// A NatNet 3.1 frame with one marker set, two other markers, two rigid bodies, one skeleton,
// one labeled marker, one force plate and one device, then the trailer.
Bytes frame31(bool with_trailer = true) {
  Bytes b;
  b.u16(7).u16(0);  // message id, byte count (patched below)
  b.i32(4711);      // frame number
  b.i32(1).cstr("quad").i32(2).f32(1).f32(2).f32(3).f32(4).f32(5).f32(6);  // marker sets
  b.i32(2).f32(0).f32(0).f32(0).f32(1).f32(1).f32(1);                      // other markers
  b.i32(2);                                                                 // rigid bodies
  rb(b, 1, 0.5f, -1.0f, 1.25f, 0.0f, 0.0f, 0.70710678f, 0.70710678f);
  rb(b, 2, 2.0f, 3.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0);
  b.i32(1).i32(10).i32(1);                                                  // skeletons: id 10, 1 bone
  rb(b, (10 << 16) | 1, 9, 9, 9, 0, 0, 0, 1);
  b.i32(1).i32(3).f32(1).f32(2).f32(3).f32(0.01f).i16(0).f32(0.0001f);      // labeled markers
  b.i32(1).i32(1).i32(2).i32(2).f32(1).f32(2).i32(1).f32(3);                // force plates
  b.i32(1).i32(5).i32(1).i32(3).f32(1).f32(2).f32(3);                       // devices
  if (with_trailer) trailer30(b, 12.5);
  b.set_u16(2, static_cast<std::uint32_t>(b.size() - 4));
  return b;
}

TEST(MocapNatNet, GivenHandBuilt31FrameWhenParsedThenRigidBodiesAndTrailerMatch) {
  const Bytes b = frame31();
  const auto r = parse_natnet(b.vec().data(), b.size(), {3, 1});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const NatNetFrame& f = r.value();
  EXPECT_EQ(f.frame_number, 4711);
  ASSERT_EQ(f.rigid_bodies.size(), 2u);  // skeleton bones are not rigid bodies
  EXPECT_EQ(f.rigid_bodies[0].id, 1);
  EXPECT_FLOAT_EQ(f.rigid_bodies[0].position_m[2], 1.25f);
  EXPECT_TRUE(f.rigid_bodies[0].tracking_valid());
  EXPECT_FALSE(f.rigid_bodies[1].tracking_valid());
  EXPECT_EQ(f.marker_sets, 1);
  EXPECT_EQ(f.skeletons, 1);
  EXPECT_EQ(f.devices, 1);
  ASSERT_TRUE(f.trailer.has_value());
  EXPECT_EQ(f.trailer->timecode, 0x01020304u);
  EXPECT_DOUBLE_EQ(f.trailer->timestamp_s, 12.5);
  EXPECT_EQ(f.trailer->camera_mid_exposure_ticks, 1000u);
  EXPECT_EQ(f.trailer->transmit_ticks, 1250u);
  EXPECT_EQ(f.trailer->flags, 0x02);
  EXPECT_TRUE(f.trailer->has_end_tag);

  const BodyPose p = to_body_pose(*find_natnet_body(f, 1));
  ASSERT_TRUE(p.seen);
  EXPECT_NEAR(p.p_W.y(), -1.0, 1e-7);
  EXPECT_NEAR(p.q_WB.w(), std::sqrt(0.5), 1e-6);  // wire (x, y, z, w) -> Eigen (w, x, y, z)
  EXPECT_NEAR(p.q_WB.z(), std::sqrt(0.5), 1e-6);
  EXPECT_FALSE(to_body_pose(*find_natnet_body(f, 2)).seen);  // tracking flag off
  EXPECT_EQ(find_natnet_body(f, 3), nullptr);
}

TEST(MocapNatNet, GivenFrameEndingBeforeTrailerWhenParsedThenTrailerAbsent) {
  const Bytes b = frame31(false);
  const auto r = parse_natnet(b.vec().data(), b.size(), {3, 0});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r.value().trailer.has_value());
  EXPECT_EQ(r.value().rigid_bodies.size(), 2u);
}

TEST(MocapNatNet, GivenHandBuilt41FrameWithSectionByteCountsWhenParsedThenBodiesAndPrecisionTime) {
  Bytes b;
  b.u16(7).u16(0);
  b.i32(99);
  b.i32(1).i32(4 + 4 + 12).cstr("set").i32(1).f32(1).f32(2).f32(3);  // marker sets: 20 bytes
  b.i32(0).i32(0);                                                         // other markers
  b.i32(3).i32(3 * 38);                                                    // rigid bodies
  rb(b, 5, 1, 2, 3, 0, 0, 0, 1);
  rb(b, 6, 4, 5, 6, 1, 0, 0, 0);
  rb(b, 7, 7, 8, 9, 0, 1, 0, 0);
  b.i32(0).i32(0);                                                         // skeletons
  b.i32(1).i32(4 + 4 + 38 + 4);                                            // assets: 1 asset, 1 rb, 0 markers
  b.i32(300).i32(1);
  rb(b, 1, 0, 0, 0, 0, 0, 0, 1);
  b.i32(0);
  b.i32(2).i32(2 * 26);                                                    // labeled markers
  for (int i = 0; i < 2; ++i) b.i32(i).f32(1).f32(2).f32(3).f32(0.01f).i16(0).f32(0.0f);
  b.i32(0).i32(0);                                                         // force plates
  b.i32(0).i32(0);                                                         // devices
  b.u32(0).u32(0).f64(3.25).u64(10).u64(20).u64(30).u32(1700000000).u32(0x80000000u).i16(1).i32(0);
  b.set_u16(2, static_cast<std::uint32_t>(b.size() - 4));

  const auto r = parse_natnet(b.vec().data(), b.size(), {4, 1});
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r.value().rigid_bodies.size(), 3u);
  EXPECT_EQ(r.value().rigid_bodies[2].id, 7);
  EXPECT_FLOAT_EQ(r.value().rigid_bodies[1].position_m[0], 4.0f);
  EXPECT_EQ(r.value().assets, 1);
  ASSERT_TRUE(r.value().trailer);
  EXPECT_DOUBLE_EQ(r.value().trailer->timestamp_s, 3.25);
  EXPECT_EQ(r.value().trailer->precision_timestamp_s, 1700000000u);
  EXPECT_EQ(r.value().trailer->precision_timestamp_fraction, 0x80000000u);
  // The same bytes read as 4.0 (no byte counts) are garbage and must be rejected, not crash.
  EXPECT_FALSE(parse_natnet(b.vec().data(), b.size(), {4, 0}).ok());
}

TEST(MocapNatNet, Given41RigidBodyByteCountNotCountTimes38WhenParsedThenBadItemSize) {
  Bytes b;
  b.u16(7).u16(0).i32(1);
  b.i32(0).i32(0).i32(0).i32(0);
  b.i32(1).i32(40);
  rb(b, 1, 0, 0, 0, 0, 0, 0, 1);
  b.u8(0).u8(0);
  b.set_u16(2, static_cast<std::uint32_t>(b.size() - 4));
  const auto r = parse_natnet(b.vec().data(), b.size(), {4, 1});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, ParseReason::kBadItemSize);
  EXPECT_EQ(r.error().field, "rigid_bodies.byte_count");
  EXPECT_EQ(r.error().offset, 28u);  // header 4, frame 4, two empty sections 16, count 4
}

TEST(MocapNatNet, GivenWrongMessageIdOrLengthWhenParsedThenRejected) {
  Bytes b = frame31();
  std::vector<std::uint8_t> v = b.vec();
  v[0] = 5;  // model definitions, not a frame
  EXPECT_EQ(parse_natnet(v.data(), v.size(), {3, 1}).error().reason, ParseReason::kBadMessageId);
  v = b.vec();
  v.pop_back();  // byte count now one more than the datagram holds
  const auto r = parse_natnet(v.data(), v.size(), {3, 1});
  EXPECT_EQ(r.error().reason, ParseReason::kBadLength);
  EXPECT_EQ(r.error().field, "byte_count");
}

TEST(MocapNatNet, GivenEveryTruncationWhenParsedThenRejectedOrTrailerless) {
  const Bytes full = frame31();
  const std::size_t no_trailer = frame31(false).size();
  for (std::size_t n = 0; n < full.size(); ++n) {
    // as received: the byte count no longer matches
    EXPECT_FALSE(parse_natnet(full.vec().data(), n, {3, 1}).ok()) << n;
    // with the byte count patched to the cut: the walk itself must stop at the cut
    if (n < 4) continue;
    std::vector<std::uint8_t> cut(full.vec().begin(), full.vec().begin() + static_cast<long>(n));
    cut[2] = static_cast<std::uint8_t>(n - 4);
    cut[3] = static_cast<std::uint8_t>((n - 4) >> 8);
    const auto r = parse_natnet(cut.data(), cut.size(), {3, 1});
    if (n == no_trailer || n >= full.size() - 4) {  // before the trailer, or without (all of) the end tag
      EXPECT_TRUE(r.ok()) << n << ": " << r.error().message;
    } else {
      ASSERT_FALSE(r.ok()) << n;
      EXPECT_EQ(r.error().reason, ParseReason::kTruncated) << n << ": " << r.error().message;
    }
  }
}

TEST(MocapNatNet, GivenNegativeOrHugeCountsWhenParsedThenBadCountWithoutAllocating) {
  Bytes b;
  b.u16(7).u16(0).i32(1).i32(0).i32(0).i32(0x7fffffff);  // 2^31 - 1 rigid bodies
  b.set_u16(2, static_cast<std::uint32_t>(b.size() - 4));
  auto r = parse_natnet(b.vec().data(), b.size(), {3, 1});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, ParseReason::kBadCount);
  EXPECT_EQ(r.error().field, "rigid_bodies.count");
  EXPECT_EQ(r.error().offset, 16u);

  Bytes n;
  n.u16(7).u16(0).i32(1).i32(-3);
  n.set_u16(2, static_cast<std::uint32_t>(n.size() - 4));
  r = parse_natnet(n.vec().data(), n.size(), {3, 1});
  EXPECT_EQ(r.error().reason, ParseReason::kBadCount);
  EXPECT_NE(r.error().message.find("negative count -3"), std::string::npos) << r.error().message;
}

TEST(MocapNatNet, GivenMarkerSetNameWithoutNulWhenParsedThenRejected) {
  Bytes b;
  b.u16(7).u16(0).i32(1).i32(1).chars("abcdefgh", 8);
  b.set_u16(2, static_cast<std::uint32_t>(b.size() - 4));
  const auto r = parse_natnet(b.vec().data(), b.size(), {3, 1});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "marker_sets.sets[0].name");
}

TEST(MocapNatNet, GivenUnsupportedVersionWhenParsedThenRejected) {
  const Bytes b = frame31();
  EXPECT_EQ(parse_natnet(b.vec().data(), b.size(), {2, 9}).error().reason, ParseReason::kUnsupportedVersion);
  EXPECT_EQ(parse_natnet(b.vec().data(), b.size(), {5, 0}).error().reason, ParseReason::kUnsupportedVersion);
}

TEST(MocapNatNet, GivenNaNZeroOrNonUnitBodiesWhenConvertedThenNotSeen) {
  NatNetRigidBody b;
  b.flags = 1;
  b.position_m = {1, 2, 3};
  b.quaternion_xyzw = {0, 0, 0, 1};
  EXPECT_TRUE(to_body_pose(b).seen);
  NatNetRigidBody nan = b;
  nan.position_m[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(to_body_pose(nan).seen);
  NatNetRigidBody zero_q = b;
  zero_q.quaternion_xyzw = {0, 0, 0, 0};
  EXPECT_FALSE(to_body_pose(zero_q).seen);
  NatNetRigidBody big_q = b;
  big_q.quaternion_xyzw = {2, 0, 0, 0};
  EXPECT_FALSE(to_body_pose(big_q).seen);
  NatNetRigidBody all_zero;
  all_zero.flags = 1;
  all_zero.position_m = {0, 0, 0};
  all_zero.quaternion_xyzw = {0, 0, 0, 1};
  EXPECT_FALSE(to_body_pose(all_zero).seen);
}

TEST(MocapNatNet, GivenFramesOfEveryVersionWhenEncodedAndParsedThenRoundTripHolds) {
  NatNetFrame f;
  f.frame_number = -5;  // int32 on the wire; negative survives
  BodyPose p;
  p.id = 3;
  p.seen = true;
  p.p_W = {1.5, -0.25, 0.75};
  p.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  f.rigid_bodies = {to_natnet_body(p), to_natnet_body(BodyPose{})};
  NatNetTrailer t;
  t.timestamp_s = 101.125;
  t.transmit_ticks = 123456789;
  t.precision_timestamp_s = 77;
  f.trailer = t;
  NatNetTestExtras x;
  x.marker_sets = 2;
  x.other_markers = 3;
  x.skeletons = 2;
  x.assets = 1;
  x.labeled_markers = 4;
  x.force_plates = 1;
  x.devices = 2;
  for (NatNetVersion v : {NatNetVersion{3, 0}, NatNetVersion{3, 1}, NatNetVersion{4, 0}, NatNetVersion{4, 1},
                          NatNetVersion{4, 2}}) {
    const auto bytes = encode_natnet(f, v, x);
    const auto r = parse_natnet(bytes.data(), bytes.size(), v);
    ASSERT_TRUE(r.ok()) << v.major << "." << v.minor << ": " << r.error().message;
    EXPECT_EQ(r.value().frame_number, -5);
    ASSERT_EQ(r.value().rigid_bodies.size(), 2u);
    const BodyPose back = to_body_pose(r.value().rigid_bodies[0]);
    ASSERT_TRUE(back.seen);
    EXPECT_EQ(back.id, 3);
    EXPECT_LT((back.p_W - p.p_W).norm(), 1e-6);
    EXPECT_LT(back.q_WB.angularDistance(p.q_WB), 1e-6);
    EXPECT_FALSE(to_body_pose(r.value().rigid_bodies[1]).seen);
    EXPECT_EQ(r.value().skeletons, 2);
    EXPECT_EQ(r.value().labeled_markers, 4);
    ASSERT_TRUE(r.value().trailer);
    EXPECT_DOUBLE_EQ(r.value().trailer->timestamp_s, 101.125);
    EXPECT_EQ(r.value().trailer->transmit_ticks, 123456789u);
    EXPECT_EQ(r.value().trailer->precision_timestamp_s, v.has_section_sizes() ? 77u : 0u);
  }
}

}  // namespace
}  // namespace vlrr::mocap
