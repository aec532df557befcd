#include "participants/lib/mocap/health.hpp"

namespace vlrr::mocap {

StreamHealth::StreamHealth(HealthConfig config) : cfg_(config) {}

void StreamHealth::on_malformed(ParseReason reason) {
  ++c_.malformed;
  const auto i = static_cast<std::size_t>(reason);
  if (i < c_.malformed_by_reason.size()) ++c_.malformed_by_reason[i];
}

FrameVerdict StreamHealth::on_frame(std::uint32_t frame_number, double now_s) {
  FrameVerdict verdict = FrameVerdict::kAccept;
  if (!have_frame_) {
    verdict = FrameVerdict::kAccept;
  } else {
    // Signed distance modulo 2^32 (two's complement of the unsigned difference).
    const auto d = static_cast<std::int32_t>(frame_number - last_frame_);
    const bool was_stale = stream_stale(now_s);
    if (d <= 0) {
      ++rejects_in_row_;
      if (was_stale || rejects_in_row_ >= cfg_.resync_after_frames) {
        verdict = FrameVerdict::kResync;
      } else {
        if (d == 0) ++c_.duplicates;
        else ++c_.out_of_order;
        return d == 0 ? FrameVerdict::kDuplicate : FrameVerdict::kOutOfOrder;
      }
    } else {
      if (was_stale) verdict = FrameVerdict::kResync;  // continuity unknown after a silence
      if (d > 1) c_.frames_dropped += static_cast<std::uint64_t>(d - 1);
    }
  }
  if (verdict == FrameVerdict::kResync) ++c_.resyncs;
  rejects_in_row_ = 0;
  have_frame_ = true;
  last_frame_ = frame_number;
  have_frame_time_ = true;
  last_frame_s_ = now_s;
  ++c_.frames_accepted;
  update(now_s);
  return verdict;
}

void StreamHealth::on_body_seen(double now_s) {
  ++c_.body_seen;
  have_seen_time_ = true;
  last_seen_s_ = now_s;
  update(now_s);
}

bool StreamHealth::stream_stale(double now_s) const {
  return !have_frame_time_ || now_s - last_frame_s_ > cfg_.stale_timeout_s;
}

bool StreamHealth::body_stale(double now_s) const {
  return !have_seen_time_ || now_s - last_seen_s_ > cfg_.stale_timeout_s;
}

bool StreamHealth::update(double now_s) {
  c_.stream_stale = stream_stale(now_s);
  c_.body_stale = body_stale(now_s);
  if (c_.body_stale && body_was_fresh_) ++c_.stale_events;
  body_was_fresh_ = !c_.body_stale;
  return c_.body_stale;
}

}  // namespace vlrr::mocap
