// The parsers over hostile input, built with -fsanitize=address,undefined (test_mocap_sanitize):
// every truncation and every single-bit flip of valid packets, seeded random garbage, and
// oversized datagrams. Passing means: no crash, no sanitizer report, no hang, and the
// rejections that must happen do happen.
#include "participants/lib/mocap/natnet.hpp"
#include "participants/lib/mocap/vicon.hpp"

#include <gtest/gtest.h>

#include <random>

namespace vlrr::mocap {
namespace {

const NatNetVersion kVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}};

std::vector<std::uint8_t> vicon_sample() {
  std::vector<BodyPose> bodies(3);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    bodies[i].name = "body" + std::to_string(i);
    bodies[i].seen = i != 1;
    bodies[i].p_W = Eigen::Vector3d(0.1 * static_cast<double>(i), 1, 2);
    bodies[i].q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * static_cast<double>(i), Eigen::Vector3d::UnitZ()));
  }
  return encode_vicon(77, bodies);
}

std::vector<std::uint8_t> natnet_sample(NatNetVersion v) {
  NatNetFrame f;
  f.frame_number = 12;
  BodyPose p;
  p.id = 2;
  p.seen = true;
  f.rigid_bodies = {to_natnet_body(p), to_natnet_body(p)};
  f.trailer = NatNetTrailer{};
  NatNetTestExtras x;
  x.marker_sets = 1;
  x.other_markers = 1;
  x.skeletons = 1;
  x.assets = 1;
  x.labeled_markers = 1;
  x.force_plates = 1;
  x.devices = 1;
  return encode_natnet(f, v, x);
}

// Touches every parsed value so the sanitizers see them used.
void consume(const ParseResult<ViconFrame>& r) {
  if (!r.ok()) {
    ASSERT_FALSE(r.error().message.empty());
    return;
  }
  for (const auto& item : r.value().items) {
    const BodyPose p = to_body_pose(item, EulerConvention::kIntrinsicXYZ);
    const BodyPose q = to_body_pose(item, EulerConvention::kExtrinsicXYZ);
    if (p.seen) {
      ASSERT_NEAR(p.q_WB.norm(), 1.0, 1e-9);
    }
    if (q.seen) {
      ASSERT_NEAR(q.q_WB.norm(), 1.0, 1e-9);
    }
  }
}
void consume(const ParseResult<NatNetFrame>& r) {
  if (!r.ok()) {
    ASSERT_FALSE(r.error().message.empty());
    return;
  }
  for (const auto& b : r.value().rigid_bodies) {
    const BodyPose p = to_body_pose(b);
    if (p.seen) {
      ASSERT_NEAR(p.q_WB.norm(), 1.0, 1e-9);
    }
  }
}

TEST(MocapRobustness, GivenEveryTruncationOfValidPacketsWhenParsedThenNoCrash) {
  const auto v = vicon_sample();
  for (std::size_t n = 0; n < v.size(); ++n) {
    std::vector<std::uint8_t> cut(v.begin(), v.begin() + static_cast<long>(n));  // exact-size heap copy
    const auto r = parse_vicon(cut.data(), cut.size());
    EXPECT_FALSE(r.ok()) << n;
    consume(r);
  }
  for (NatNetVersion ver : kVersions) {
    const auto w = natnet_sample(ver);
    for (std::size_t n = 0; n < w.size(); ++n) {
      std::vector<std::uint8_t> cut(w.begin(), w.begin() + static_cast<long>(n));
      EXPECT_FALSE(parse_natnet(cut.data(), cut.size(), ver).ok()) << n;
      // and with the byte count rewritten to the cut, so the walk runs into the end
      if (n >= 4) {
        cut[2] = static_cast<std::uint8_t>(n - 4);
        cut[3] = static_cast<std::uint8_t>((n - 4) >> 8);
      }
      for (NatNetVersion other : kVersions) consume(parse_natnet(cut.data(), cut.size(), other));
    }
  }
}

TEST(MocapRobustness, GivenEverySingleBitFlipWhenParsedThenNoCrash) {
  auto v = vicon_sample();
  for (std::size_t bit = 0; bit < v.size() * 8; ++bit) {
    v[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    consume(parse_vicon(v.data(), v.size()));
    v[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
  for (NatNetVersion ver : kVersions) {
    auto w = natnet_sample(ver);
    for (std::size_t bit = 0; bit < w.size() * 8; ++bit) {
      w[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      consume(parse_natnet(w.data(), w.size(), ver));
      w[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
  }
}

TEST(MocapRobustness, GivenRandomGarbageWhenParsedThenNoCrashAndMostlyRejected) {
  std::mt19937 rng(20240607);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> len(0, 1500);
  int vicon_ok = 0, natnet_ok = 0;
  constexpr int kPackets = 20000;
  for (int i = 0; i < kPackets; ++i) {
    std::vector<std::uint8_t> g(len(rng));
    for (auto& c : g) c = static_cast<std::uint8_t>(byte(rng));
    const auto rv = parse_vicon(g.data(), g.size());
    vicon_ok += rv.ok();
    consume(rv);
    // NatNet: half the packets get a plausible header (id 7, right byte count) to go deeper
    if (i % 2 && g.size() >= 4) {
      g[0] = 7;
      g[1] = 0;
      g[2] = static_cast<std::uint8_t>(g.size() - 4);
      g[3] = static_cast<std::uint8_t>((g.size() - 4) >> 8);
    }
    for (NatNetVersion ver : kVersions) {
      const auto rn = parse_natnet(g.data(), g.size(), ver);
      natnet_ok += rn.ok();
      consume(rn);
    }
  }
  EXPECT_LT(vicon_ok, kPackets / 20);
  EXPECT_LT(natnet_ok, kPackets / 20);
}

TEST(MocapRobustness, GivenOversizedDatagramsWhenParsedThenRejectedAsOversized) {
  for (std::size_t n : {1025u, 1500u, 9000u, 65535u}) {
    std::vector<std::uint8_t> big(n, 0xAB);
    const auto r = parse_vicon(big.data(), big.size());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().reason, ParseReason::kOversized) << n;
  }
  std::vector<std::uint8_t> huge(kNatNetMaxDatagram + 1, 0);
  huge[0] = 7;
  EXPECT_EQ(parse_natnet(huge.data(), huge.size(), {4, 1}).error().reason, ParseReason::kOversized);
  // A valid frame inside a maximal datagram (65535 announced bytes, mostly devices) parses.
  std::vector<std::uint8_t> max = natnet_sample({4, 1});
  max.resize(kNatNetMaxDatagram, 0);
  max[2] = 0xFF;
  max[3] = 0xFF;
  consume(parse_natnet(max.data(), max.size(), {4, 1}));
}

TEST(MocapRobustness, GivenMaximalCountsWhenParsedThenRejectedWithoutHugeAllocation) {
  for (NatNetVersion ver : kVersions) {
    for (int section = 0; section < 9; ++section) {
      // frame number, then `section` empty sections, then a section claiming 2^31-1 items
      std::vector<std::uint8_t> d = {7, 0, 0, 0, 1, 0, 0, 0};
      const int size_fields = ver.has_section_sizes() ? 2 : 1;
      for (int s = 0; s < section * size_fields; ++s) d.insert(d.end(), {0, 0, 0, 0});
      d.insert(d.end(), {0xff, 0xff, 0xff, 0x7f});
      if (ver.has_section_sizes()) d.insert(d.end(), {0x10, 0, 0, 0});
      d.resize(d.size() + 16, 0);
      d[2] = static_cast<std::uint8_t>(d.size() - 4);
      const auto r = parse_natnet(d.data(), d.size(), ver);
      consume(r);
      EXPECT_FALSE(r.ok() && !r.value().rigid_bodies.empty());
    }
  }
}

}  // namespace
}  // namespace vlrr::mocap
