#include "participants/lib/base/shutdown.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <thread>

#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/log.hpp"

namespace vlrr {
namespace {

TEST(Shutdown, GivenSigtermWhenRaisedThenWaitReturnsWithSignal) {
  Shutdown sd;
  EXPECT_FALSE(sd.wait_for(0.01));
  kill(getpid(), SIGTERM);
  EXPECT_TRUE(sd.wait_for(2.0));
  EXPECT_EQ(sd.signal(), SIGTERM);
}

// OpenBLAS's pthreads build starts its workers before main(), with SIGINT/SIGTERM not
// blocked. A signal the kernel hands to such a thread must still be a clean stop.
TEST(Shutdown, GivenThreadStartedBeforeWhenItReceivesSigtermThenCleanStopNotDeath) {
  std::atomic<bool> release{false};
  std::thread early([&] {
    while (!release.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  {
    Shutdown sd;
    ASSERT_EQ(pthread_kill(early.native_handle(), SIGTERM), 0);  // to that thread alone
    EXPECT_TRUE(sd.wait_for(2.0));
    EXPECT_EQ(sd.signal(), SIGTERM);
  }
  release.store(true);
  early.join();
}

TEST(Shutdown, GivenClosedPipeWhenWrittenThenEpipeNotSigpipe) {
  Shutdown sd;
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  close(fds[0]);
  const char byte = 1;
  errno = 0;
  EXPECT_EQ(write(fds[1], &byte, 1), -1);
  EXPECT_EQ(errno, EPIPE);
  close(fds[1]);
  EXPECT_FALSE(sd.requested());
}

TEST(Shutdown, GivenSignalBeforeThisOneWasMadeThenNotCountedAgainstIt) {
  {
    Shutdown first;
    kill(getpid(), SIGINT);
    EXPECT_TRUE(first.wait_for(2.0));
  }
  Shutdown second;  // a new life: one signal is again a clean stop
  EXPECT_FALSE(second.wait_for(0.05));
  kill(getpid(), SIGINT);
  EXPECT_TRUE(second.wait_for(2.0));
  EXPECT_EQ(second.signal(), SIGINT);
}

TEST(ShutdownDeathTest, GivenSecondSignalDuringShutdownThenExitsAtOnceWith128PlusSignal) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        Shutdown sd;
        kill(getpid(), SIGINT);
        if (!sd.wait_for(2.0)) _exit(3);  // the first is a clean stop
        kill(getpid(), SIGINT);           // the second ends the process
        std::this_thread::sleep_for(std::chrono::seconds(5));
        _exit(4);
      },
      testing::ExitedWithCode(128 + SIGINT), "second signal");
}

// exit_at_signal(3) (vlrr mission run: the first Ctrl-C lands, the second kills): the second
// signal is counted, not fatal; the third ends the process.
TEST(ShutdownDeathTest, GivenExitAtThirdSignalThenTheSecondIsCountedAndTheThirdExits) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        Shutdown sd;
        sd.exit_at_signal(3);
        kill(getpid(), SIGINT);
        if (!sd.wait_for(2.0)) _exit(3);
        kill(getpid(), SIGINT);
        for (int i = 0; i < 200 && sd.signals() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        if (sd.signals() != 2) _exit(5);
        kill(getpid(), SIGINT);  // the third ends the process
        std::this_thread::sleep_for(std::chrono::seconds(5));
        _exit(4);
      },
      testing::ExitedWithCode(128 + SIGINT), "third signal");
}

TEST(Shutdown, GivenStopFromAnotherThreadThenWaitReturns) {
  Shutdown sd;
  std::thread t([&] { sd.stop(); });
  sd.wait();
  t.join();
  EXPECT_TRUE(sd.requested());
  EXPECT_EQ(sd.signal(), 0);
}

TEST(RateLimiter, GivenBurstThenOnePerPeriodWithSuppressedCount) {
  RateLimiter r(1.0);
  uint64_t held = 99;
  EXPECT_TRUE(r.allow(0, &held));
  EXPECT_EQ(held, 0u);
  EXPECT_FALSE(r.allow(100'000'000));
  EXPECT_FALSE(r.allow(900'000'000));
  EXPECT_TRUE(r.allow(1'000'000'000, &held));
  EXPECT_EQ(held, 2u);
}

TEST(Clock, GivenManualClockThenMovesOnlyWhenTold) {
  ManualClock c(5);
  EXPECT_EQ(c.now_ns(), 5);
  c.advance_ns(10);
  EXPECT_EQ(c.now_ns(), 15);
  SystemClock s;
  EXPECT_GT(s.now_ns(), 1'600'000'000'000'000'000LL);
}

}  // namespace
}  // namespace vlrr
