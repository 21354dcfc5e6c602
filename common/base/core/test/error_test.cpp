#include "hvt/core/error.hpp"

#include <gtest/gtest.h>

#include "hvt/core/clock.hpp"

namespace hvt::core {
namespace {

TEST(Demand, ThrowsLogicErrorNamingTheCondition) {
  try {
    HVT_DEMAND(1 + 1 == 3, "arithmetic");
    FAIL() << "HVT_DEMAND did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("1 + 1 == 3"), std::string::npos);
  }
}

TEST(Clock, MonotonicNeverGoesBackwards) {
  int64_t prev = MonotonicNs();
  for (int i = 0; i < 10000; ++i) {
    const int64_t now = MonotonicNs();
    ASSERT_GE(now, prev);
    prev = now;
  }
}

}  // namespace
}  // namespace hvt::core
