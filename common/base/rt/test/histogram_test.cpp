#include "hvt/rt/histogram.hpp"

#include <gtest/gtest.h>

namespace hvt::rt {
namespace {

TEST(Histogram, PercentilesOfUniformValues) {
  Histogram h;
  for (int us = 1; us <= 1000; ++us) h.Record(us * 1000LL);
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(h.PercentileUs(0.5), 500.5, 1.0);
  EXPECT_NEAR(h.PercentileUs(0.99), 990.5, 1.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 1000.0);
  EXPECT_EQ(h.CountAbove(900), 101u);
}

TEST(Histogram, OverflowKeepsExactMax) {
  Histogram h;
  h.Record(5'000'000'000LL);
  h.Record(1000);
  EXPECT_DOUBLE_EQ(h.PercentileUs(1.0), 5'000'000.0);
  EXPECT_EQ(h.CountAbove(Histogram::kMaxUs), 1u);
}

TEST(Histogram, EmptyReportsZero) {
  Histogram h;
  EXPECT_EQ(h.PercentileUs(0.5), 0.0);
}

TEST(Histogram, MergeAddsCounts) {
  Histogram a, b;
  a.Record(1000);
  b.Record(3000);
  a.Merge(b);
  EXPECT_EQ(a.count(), 2u);
  EXPECT_DOUBLE_EQ(a.max_us(), 3.0);
}

}  // namespace
}  // namespace hvt::rt
