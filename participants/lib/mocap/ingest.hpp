// The motion-capture ingest core: datagram in, stamped body state out. No DDS, no sockets.
//
// Inputs:  on_datagram(bytes, size, t_receive_s) for every UDP datagram, with the receive
//          time from the process's injected clock [s]; update(now_s) on a timer.
// Outputs: output() after on_datagram returned true: the tracked body's pose and twist,
//          stamped t_receive_s - latency_s; latest(now_s) for a publisher on a timer, which
//          is empty while the body is stale, so nothing stale is ever republished.
//          counters() for the status message; last_error() for a rate-limited log.
// Pipeline: parse (vicon | natnet) -> StreamHealth::on_frame (duplicates and out-of-order
//          frames dropped, gaps counted, resync restarts the estimator) -> select the body
//          (missing / occluded bodies counted, not published) -> time base -> StateEstimator.
// Time base for the estimator: frame number / stream_rate_hz when the rate is configured
// (jitter-free, a missing frame gives twice the dt); else the NatNet trailer timestamp when
// present; else frame number / the frame rate measured from frame numbers over receive time
// (measured_rate_hz(); receive times for the first few frames only).
#pragma once

#include "participants/lib/mocap/estimator.hpp"
#include "participants/lib/mocap/health.hpp"
#include "participants/lib/mocap/mocap_config.hpp"
#include "participants/lib/mocap/parse_result.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>

namespace vlrr::mocap {

struct MocapSample {
  double stamp_s = 0;              // [s] receive time - latency, process clock
  std::uint32_t frame_number = 0;  // source frame number (NatNet int32 reinterpreted)
  BodyState state;                 // pose, velocity (world) and body rates
};

class MocapIngest {
 public:
  // The config is taken as validated (load_config runs validate); enum strings are re-checked
  // and a bad one throws std::invalid_argument.
  explicit MocapIngest(MocapConfig config);

  // Returns true when output() holds a new sample of the tracked body.
  bool on_datagram(const std::uint8_t* data, std::size_t size, double t_receive_s);
  const MocapSample& output() const { return out_; }
  // The last sample if the body is fresh at now_s, else nothing.
  std::optional<MocapSample> latest(double now_s) const;
  // Re-evaluates staleness (call on a timer); returns true when the body is stale.
  bool update(double now_s) { return health_.update(now_s); }

  const HealthCounters& counters() const { return health_.counters(); }
  const std::optional<ParseError>& last_error() const { return last_error_; }
  const MocapConfig& config() const { return cfg_; }
  // [Hz] the frame rate measured when stream_rate_hz is 0 and frames carry no time (0: not yet).
  double measured_rate_hz() const { return measured_rate_hz_; }

 private:
  double sample_time(std::uint32_t frame_number, const std::optional<double>& source_time_s, double t_receive_s,
                     bool resync);
  // df: frames since the previous call; restart: the stream (re)started with this frame.
  double auto_rate_time(std::int32_t df, double t_receive_s, bool restart);

  MocapConfig cfg_;
  EulerConvention euler_;
  NatNetVersion natnet_;
  StreamHealth health_;
  StateEstimator estimator_;
  std::optional<ParseError> last_error_;
  MocapSample out_;
  bool have_out_ = false;
  bool have_base_ = false;
  std::int64_t frames_since_base_ = 0;
  std::uint32_t last_frame_ = 0;
  double base_receive_s_ = 0.0;  // [s] receive time of the frame the count restarted at
  double auto_t_s_ = 0.0;
  double measured_rate_hz_ = 0.0;
  bool rate_frozen_ = false;
};

}  // namespace vlrr::mocap
