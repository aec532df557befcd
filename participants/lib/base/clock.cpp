#include "participants/lib/base/clock.hpp"

#include <algorithm>
#include <chrono>

namespace vlrr {

int64_t SystemClock::now_ns() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {
constexpr int64_t kRestartNs = 500'000'000;       // a tick this far behind is a restart, not jitter
constexpr int64_t kRateBaselineNs = 200'000'000;  // measure the rate over at least this much
int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

SimTimeClock::SimTimeClock(int64_t (*monotonic_ns)()) : mono_(monotonic_ns ? monotonic_ns : &steady_ns) {}

void SimTimeClock::on_tick(int64_t t_ns) {
  const int64_t m = mono_();
  std::lock_guard<std::mutex> l(mutex_);
  if (!started_.load() || t_ns + kRestartNs < last_out_ns_) {
    // First tick, or a restart (loop, new playback): follow it, and measure the rate anew.
    anchor_ns_ = t_ns;
    anchor_mono_ns_ = m;
    rate_ = 1.0;
    last_out_ns_ = std::min(last_out_ns_, t_ns);
  } else if (m - anchor_mono_ns_ >= kRateBaselineNs && t_ns >= anchor_ns_) {
    // The playback rate over everything since the anchor: one late tick barely moves it.
    rate_ = static_cast<double>(t_ns - anchor_ns_) / static_cast<double>(m - anchor_mono_ns_);
  }  // a tick a little behind what was handed out (jitter): time waits for it to catch up
  tick_ns_ = t_ns;
  tick_mono_ns_ = m;
  started_.store(true);
  ticks_.fetch_add(1);
}

int64_t SimTimeClock::now_ns() const {
  const int64_t m = mono_();
  std::lock_guard<std::mutex> l(mutex_);
  if (!started_.load()) return 0;
  const int64_t t = tick_ns_ + static_cast<int64_t>(rate_ * static_cast<double>(m - tick_mono_ns_));
  if (t > last_out_ns_) last_out_ns_ = t;
  return last_out_ns_;
}

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace vlrr
