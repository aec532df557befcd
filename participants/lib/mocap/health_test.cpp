#include "participants/lib/mocap/health.hpp"

#include <gtest/gtest.h>

namespace vlrr::mocap {
namespace {

HealthConfig cfg(double stale_s = 0.1, int resync = 5) {
  HealthConfig c;
  c.stale_timeout_s = stale_s;
  c.resync_after_frames = resync;
  return c;
}

TEST(MocapHealth, GivenInOrderFramesWhenCountedThenAllAcceptedNoneDropped) {
  StreamHealth h(cfg());
  for (std::uint32_t f = 10; f < 20; ++f) EXPECT_EQ(h.on_frame(f, 0.01 * f), FrameVerdict::kAccept);
  EXPECT_EQ(h.counters().frames_accepted, 10u);
  EXPECT_EQ(h.counters().frames_dropped, 0u);
}

TEST(MocapHealth, GivenGapsWhenCountedThenDroppedFramesSummed) {
  StreamHealth h(cfg());
  h.on_frame(1, 0.00);
  h.on_frame(2, 0.01);
  EXPECT_EQ(h.on_frame(5, 0.02), FrameVerdict::kAccept);  // 3, 4 lost
  h.on_frame(6, 0.03);
  h.on_frame(16, 0.04);  // 7..15 lost
  EXPECT_EQ(h.counters().frames_dropped, 2u + 9u);
}

TEST(MocapHealth, GivenDuplicatesAndLateFramesWhenCountedThenIgnored) {
  StreamHealth h(cfg());
  h.on_frame(1, 0.00);
  h.on_frame(3, 0.01);
  EXPECT_EQ(h.on_frame(3, 0.011), FrameVerdict::kDuplicate);
  EXPECT_EQ(h.on_frame(2, 0.012), FrameVerdict::kOutOfOrder);  // arrived after 3
  EXPECT_EQ(h.on_frame(4, 0.02), FrameVerdict::kAccept);
  EXPECT_EQ(h.counters().duplicates, 1u);
  EXPECT_EQ(h.counters().out_of_order, 1u);
  EXPECT_EQ(h.counters().frames_dropped, 1u);  // 2 was counted lost when 3 came
  EXPECT_EQ(h.counters().frames_accepted, 3u);
}

TEST(MocapHealth, GivenFrameNumberWrapWhenCountedThenInOrder) {
  StreamHealth h(cfg());
  h.on_frame(0xFFFFFFFEu, 0.00);
  EXPECT_EQ(h.on_frame(0xFFFFFFFFu, 0.01), FrameVerdict::kAccept);
  EXPECT_EQ(h.on_frame(0u, 0.02), FrameVerdict::kAccept);
  EXPECT_EQ(h.on_frame(2u, 0.03), FrameVerdict::kAccept);
  EXPECT_EQ(h.counters().frames_dropped, 1u);
  EXPECT_EQ(h.on_frame(0xFFFFFFFFu, 0.04), FrameVerdict::kOutOfOrder);
}

TEST(MocapHealth, GivenSourceRestartWhenFramesJumpBackThenResyncAfterConfiguredRejects) {
  StreamHealth h(cfg(10.0, 5));
  for (std::uint32_t f = 1000; f < 1005; ++f) h.on_frame(f, 0.01 * (f - 1000));
  for (std::uint32_t f = 1; f < 5; ++f) EXPECT_EQ(h.on_frame(f, 0.1 + 0.01 * f), FrameVerdict::kOutOfOrder) << f;
  EXPECT_EQ(h.on_frame(5, 0.2), FrameVerdict::kResync);
  EXPECT_EQ(h.on_frame(6, 0.21), FrameVerdict::kAccept);
  EXPECT_EQ(h.counters().resyncs, 1u);
  EXPECT_EQ(h.counters().out_of_order, 4u);
}

TEST(MocapHealth, GivenNoFrameForStaleTimeoutWhenUpdatedThenStaleReportedAndNextFrameResyncs) {
  StreamHealth h(cfg(0.1));
  EXPECT_TRUE(h.update(0.0));  // nothing yet: stale
  EXPECT_TRUE(h.counters().stream_stale);
  h.on_frame(100, 1.0);
  h.on_body_seen(1.0);
  EXPECT_FALSE(h.update(1.05));
  EXPECT_FALSE(h.counters().stream_stale);
  EXPECT_TRUE(h.update(1.2));
  EXPECT_TRUE(h.counters().stream_stale);
  EXPECT_TRUE(h.counters().body_stale);
  EXPECT_EQ(h.counters().stale_events, 1u);
  EXPECT_TRUE(h.update(1.3));
  EXPECT_EQ(h.counters().stale_events, 1u);  // one transition, not one per check
  // after the silence, even an older frame number starts a new sequence
  EXPECT_EQ(h.on_frame(3, 1.4), FrameVerdict::kResync);
  // in order but after a silence: also a resync (the estimator must not bridge it)
  h.on_frame(4, 1.41);
  EXPECT_EQ(h.on_frame(5, 2.0), FrameVerdict::kResync);
}

TEST(MocapHealth, GivenBodyOccludedWhileStreamRunsWhenUpdatedThenBodyStaleStreamFresh) {
  StreamHealth h(cfg(0.1));
  h.on_frame(1, 0.0);
  h.on_body_seen(0.0);
  for (std::uint32_t f = 2; f < 30; ++f) {
    h.on_frame(f, 0.01 * f);
    h.on_body_occluded();
  }
  EXPECT_TRUE(h.update(0.29));
  EXPECT_FALSE(h.counters().stream_stale);
  EXPECT_TRUE(h.counters().body_stale);
  EXPECT_EQ(h.counters().body_occluded, 28u);
}

TEST(MocapHealth, GivenMalformedDatagramsWhenCountedThenByReason) {
  StreamHealth h;
  h.on_malformed(ParseReason::kTruncated);
  h.on_malformed(ParseReason::kTruncated);
  h.on_malformed(ParseReason::kOversized);
  EXPECT_EQ(h.counters().malformed, 3u);
  EXPECT_EQ(h.counters().malformed_by_reason[static_cast<std::size_t>(ParseReason::kTruncated)], 2u);
  EXPECT_EQ(h.counters().malformed_by_reason[static_cast<std::size_t>(ParseReason::kOversized)], 1u);
  EXPECT_STREQ(to_string(ParseReason::kBadItemSize), "bad_item_size");
}

}  // namespace
}  // namespace vlrr::mocap
