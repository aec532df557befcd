// Real-time scheduling of a participant's threads (--realtime-priority) and the planner's
// step down from it. Run on a thread of its own, so the test process is left as it was.
#include "participants/lib/base/process.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include <string>
#include <thread>

namespace vlrr {
namespace {

struct Sched {
  int policy = -1;
  int priority = -1;
};
Sched sched_now() {
  Sched s;
  s.policy = sched_getscheduler(0);
  sched_param p{};
  if (sched_getparam(0, &p) == 0) s.priority = p.sched_priority;
  return s;
}

TEST(RealtimePriority, GivenAPriorityOutsideTheRangeThenRefusedNamingIt) {
  std::thread([] {
    EXPECT_NE(set_realtime_priority(0).find("outside 1..98"), std::string::npos);
    EXPECT_NE(set_realtime_priority(99).find("outside 1..98"), std::string::npos);
    EXPECT_EQ(sched_now().policy, SCHED_OTHER) << "nothing changed";
  }).join();
}

// Root (or CAP_SYS_NICE): SCHED_FIFO at the priority, inherited by a thread started after,
// and a background worker's lower_thread_priority takes it to FIFO 1, not back to the
// ordinary scheduler. Without the permission: refused with the reason, nothing changed.
TEST(RealtimePriority, GivenAPriorityThenFifoInheritedAndAWorkerStepsDownToOne) {
  std::thread([] {
    const std::string why = set_realtime_priority(20);
    if (!why.empty()) {
      EXPECT_EQ(sched_now().policy, SCHED_OTHER) << "refused (" << why << "): nothing changed";
      return;
    }
    EXPECT_EQ(sched_now().policy, SCHED_FIFO);
    EXPECT_EQ(sched_now().priority, 20);
    Sched inherited, worker;
    std::thread([&] {
      inherited = sched_now();
      lower_thread_priority(10);
      worker = sched_now();
    }).join();
    EXPECT_EQ(inherited.policy, SCHED_FIFO);
    EXPECT_EQ(inherited.priority, 20);
    EXPECT_EQ(worker.policy, SCHED_FIFO) << "a worker of a real-time loop stays above the ordinary load";
    EXPECT_EQ(worker.priority, 1) << "... and below every control loop";
  }).join();
}

TEST(RealtimePriority, GivenAnOrdinaryThreadWhenLoweredThenItsNiceRises) {
  std::thread([] {
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    errno = 0;
    const int before = getpriority(PRIO_PROCESS, tid);
    ASSERT_EQ(errno, 0);
    lower_thread_priority(5);
    EXPECT_EQ(getpriority(PRIO_PROCESS, tid), std::min(19, before + 5));
    EXPECT_EQ(sched_now().policy, SCHED_OTHER);
  }).join();
}

}  // namespace
}  // namespace vlrr
