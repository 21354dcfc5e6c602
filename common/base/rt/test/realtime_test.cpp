#include "hvt/rt/realtime.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "hvt/core/clock.hpp"

namespace hvt::rt {
namespace {

TEST(PeriodicTimer, WakesOnOrAfterEachDeadlineWithoutDrift) {
  PeriodicTimer t(1'000'000);
  const int64_t start = core::MonotonicNs();
  t.Start();
  int64_t last = 0;
  for (int i = 0; i < 50; ++i) last = t.WaitNext();
  // 50 periods plus skipped ones: never earlier than the absolute schedule.
  EXPECT_GE(last - start, 50'000'000 - 1'000'000);
}

TEST(Realtime, DisabledReportsOff) {
  RealtimeOptions o;
  EXPECT_NE(ApplyRealtime(o, "test").find("off"), std::string::npos);
}

// vr_server --rt: its DDS threads SCHED_FIFO, its main thread (which starts the HTTP threads
// afterwards) left under CFS.
TEST(Realtime, RaiseOtherThreadsCanLeaveTheCallerUnderCfs) {
  std::atomic<pid_t> tid{0};
  std::atomic<bool> done{false};
  std::thread other([&] {
    tid = static_cast<pid_t>(syscall(SYS_gettid));
    while (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  while (tid == 0) std::this_thread::yield();
  const int raised = RaiseOtherThreads(10, "test", /*skip_caller=*/true);
  const int other_policy = sched_getscheduler(tid);
  const int own_policy = sched_getscheduler(0);
  done = true;
  other.join();
  if (raised == 0) GTEST_SKIP() << "SCHED_FIFO not permitted here";
  EXPECT_EQ(other_policy, SCHED_FIFO);
  EXPECT_EQ(own_policy, SCHED_OTHER);
}

}  // namespace
}  // namespace hvt::rt
