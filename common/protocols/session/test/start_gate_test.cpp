#include "hvt/session/start_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hvt/core/error.hpp"

namespace hvt::session {
namespace {

TEST(StartGate, ReadyOnlyAfterRestingOutOfContactForTheRestTime) {
  StartGate g;  // 5 mm/s for 0.2 s
  EXPECT_FALSE(g.ready());
  EXPECT_EQ(g.Why(), "nothing received");
  for (int i = 0; i <= 100; ++i) g.Observe(i * 0.01, 2, 0.0);  // in the bone, still
  EXPECT_FALSE(g.ready());
  EXPECT_NE(g.Why().find("still in contact (scene state 2)"), std::string::npos);
  for (int i = 101; i <= 150; ++i) g.Observe(i * 0.01, 0, 0.009);  // withdrawing, 9 mm/s
  EXPECT_FALSE(g.ready());
  EXPECT_NE(g.Why().find("moving at 9.0 mm/s"), std::string::npos);
  for (int i = 151; i <= 170; ++i) g.Observe(i * 0.01, 0, 0.001);  // 0.19 s at rest
  EXPECT_FALSE(g.ready());
  g.Observe(1.71, 0, 0.001);  // 0.20 s
  EXPECT_TRUE(g.ready());
  EXPECT_EQ(g.Why(), "");
}

TEST(StartGate, AnyMotionOrContactRestartsTheRestTime) {
  StartGate g;
  for (int i = 0; i < 30; ++i) g.Observe(i * 0.01, 0, 0.0);
  ASSERT_TRUE(g.ready());
  g.Observe(0.30, 0, 0.006);
  EXPECT_FALSE(g.ready());
  for (int i = 31; i < 50; ++i) g.Observe(i * 0.01, 0, 0.0);
  EXPECT_FALSE(g.ready());  // 0.18 s since the motion
  g.Observe(0.51, 1, 0.0);
  EXPECT_FALSE(g.ready());
  g.Observe(0.52, 0, std::nan(""));  // a broken sample is not rest
  EXPECT_FALSE(g.ready());
  g.Reset();
  EXPECT_FALSE(g.observed());
  EXPECT_FALSE(g.ready());
}

TEST(StartGate, RefusesNonsenseConfiguration) {
  StartGateConfig c;
  c.max_speed_mps = 0.0;
  EXPECT_THROW(StartGate{c}, core::InputError);
  c = {};
  c.rest_s = -1.0;
  EXPECT_THROW(StartGate{c}, core::InputError);
  c = {};
  c.timeout_s = std::nan("");
  EXPECT_THROW(StartGate{c}, core::InputError);
}

}  // namespace
}  // namespace hvt::session
