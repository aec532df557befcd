// The injected clock: one per process, so simulation, replay and hardware share code.
// Times are nanoseconds since the Unix epoch (the stamps ROS 2 uses).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

namespace vlrr {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t now_ns() const = 0;
  double now_s() const { return static_cast<double>(now_ns()) * 1e-9; }
};

// Wall-clock time (CLOCK_REALTIME), as stamps on the wire.
class SystemClock final : public Clock {
 public:
  int64_t now_ns() const override;
};

// A clock that moves only when told (tests, lockstep simulation, bag replay).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(int64_t start_ns = 0) : t_(start_ns) {}
  int64_t now_ns() const override { return t_.load(); }
  void set_ns(int64_t t) { t_.store(t); }
  void advance_ns(int64_t dt) { t_.fetch_add(dt); }

 private:
  std::atomic<int64_t> t_;
};

// ROS 2's use_sim_time: time comes from /clock ticks (`vlrr bag play --clock`, or
// `ros2 bag play --clock`). Between ticks it runs on at the playback rate, measured over
// all ticks since the first (or since a restart), so 100 Hz loops see smooth time from a
// 40-100 Hz /clock and one late tick does not bend it; when the
// ticks stop, time keeps going at that rate, so recorded inputs age and go stale as they
// would on a real vehicle, instead of staying fresh forever. A tick more than 0.5 s behind
// the time already handed out (playback restarted, --loop) resets the clock to it;
// otherwise time never runs backwards. 0 before the first tick.
class SimTimeClock final : public Clock {
 public:
  // monotonic_ns: the local steady time source; empty: std::chrono::steady_clock.
  explicit SimTimeClock(int64_t (*monotonic_ns)() = nullptr);
  int64_t now_ns() const override;
  void on_tick(int64_t t_ns);
  bool started() const { return started_.load(); }
  uint64_t ticks() const { return ticks_.load(); }

 private:
  int64_t (*mono_)();
  mutable std::mutex mutex_;
  int64_t tick_ns_ = 0, tick_mono_ns_ = 0;      // the last tick and when it came
  int64_t anchor_ns_ = 0, anchor_mono_ns_ = 0;  // the first tick (since a restart)
  double rate_ = 1.0;                          // sim ns per local ns since the anchor
  mutable int64_t last_out_ns_ = 0;        // never hand out less than this (until a reset)
  std::atomic<bool> started_{false};
  std::atomic<uint64_t> ticks_{0};
};

// Monotonic seconds for measuring durations (never for stamps).
double monotonic_s();

}  // namespace vlrr
