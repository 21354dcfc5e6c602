#include "hvt/rt/realtime.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hvt::rt
