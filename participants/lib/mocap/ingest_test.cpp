#include "participants/lib/mocap/ingest.hpp"

#include "participants/lib/mocap/natnet.hpp"
#include "participants/lib/mocap/vicon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace vlrr::mocap {
namespace {

const Eigen::Vector3d kV(1.2, 0.4, -0.2);  // [m/s]
const Eigen::Vector3d kW(0.0, 0.3, 0.9);   // [rad/s] body frame

BodyPose quad_at(double t, const std::string& name = "vlrr_quad") {
  BodyPose p;
  p.name = name;
  p.seen = true;
  p.p_W = Eigen::Vector3d(-1, 0.5, 1.0) + kV * t;
  p.q_WB = quaternion_exp(kW * t);
  return p;
}

MocapConfig vicon_config(double rate_hz = 100.0) {
  MocapConfig c;
  c.source = "vicon";
  c.body_name = "vlrr_quad";
  c.stream_rate_hz = rate_hz;
  c.latency_s = 0.004;
  return c;
}

// The datagram of frame k of a 100 Hz Vicon stream with the quad and one other object.
std::vector<std::uint8_t> vicon_frame(std::uint32_t k) {
  const double t = 0.01 * k;
  BodyPose other = quad_at(0.0, "wand");
  return encode_vicon(1000 + k, {other, quad_at(t)});
}

bool feed(MocapIngest& in, const std::vector<std::uint8_t>& d, double t) { return in.on_datagram(d.data(), d.size(), t); }

TEST(MocapIngest, GivenConstantVelocityViconStreamWhenIngestedThenVelocityRatesAndStampRight) {
  MocapIngest in(vicon_config());
  for (std::uint32_t k = 0; k < 100; ++k) ASSERT_TRUE(feed(in, vicon_frame(k), 5.0 + 0.01 * k)) << k;
  const MocapSample& s = in.output();
  EXPECT_EQ(s.frame_number, 1099u);
  EXPECT_NEAR(s.stamp_s, 5.99 - 0.004, 1e-12);
  EXPECT_TRUE(s.state.p_W.isApprox(quad_at(0.99).p_W, 1e-12));
  EXPECT_LT((s.state.v_W - kV).norm(), 1e-6);
  EXPECT_LT((s.state.w_B - kW).norm(), 1e-6);
  EXPECT_EQ(in.counters().published, 100u);
  EXPECT_EQ(in.counters().frames_dropped, 0u);
}

TEST(MocapIngest, GivenReorderedAndDuplicatedDatagramsWhenIngestedThenIgnoredAndVelocityRight) {
  MocapIngest in(vicon_config());
  // arrival order: 0 1 3 2 3 4 5 5 6 ... (2 arrives late, 3 and 5 twice)
  const std::vector<std::uint32_t> order = {0, 1, 3, 2, 3, 4, 5, 5, 6, 7, 8, 9, 10, 9, 11, 12};
  double t = 0;
  int published = 0;
  for (std::uint32_t k : order) published += feed(in, vicon_frame(k), t += 0.01);
  EXPECT_EQ(published, 12);  // 0 1 3 4 5 6 7 8 9 10 11 12
  EXPECT_EQ(in.counters().duplicates, 2u);
  EXPECT_EQ(in.counters().out_of_order, 2u);
  EXPECT_EQ(in.counters().frames_dropped, 1u);  // 2 never arrived in time
  EXPECT_EQ(in.output().frame_number, 1012u);
  EXPECT_LT((in.output().state.v_W - kV).norm(), 1e-6);
}

TEST(MocapIngest, GivenDroppedFramesWhenRateKnownThenGapsCountedAndVelocityStillRight) {
  MocapIngest in(vicon_config());
  for (std::uint32_t k = 0; k < 60; ++k) {
    if (k % 4 == 1 || k % 9 == 2) continue;
    // the receive time is deliberately off: dt must come from frame numbers
    feed(in, vicon_frame(k), 0.01 * k + ((k % 3) ? 0.003 : -0.002));
  }
  EXPECT_GT(in.counters().frames_dropped, 10u);
  EXPECT_LT((in.output().state.v_W - kV).norm(), 1e-6);
}

TEST(MocapIngest, GivenOccludedBodyWhenIngestedThenNotPublishedCountedAndStaleAfterTimeout) {
  MocapIngest in(vicon_config());
  for (std::uint32_t k = 0; k < 10; ++k) feed(in, vicon_frame(k), 0.01 * k);
  BodyPose hidden = quad_at(0.1);
  hidden.seen = false;  // encoded as all zero, as Vicon does
  int published = 0;
  for (std::uint32_t k = 10; k < 40; ++k) {
    const auto d = encode_vicon(1000 + k, {quad_at(0, "wand"), hidden});
    published += feed(in, d, 0.01 * k);
  }
  EXPECT_EQ(published, 0);
  EXPECT_EQ(in.counters().body_occluded, 30u);
  EXPECT_TRUE(in.latest(0.095).has_value());
  EXPECT_FALSE(in.latest(0.39).has_value());  // last seen at 0.09, stale after 0.1 s
  EXPECT_TRUE(in.update(0.39));
  EXPECT_FALSE(in.counters().stream_stale);
  EXPECT_EQ(in.counters().stale_events, 1u);
  // the body reappears: velocity over the 0.31 s occlusion gap (> max_dt_s) is not invented
  ASSERT_TRUE(feed(in, vicon_frame(40), 0.40));
  EXPECT_FALSE(in.output().state.twist_valid);
  ASSERT_TRUE(feed(in, vicon_frame(41), 0.41));
  EXPECT_LT((in.output().state.v_W - kV).norm(), 1e-6);
}

TEST(MocapIngest, GivenBodyMissingFromFramesWhenIngestedThenCountedNotPublished) {
  MocapIngest in(vicon_config());
  const auto d = encode_vicon(1, {quad_at(0, "wand")});
  EXPECT_FALSE(feed(in, d, 0.0));
  EXPECT_EQ(in.counters().body_missing, 1u);
  EXPECT_FALSE(in.latest(0.0).has_value());
}

TEST(MocapIngest, GivenSilenceWhenCheckedThenStaleAndNothingRepublished) {
  MocapIngest in(vicon_config());
  for (std::uint32_t k = 0; k < 5; ++k) feed(in, vicon_frame(k), 0.01 * k);
  ASSERT_TRUE(in.latest(0.05).has_value());
  EXPECT_FALSE(in.update(0.1));
  EXPECT_TRUE(in.update(0.2));
  EXPECT_TRUE(in.counters().stream_stale);
  EXPECT_FALSE(in.latest(0.2).has_value());
  EXPECT_FALSE(in.latest(10.0).has_value());
  // the stream resumes: a resync, and the estimator starts over
  ASSERT_TRUE(feed(in, vicon_frame(50), 0.5));
  EXPECT_EQ(in.counters().resyncs, 1u);
  EXPECT_FALSE(in.output().state.twist_valid);
}

TEST(MocapIngest, GivenGarbageTruncatedAndOversizedDatagramsWhenIngestedThenCountedByReason) {
  MocapIngest in(vicon_config());
  auto good = vicon_frame(0);
  EXPECT_FALSE(in.on_datagram(good.data(), 40, 0.0));  // truncated
  std::vector<std::uint8_t> big(2000, 0);
  EXPECT_FALSE(feed(in, big, 0.0));
  std::vector<std::uint8_t> garbage = {0xde, 0xad, 0xbe, 0xef, 0xff, 0x01, 0x02};
  EXPECT_FALSE(feed(in, garbage, 0.0));
  EXPECT_EQ(in.counters().malformed, 3u);
  EXPECT_EQ(in.counters().datagrams, 3u);
  EXPECT_EQ(in.counters().malformed_by_reason[static_cast<std::size_t>(ParseReason::kTruncated)], 1u);
  EXPECT_EQ(in.counters().malformed_by_reason[static_cast<std::size_t>(ParseReason::kOversized)], 1u);
  EXPECT_EQ(in.counters().malformed_by_reason[static_cast<std::size_t>(ParseReason::kBadCount)], 1u);
  ASSERT_TRUE(in.last_error().has_value());
  EXPECT_EQ(in.last_error()->field, "item_count");
  EXPECT_TRUE(feed(in, good, 0.0));  // and a good one still goes through
}

// GIVEN a Vicon stream (no timestamps) of unknown rate whose datagrams arrive in bursts — a
// loaded machine: the socket queues frames while the process is not scheduled, then four
// come within 0.1 ms — WHEN ingested THEN the rate is measured from the frame numbers and
// velocity and rates stay right. On receive times alone they were off by orders of
// magnitude (a mission flight saw 800 m/s).
TEST(MocapIngest, GivenViconBurstsOfUnknownRateWhenIngestedThenRateMeasuredAndVelocityRight) {
  MocapIngest in(vicon_config(0.0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> late(0.0, 0.004);
  double worst_v = 0, worst_w = 0, late_v = 0, late_w = 0;
  for (std::uint32_t k = 0; k < 300; ++k) {  // 3 s of a 100 Hz stream
    // delivered in bursts: frames 4n..4n+3 all at the time of frame 4n+3 (+ jitter, + 0.03 ms each)
    const double t_rx = 0.01 * (4 * (k / 4) + 3) + late(rng) + 3e-5 * (k % 4);
    ASSERT_TRUE(feed(in, vicon_frame(k), t_rx)) << k;
    const double ev = (in.output().state.v_W - kV).norm(), ew = (in.output().state.w_B - kW).norm();
    if (k >= 100) worst_v = std::max(worst_v, ev), worst_w = std::max(worst_w, ew);  // after 1 s
    if (k >= 220) late_v = std::max(late_v, ev), late_w = std::max(late_w, ew);      // rate frozen (2 s)
  }
  EXPECT_NEAR(in.measured_rate_hz(), 100.0, 0.5);
  // The rate over 1 s of 40 ms bursts is good to a few percent, over 2 s to under one.
  EXPECT_LT(worst_v, 0.03 * kV.norm()) << "worst velocity error after 1 s";
  EXPECT_LT(worst_w, 0.03 * kW.norm()) << "worst rate error after 1 s";
  EXPECT_LT(late_v, 0.01 * kV.norm()) << "worst velocity error after 2.2 s";
  EXPECT_LT(late_w, 0.01 * kW.norm()) << "worst rate error after 2.2 s";
}

// GIVEN a hovering body on a Vicon stream of unknown rate whose first eight datagrams arrive
// together (the start-up burst: the socket filled before the ingest read it) with a millimetre
// of noise WHEN ingested THEN no velocity comes of the burst: zero until the rate is measured,
// then the noise over a frame time. On receive times the burst read 12 m/s (over DDS the
// monitor braked the hovering vehicle on it, into a stand).
TEST(MocapIngest, GivenStartUpBurstOfUnknownRateWhenIngestedThenNoVelocitySpike) {
  MocapIngest in(vicon_config(0.0));
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.001);
  double worst = 0;
  for (std::uint32_t k = 0; k < 100; ++k) {  // 0.5 s of a 200 Hz stream
    BodyPose p = quad_at(0.0);
    p.p_W += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const double t_rx = k < 8 ? 2e-4 * k : 0.005 * k;  // the burst: 0.2 ms apart
    ASSERT_TRUE(feed(in, encode_vicon(1000 + k, {p}), t_rx)) << k;
    worst = std::max(worst, in.output().state.v_W.norm());
  }
  EXPECT_GT(in.measured_rate_hz(), 0.0);
  EXPECT_LT(worst, 1.0) << "velocity of a hovering body, noise 1 mm";
  EXPECT_TRUE(in.output().state.twist_valid);
}

TEST(MocapIngest, GivenNatNetStreamWithTrailerTimestampsWhenRateUnknownThenVelocityFromSourceTime) {
  MocapConfig c;
  c.source = "natnet";
  c.body_id = 4;
  c.natnet_major = 4;
  c.natnet_minor = 1;
  c.stream_rate_hz = 0;  // unknown: use the trailer timestamp, not the jittery receive time
  MocapIngest in(c);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  for (int k = 0; k < 120; ++k) {
    const double t = 0.008 * k;  // 125 Hz
    NatNetFrame f;
    f.frame_number = 500 + k;
    BodyPose p = quad_at(t);
    p.id = 4;
    BodyPose other = quad_at(0);
    other.id = 9;
    f.rigid_bodies = {to_natnet_body(other), to_natnet_body(p)};
    NatNetTrailer tr;
    tr.timestamp_s = 77.0 + t;
    f.trailer = tr;
    NatNetTestExtras x;
    x.skeletons = 1;
    x.labeled_markers = 3;
    const auto d = encode_natnet(f, {4, 1}, x);
    ASSERT_TRUE(feed(in, d, 3.0 + t + jitter(rng))) << k << (in.last_error() ? in.last_error()->message : "");
  }
  // float32 positions on the wire: velocity good to float rounding over 8 ms
  EXPECT_LT((in.output().state.v_W - kV).norm(), 1e-3);
  EXPECT_EQ(in.output().frame_number, 619u);
}

TEST(MocapIngest, GivenConfigYamlWhenLoadedThenFieldsSetAndBadValuesNamed) {
  const MocapConfig c = load_config<MocapConfig>(
      load_yaml_string("mocap:\n  source: natnet\n  body_id: 3\n  stream_rate_hz: 120\n"
                       "  estimator: {filter: lowpass, lowpass_cutoff_hz: 8}\n  health: {stale_timeout_s: 0.25}\n",
                       "m.yaml"),
      "m.yaml", "mocap");
  EXPECT_EQ(c.source, "natnet");
  EXPECT_EQ(c.body_id, 3);
  EXPECT_DOUBLE_EQ(c.stream_rate_hz, 120.0);
  EXPECT_EQ(c.estimator.filter, "lowpass");
  EXPECT_DOUBLE_EQ(c.health.stale_timeout_s, 0.25);

  auto error_of = [](const std::string& yaml) -> std::string {
    try {
      load_config<MocapConfig>(load_yaml_string(yaml, "m.yaml"), "m.yaml", "mocap");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("mocap: {source: optitrack}").find("mocap.source: must be one of {vicon, natnet}"),
            std::string::npos);
  EXPECT_NE(error_of("mocap: {estimator: {alpha: 0.9, beta: 2.5}}").find("mocap.estimator.beta: must be < 4 - 2"),
            std::string::npos)
      << error_of("mocap: {estimator: {alpha: 0.9, beta: 2.5}}");
  EXPECT_NE(error_of("mocap: {body_name: abcdefghijklmnopqrstuvwxyz}").find("mocap.body_name: Vicon object names"),
            std::string::npos);
  EXPECT_NE(error_of("mocap: {health: {stale_timeout_s: 0}}").find("mocap.health.stale_timeout_s: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("mocap: {stream_rate_hz: 2}").find("mocap.stream_rate_hz: one frame"), std::string::npos);
  EXPECT_NE(error_of("mocap: {natnet_major: 2}").find("mocap.natnet_major: must be >= 3"), std::string::npos);
  EXPECT_NE(error_of("mocap: {latency: 1}").find("mocap.latency: unknown key"), std::string::npos);
  EXPECT_NE(dump_config(MocapConfig{}).find("stale_timeout_s"), std::string::npos);
}

}  // namespace
}  // namespace vlrr::mocap
