#include "participants/lib/mocap/ingest.hpp"

#include <algorithm>

#include "participants/lib/mocap/natnet.hpp"
#include "participants/lib/mocap/vicon.hpp"

#include <cmath>
#include <stdexcept>

namespace vlrr::mocap {

MocapIngest::MocapIngest(MocapConfig config)
    : cfg_(std::move(config)),
      euler_(cfg_.euler()),
      natnet_(cfg_.natnet_version()),
      health_(cfg_.health),
      estimator_(cfg_.estimator) {
  if (cfg_.source != "vicon" && cfg_.source != "natnet")
    throw std::invalid_argument("mocap: source must be vicon or natnet, got '" + cfg_.source + "'");
  if (!cfg_.is_vicon() && !natnet_.supported())
    throw std::invalid_argument("mocap: NatNet version must be 3.x or 4.x");
}

double MocapIngest::sample_time(std::uint32_t frame_number, const std::optional<double>& source_time_s,
                                double t_receive_s, bool resync) {
  // Frames since the stream (re)started: what both frame-number time bases count.
  const bool restart = !have_base_ || resync;
  const std::int32_t df = restart ? 0 : static_cast<std::int32_t>(frame_number - last_frame_);
  if (restart) {
    have_base_ = true;
    frames_since_base_ = 0;
    base_receive_s_ = t_receive_s;
  }
  frames_since_base_ += df;
  last_frame_ = frame_number;
  if (cfg_.stream_rate_hz > 0) return static_cast<double>(frames_since_base_) / cfg_.stream_rate_hz;
  if (source_time_s) return *source_time_s;
  return auto_rate_time(df, t_receive_s, restart);
}

// Rate unknown and no source timestamp (Vicon's datastream carries none): the frame rate is
// measured as frames per second of receive time since the stream (re)started — over a long
// window a late or bunched datagram moves it by a few parts per thousand — and the estimator
// advances by Δframes / that rate. Receive times alone fail under CPU load: datagrams that
// queued in the socket while the process was not scheduled arrive together, dt → 0, and a
// millimetre of noise over 0.1 ms is a velocity of 10 m/s (seen: 800 m/s and 300 rad/s in a
// loaded mission, and the fallback flipped the vehicle on it). Frozen after
// kRateWindowS; kept across resyncs (the camera rate does not change).
double MocapIngest::auto_rate_time(std::int32_t df, double t_receive_s, bool restart) {
  constexpr double kMinWindowS = 0.05, kRateWindowS = 2.0;
  constexpr int kMinFrames = 5;
  if (restart) {
    auto_t_s_ = t_receive_s;
    return auto_t_s_;
  }
  const double window = t_receive_s - base_receive_s_;
  if (!rate_frozen_ && window >= kMinWindowS && frames_since_base_ >= kMinFrames) {
    measured_rate_hz_ = static_cast<double>(frames_since_base_) / window;
    if (window >= kRateWindowS) rate_frozen_ = true;
  }
  if (measured_rate_hz_ > 0) {
    auto_t_s_ += df / measured_rate_hz_;
  } else {
    auto_t_s_ = std::max(auto_t_s_, t_receive_s);  // the first few frames: receive time
  }
  return auto_t_s_;
}

bool MocapIngest::on_datagram(const std::uint8_t* data, std::size_t size, double t_receive_s) {
  health_.on_datagram();
  std::uint32_t frame_number = 0;
  BodyPose pose;
  bool found = false;
  std::optional<double> source_time_s;

  if (cfg_.is_vicon()) {
    auto parsed = parse_vicon(data, size);
    if (!parsed) {
      health_.on_malformed(parsed.error().reason);
      last_error_ = parsed.error();
      return false;
    }
    frame_number = parsed.value().frame_number;
    if (const ViconItem* item = find_vicon_item(parsed.value(), cfg_.body_name)) {
      pose = to_body_pose(*item, euler_);
      found = true;
    }
  } else {
    auto parsed = parse_natnet(data, size, natnet_);
    if (!parsed) {
      health_.on_malformed(parsed.error().reason);
      last_error_ = parsed.error();
      return false;
    }
    frame_number = static_cast<std::uint32_t>(parsed.value().frame_number);
    if (const NatNetRigidBody* body = find_natnet_body(parsed.value(), cfg_.body_id)) {
      pose = to_body_pose(*body);
      found = true;
    }
    if (parsed.value().trailer && std::isfinite(parsed.value().trailer->timestamp_s))
      source_time_s = parsed.value().trailer->timestamp_s;
  }

  const FrameVerdict verdict = health_.on_frame(frame_number, t_receive_s);
  if (verdict == FrameVerdict::kDuplicate || verdict == FrameVerdict::kOutOfOrder) return false;
  const bool resync = verdict == FrameVerdict::kResync;
  if (resync) estimator_.reset();
  // Keep the frame time base moving even when the body is not in this frame.
  const double t_s = sample_time(frame_number, source_time_s, t_receive_s, resync);

  if (!found) {
    health_.on_body_missing();
    return false;
  }
  if (!pose.seen) {
    health_.on_body_occluded();
    return false;
  }
  // Until the time base is known (the first ~50 ms of a Vicon stream of unknown rate run on
  // receive times), no twist: two datagrams of the start-up burst 0.1 ms apart made 12 m/s of
  // a millimetre of noise, and the monitor's hold braked the hovering vehicle into a stand
  // (seen over DDS). The pose flows; the velocity starts from the first frame-timed pair.
  if (!(cfg_.stream_rate_hz > 0 || source_time_s || measured_rate_hz_ > 0)) estimator_.reset();
  if (!estimator_.update(t_s, pose.p_W, pose.q_WB)) {
    health_.on_body_occluded();  // non-finite after conversion: treat as not seen
    return false;
  }
  health_.on_body_seen(t_receive_s);
  out_.stamp_s = t_receive_s - cfg_.latency_s;
  out_.frame_number = frame_number;
  out_.state = estimator_.output();
  have_out_ = true;
  health_.on_published();
  return true;
}

std::optional<MocapSample> MocapIngest::latest(double now_s) const {
  if (!have_out_ || health_.body_stale(now_s)) return std::nullopt;
  return out_;
}

}  // namespace vlrr::mocap
