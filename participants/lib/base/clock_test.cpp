// SimTimeClock: ROS 2's use_sim_time, driven by /clock ticks, with a fake steady clock.
#include "participants/lib/base/clock.hpp"

#include <gtest/gtest.h>

namespace vlrr {
namespace {

int64_t g_mono_ns = 0;
int64_t fake_mono() { return g_mono_ns; }

constexpr int64_t kMs = 1'000'000;

// GIVEN no tick yet THEN time is 0 and the clock is not started.
TEST(SimTimeClock, GivenNoTickThenZero) {
  SimTimeClock c(&fake_mono);
  EXPECT_FALSE(c.started());
  EXPECT_EQ(c.now_ns(), 0);
}

// GIVEN ticks 10 ms apart in both times WHEN asked between ticks THEN time runs on at rate 1.
TEST(SimTimeClock, GivenRealTimeTicksWhenBetweenTicksThenExtrapolates) {
  SimTimeClock c(&fake_mono);
  const int64_t t0 = 1'700'000'000'000'000'000;
  for (int k = 0; k < 5; ++k) {
    g_mono_ns = 1000 * kMs + k * 10 * kMs;
    c.on_tick(t0 + k * 10 * kMs);
  }
  EXPECT_TRUE(c.started());
  EXPECT_EQ(c.ticks(), 5u);
  g_mono_ns += 4 * kMs;
  EXPECT_NEAR(static_cast<double>(c.now_ns() - (t0 + 44 * kMs)), 0.0, 1e3);
  // and once the ticks stop, time goes on (recorded inputs then age)
  g_mono_ns += 1000 * kMs;
  EXPECT_NEAR(static_cast<double>(c.now_ns() - (t0 + 1044 * kMs)), 0.0, 1e3);
}

// GIVEN playback at twice real time THEN the extrapolation learns the rate.
TEST(SimTimeClock, GivenDoubleRateTicksThenExtrapolatesAtDoubleRate) {
  SimTimeClock c(&fake_mono);
  for (int k = 0; k < 40; ++k) {
    g_mono_ns = k * 10 * kMs;
    c.on_tick(k * 20 * kMs);
  }
  g_mono_ns += 5 * kMs;
  EXPECT_NEAR(static_cast<double>(c.now_ns()), static_cast<double>(39 * 20 * kMs + 10 * kMs), 0.05 * kMs);
}

// GIVEN a steady /clock with one tick 30 ms late THEN the rate stays ~1 (no jump ahead).
TEST(SimTimeClock, GivenOneLateTickThenRateBarelyMoves) {
  SimTimeClock c(&fake_mono);
  for (int k = 0; k < 50; ++k) {
    g_mono_ns = k * 10 * kMs + (k == 40 ? 30 * kMs : 0);
    c.on_tick(k * 10 * kMs);
  }
  g_mono_ns = 49 * 10 * kMs + 8 * kMs;
  EXPECT_NEAR(static_cast<double>(c.now_ns()), static_cast<double>(49 * 10 * kMs + 8 * kMs), 0.1 * kMs);
}

// GIVEN time handed out past a late tick THEN time does not run backwards; GIVEN a tick
// far behind (playback restarted) THEN the clock follows it back.
TEST(SimTimeClock, GivenLateTickThenMonotonicGivenRestartThenFollows) {
  SimTimeClock c(&fake_mono);
  g_mono_ns = 0;
  c.on_tick(1000 * kMs);
  g_mono_ns = 10 * kMs;
  c.on_tick(1010 * kMs);
  g_mono_ns = 30 * kMs;
  const int64_t handed = c.now_ns();  // ~1030 ms
  c.on_tick(1020 * kMs);              // a tick that was late on the way
  EXPECT_GE(c.now_ns(), handed);
  c.on_tick(5 * kMs);  // restart: more than 0.5 s behind
  EXPECT_LT(c.now_ns(), 10 * kMs);
}

}  // namespace
}  // namespace vlrr
