#include "hvt/transport/link_shaper.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "hvt/rt/alloc_counter.hpp"

namespace hvt::transport {
namespace {

constexpr int64_t kMs = 1'000'000;

struct Sample {
  uint64_t sequence = 0;
};

LinkShaperConfig Link(double delay_ms, double jitter_ms = 0.0, double loss = 0.0) {
  LinkShaperConfig c;
  c.delay_ms = delay_ms;
  c.jitter_ms = jitter_ms;
  c.loss = loss;
  c.seed = 7;
  return c;
}

TEST(LinkShaper, ZeroDelayReleasesInTheSameTick) {
  LinkShaper<Sample> link(Link(0.0));
  Sample out;
  EXPECT_FALSE(link.Release(0, out));
  EXPECT_TRUE(link.Offer({1}, 5 * kMs));
  ASSERT_TRUE(link.Release(5 * kMs, out));
  EXPECT_EQ(out.sequence, 1u);
  EXPECT_FALSE(link.Release(6 * kMs, out));  // never delivered twice
}

TEST(LinkShaper, DelaysEverySampleByTheConfiguredTime) {
  LinkShaper<Sample> link(Link(25.0));
  Sample out;
  for (int n = 0; n < 200; ++n) {
    const int64_t now = n * kMs;
    link.Offer({static_cast<uint64_t>(n)}, now);
    if (n < 25) {
      EXPECT_FALSE(link.Release(now, out)) << n;
    } else {
      ASSERT_TRUE(link.Release(now, out)) << n;
      EXPECT_EQ(out.sequence, static_cast<uint64_t>(n - 25));
    }
  }
  EXPECT_EQ(link.dropped(), 0u);
  EXPECT_EQ(link.overflowed(), 0u);
}

TEST(LinkShaper, ReleasesOnlyTheNewestDueSample) {
  LinkShaper<Sample> link(Link(10.0));
  for (uint64_t n = 0; n < 5; ++n) link.Offer({n}, static_cast<int64_t>(n) * kMs);
  Sample out;
  ASSERT_TRUE(link.Release(13 * kMs, out));  // samples 0..3 are due
  EXPECT_EQ(out.sequence, 3u);
  EXPECT_EQ(link.superseded(), 3u);
  EXPECT_EQ(link.in_flight(), 1u);
  ASSERT_TRUE(link.Release(14 * kMs, out));
  EXPECT_EQ(out.sequence, 4u);
}

TEST(LinkShaper, JitterNeverDeliversAnOlderSampleAfterANewerOne) {
  LinkShaper<Sample> link(Link(10.0, 8.0));
  Sample out;
  uint64_t last = 0;
  bool any = false;
  for (int n = 0; n < 5000; ++n) {
    const int64_t now = n * kMs;
    link.Offer({static_cast<uint64_t>(n)}, now);
    if (link.Release(now, out)) {
      if (any) {
        EXPECT_GT(out.sequence, last);
      }
      // Age at release is within [delay, delay + jitter] (+ 1 tick of sampling).
      const int64_t age = now - static_cast<int64_t>(out.sequence) * kMs;
      EXPECT_GE(age, 10 * kMs);
      EXPECT_LE(age, 18 * kMs);
      last = out.sequence;
      any = true;
    }
  }
  EXPECT_GT(link.superseded(), 0u);  // jitter does reorder, and the overtaken are dropped
}

TEST(LinkShaper, LossDropsTheConfiguredFractionDeterministically) {
  LinkShaper<Sample> a(Link(0.0, 0.0, 0.1)), b(Link(0.0, 0.0, 0.1));
  int delivered = 0;
  for (int n = 0; n < 100000; ++n) {
    const bool ka = a.Offer({static_cast<uint64_t>(n)}, n * kMs);
    EXPECT_EQ(ka, b.Offer({static_cast<uint64_t>(n)}, n * kMs));  // same seed, same pattern
    Sample out;
    delivered += a.Release(n * kMs, out) ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(a.dropped()) / 1e5, 0.1, 0.005);
  EXPECT_EQ(static_cast<uint64_t>(delivered) + a.dropped(), 100000u);
}

TEST(LinkShaper, LossOfOneDropsEverything) {
  LinkShaper<Sample> link(Link(0.0, 0.0, 1.0));
  Sample out;
  for (int n = 0; n < 1000; ++n) EXPECT_FALSE(link.Offer({1}, n * kMs));
  EXPECT_FALSE(link.Release(1000 * kMs, out));
}

TEST(LinkShaper, ResetEmptiesAndRepeatsTheSequence) {
  LinkShaper<Sample> link(Link(5.0, 0.0, 0.5));
  std::vector<bool> first;
  for (int n = 0; n < 64; ++n) first.push_back(link.Offer({1}, n * kMs));
  link.Reset();
  EXPECT_EQ(link.in_flight(), 0u);
  for (int n = 0; n < 64; ++n) EXPECT_EQ(link.Offer({1}, n * kMs), first[n]) << n;
}

TEST(LinkShaper, FullLinkDropsItsOldestSample) {
  LinkShaperConfig c = Link(0.0);
  c.capacity = 4;
  c.delay_ms = 2.0;  // (2 ms · 1 kHz) + 2 = 4 fits
  LinkShaper<Sample> link(c);
  for (uint64_t n = 0; n < 6; ++n) link.Offer({n}, 0);  // a burst faster than the rate
  EXPECT_EQ(link.overflowed(), 2u);
  EXPECT_EQ(link.in_flight(), 4u);
}

TEST(LinkShaper, OfferAndReleaseNeverAllocate) {
  LinkShaper<Sample> link(Link(50.0, 10.0, 0.1));
  ASSERT_TRUE(rt::AllocCounter::Available());
  const uint64_t before = rt::AllocCounter::ArmedAllocations();
  rt::AllocCounter::ArmThisThread();
  Sample out;
  for (int n = 0; n < 10000; ++n) {
    link.Offer({static_cast<uint64_t>(n)}, n * kMs);
    link.Release(n * kMs, out);
  }
  rt::AllocCounter::DisarmThisThread();
  EXPECT_EQ(rt::AllocCounter::ArmedAllocations() - before, 0u);
}

void ExpectRejected(const LinkShaperConfig& c, const std::string& flag) {
  try {
    LinkShaper<Sample> link(c);
    ADD_FAILURE() << "accepted " << flag;
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(flag), std::string::npos) << e.what();
  }
}

TEST(LinkShaper, RejectsInvalidConfigNamingTheFlag) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ExpectRejected(Link(-1.0), "--link-delay-ms");
  ExpectRejected(Link(nan), "--link-delay-ms");
  ExpectRejected(Link(inf), "--link-delay-ms");
  ExpectRejected(Link(2000.0), "--link-delay-ms");  // beyond the default capacity
  ExpectRejected(Link(0.0, -0.5), "--link-jitter-ms");
  ExpectRejected(Link(0.0, nan), "--link-jitter-ms");
  ExpectRejected(Link(0.0, 0.0, 1.01), "--link-loss");
  ExpectRejected(Link(0.0, 0.0, -0.1), "--link-loss");
  ExpectRejected(Link(0.0, 0.0, nan), "--link-loss");
  EXPECT_NO_THROW(LinkShaper<Sample>(Link(1000.0, 20.0, 1.0)));
}

}  // namespace
}  // namespace hvt::transport
