#include "hvt/haptics/peer_tracker.hpp"

#include <gtest/gtest.h>

namespace hvt::haptics {
namespace {

constexpr int64_t kMs = 1'000'000;

core::HapticStateMsg Sample(uint64_t incarnation, uint64_t seq) {
  core::HapticStateMsg m;
  m.user_id = core::UserId("trainer");
  m.incarnation = incarnation;
  m.sequence_number = seq;
  return m;
}

TEST(PeerTracker, AcceptsInOrderSamplesAndCountsGaps) {
  PeerTracker t;
  device::DeviceLimits lim;
  EXPECT_EQ(t.Check(Sample(7, 1), lim, 1 * kMs), Rejection::kAccepted);
  EXPECT_EQ(t.Check(Sample(7, 2), lim, 2 * kMs), Rejection::kAccepted);
  EXPECT_EQ(t.Check(Sample(7, 5), lim, 3 * kMs), Rejection::kAccepted);
  EXPECT_EQ(t.lost(), 2u);
  EXPECT_EQ(t.Check(Sample(7, 5), lim, 4 * kMs), Rejection::kSequenceBackwards);
  EXPECT_EQ(t.current(), 7u);
  EXPECT_EQ(t.restarts(), 0u);
}

TEST(PeerTracker, ARestartedPeerIsAcceptedAtOnceWithItsOwnSequence) {
  PeerTracker t;
  device::DeviceLimits lim;
  for (uint64_t s = 1; s <= 3600; ++s) {
    ASSERT_EQ(t.Check(Sample(1, s), lim, static_cast<int64_t>(s) * kMs), Rejection::kAccepted);
  }
  // The old node died at 3.6 s; the new one starts 200 ms later from sequence 1.
  EXPECT_EQ(t.Check(Sample(2, 1), lim, 3800 * kMs), Rejection::kAccepted);
  EXPECT_EQ(t.Check(Sample(2, 2), lim, 3801 * kMs), Rejection::kAccepted);
  EXPECT_EQ(t.current(), 2u);
  EXPECT_EQ(t.restarts(), 1u);
  EXPECT_FALSE(t.duplicate());
}

TEST(PeerTracker, TwoLiveIncarnationsAreADuplicateAndNeitherIsAccepted) {
  PeerTracker t;
  device::DeviceLimits lim;
  EXPECT_EQ(t.Check(Sample(1, 1), lim, 0), Rejection::kAccepted);
  EXPECT_EQ(t.Check(Sample(2, 1), lim, 1 * kMs), Rejection::kDuplicateUser);
  EXPECT_EQ(t.Check(Sample(1, 2), lim, 2 * kMs), Rejection::kDuplicateUser);
  EXPECT_EQ(t.Check(Sample(2, 2), lim, 3 * kMs), Rejection::kDuplicateUser);
  EXPECT_TRUE(t.duplicate());
  EXPECT_EQ(t.duplicates_detected(), 1u);
  // One of them stops: after the hold time the survivor is accepted again.
  int64_t now = 3 * kMs;
  Rejection last = Rejection::kDuplicateUser;
  uint64_t seq = 2;
  while (now < 2000 * kMs && last != Rejection::kAccepted) {
    now += kMs;
    last = t.Check(Sample(2, ++seq), lim, now);
  }
  EXPECT_EQ(last, Rejection::kAccepted);
  EXPECT_GE(now, 3 * kMs + PeerTrackerConfig{}.duplicate_hold_ns);
  EXPECT_FALSE(t.duplicate());
  EXPECT_EQ(t.current(), 2u);
}

TEST(PeerTracker, InvalidSamplesAreStillRejectedByValidation) {
  PeerTracker t;
  device::DeviceLimits lim;
  core::HapticStateMsg m = Sample(3, 1);
  m.measured_force = {1e6, 0, 0};
  EXPECT_EQ(t.Check(m, lim, 0), Rejection::kForceLimit);
  EXPECT_EQ(t.current(), 0u);  // nothing accepted yet
}

}  // namespace
}  // namespace hvt::haptics
