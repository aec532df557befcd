// Health of one motion-capture stream and the body tracked in it.
//
// Inputs (clock injected: every call takes now_s, the caller's clock [s]):
//   on_malformed(reason)          a datagram the parser rejected
//   on_frame(frame_number, now)   a parsed frame; the verdict says whether to use it
//   on_body_seen / _occluded / _missing   what the frame said about the tracked body
//   update(now)                   evaluates staleness (call on a timer as well as per frame)
// Outputs: counters() for a status message; stream_stale(now) / body_stale(now).
//
// Frame sequencing (frame numbers compared modulo 2^32, so the Vicon uint32 and NatNet int32
// counters may wrap): with d = frame - last accepted frame,
//   d == 0  duplicate      -> ignored, counted
//   d < 0   out of order   -> ignored, counted (a late datagram must not move time backwards)
//   d > 1   gap            -> accepted; d - 1 frames counted as dropped
// A source that restarts (frame numbers jump back for good) would be rejected forever, so the
// next frame is accepted as a resync (counted, verdict kResync: the caller restarts its
// estimator) when the stream is stale or after resync_after_frames consecutive rejects.
// Staleness: the stream is stale when no frame was accepted for stale_timeout_s (or none
// ever); the body is stale when it was not seen (fresh, un-occluded) for stale_timeout_s.
// stale_events counts fresh -> stale transitions. Nothing stale should be published: the
// ingest gates its output on body_stale(now).
#pragma once

#include "participants/lib/base/config.hpp"
#include "participants/lib/mocap/parse_result.hpp"

#include <array>
#include <cstdint>

namespace vlrr::mocap {

struct HealthConfig {
  double stale_timeout_s = 0.1;   // [s] no fresh frame / body for this long: stale
  int resync_after_frames = 20;   // consecutive duplicate/out-of-order frames that mean a restarted source

  template <class V>
  void visit(V& v) {
    v("stale_timeout_s", stale_timeout_s, greater_than(0.0));
    v("resync_after_frames", resync_after_frames, in_range(1, 1000000));
  }
};

struct HealthCounters {
  std::uint64_t datagrams = 0;         // every datagram handed in (parsed or not)
  std::uint64_t frames_accepted = 0;   // frames used (in order, not duplicate)
  std::uint64_t frames_dropped = 0;    // frames missing from the sequence (sum of gaps)
  std::uint64_t duplicates = 0;        // ignored: same frame number again
  std::uint64_t out_of_order = 0;      // ignored: older than the last accepted frame
  std::uint64_t resyncs = 0;           // sequence restarted (source restart or after stale)
  std::uint64_t body_seen = 0;         // accepted frames in which the body had a valid pose
  std::uint64_t body_occluded = 0;     // accepted frames with the body NaN / all-zero / untracked
  std::uint64_t body_missing = 0;      // accepted frames without the body at all
  std::uint64_t published = 0;         // samples handed to the publisher
  std::uint64_t stale_events = 0;      // fresh -> stale transitions of the body
  std::uint64_t malformed = 0;         // datagrams rejected by the parser
  std::array<std::uint64_t, kParseReasonCount> malformed_by_reason{};  // indexed by ParseReason
  bool stream_stale = true;            // as of the last update()
  bool body_stale = true;              // as of the last update()
};

enum class FrameVerdict : std::uint8_t { kAccept, kResync, kDuplicate, kOutOfOrder };

class StreamHealth {
 public:
  explicit StreamHealth(HealthConfig config = {});

  void on_datagram() { ++c_.datagrams; }
  void on_malformed(ParseReason reason);
  FrameVerdict on_frame(std::uint32_t frame_number, double now_s);
  void on_body_seen(double now_s);
  void on_body_occluded() { ++c_.body_occluded; }
  void on_body_missing() { ++c_.body_missing; }
  void on_published() { ++c_.published; }

  // Re-evaluates staleness at now_s and returns body_stale.
  bool update(double now_s);
  bool stream_stale(double now_s) const;
  bool body_stale(double now_s) const;

  const HealthCounters& counters() const { return c_; }
  const HealthConfig& config() const { return cfg_; }

 private:
  HealthConfig cfg_;
  HealthCounters c_;
  bool have_frame_ = false;
  std::uint32_t last_frame_ = 0;
  int rejects_in_row_ = 0;
  bool have_frame_time_ = false, have_seen_time_ = false;
  double last_frame_s_ = 0, last_seen_s_ = 0;
  bool body_was_fresh_ = false;
};

}  // namespace vlrr::mocap
