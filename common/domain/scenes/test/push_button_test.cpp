#include "hvt/scenes/push_button.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

PushButtonScene Button(int b) {
  PushButtonConfig c;
  c.button = b;
  return PushButtonScene(c, DeviceLimits{});
}

double F(const PushButtonScene& s, double x, double xdot = 0.0, uint32_t* layer = nullptr) {
  return s.Force(x, xdot, layer, nullptr);
}

TEST(PushButton, Button1MatchesTable25) {
  const PushButtonScene b = Button(1);
  uint32_t layer = 99;
  EXPECT_DOUBLE_EQ(F(b, 0.02, 0.0, &layer), 0.0);
  EXPECT_EQ(layer, 0u);
  EXPECT_NEAR(F(b, 0.055, 0.0, &layer), 7.5, 1e-9);
  EXPECT_EQ(layer, 1u);
  EXPECT_NEAR(F(b, 0.07), 15.0, 1e-9);  // 500·0.03 at 7 cm, at rest
  EXPECT_NEAR(F(b, 0.085, 0.0, &layer), 30.0, 1e-9);
  EXPECT_EQ(layer, 2u);
  EXPECT_NEAR(F(b, 0.10), 45.0, 1e-9);  // 15 + 1000·0.03 at 10 cm
  EXPECT_NEAR(F(b, 0.101, 0.0, &layer), 45.0 + 50.0, 1e-9);
  EXPECT_EQ(layer, 3u);
  // Damping of the active layer only (blocking mechanism): 50 Ns/m in 1, 100 Ns/m in 2.
  EXPECT_NEAR(F(b, 0.05, 0.1), 5.0 + 5.0, 1e-9);
  EXPECT_NEAR(F(b, 0.08, 0.1), 15.0 + 10.0 + 10.0, 1e-9);
}

TEST(PushButton, Button2IsTheReverseProfile) {
  const PushButtonScene b = Button(2);
  EXPECT_NEAR(F(b, 0.055), 15.0, 1e-9);  // 1000·0.015
  EXPECT_NEAR(F(b, 0.07), 30.0, 1e-9);   // hard layer first
  EXPECT_NEAR(F(b, 0.085), 37.5, 1e-9);  // 30 + 500·0.015
  EXPECT_NEAR(F(b, 0.10), 45.0, 1e-9);   // same total at the wall
  EXPECT_NEAR(F(b, 0.05, 0.1), 10.0 + 10.0, 1e-9);
  EXPECT_NEAR(F(b, 0.08, 0.1), 30.0 + 5.0 + 5.0, 1e-9);
}

TEST(PushButton, Button3HasOneLayer) {
  const PushButtonScene b = Button(3);
  uint32_t layer = 0;
  EXPECT_NEAR(F(b, 0.07, 0.0, &layer), 22.5, 1e-9);
  EXPECT_EQ(layer, 1u);
  EXPECT_NEAR(F(b, 0.10), 45.0, 1e-9);
  EXPECT_NEAR(F(b, 0.05, 0.1), 7.5 + 7.5, 1e-9);
  F(b, 0.105, 0.0, &layer);
  EXPECT_EQ(layer, 3u);
}

TEST(PushButton, ForceOpposesThePushAlongTheConfiguredAxis) {
  PushButtonScene b = Button(1);
  SceneInput in;
  in.self.p_W = Eigen::Vector3d(0, 0, -0.07);  // default push direction −z
  SceneOutput out;
  b.Update(in, out);
  EXPECT_EQ(out.causality, Causality::kImpedance);
  EXPECT_NEAR(out.f_d_W.z(), 15.0, 1e-9);
  EXPECT_NEAR(out.stored_energy_J, 0.5 * 500 * 0.03 * 0.03, 1e-12);

  PushButtonConfig c;
  c.push_dir_W = Eigen::Vector3d::UnitX();
  c.origin_W = Eigen::Vector3d(0.1, 0, 0);
  PushButtonScene bx(c, DeviceLimits{});
  in.self.p_W = Eigen::Vector3d(0.2, 0.3, 0.0);
  bx.Update(in, out);
  EXPECT_NEAR(out.f_d_W.x(), -45.0, 1e-9);
  EXPECT_NEAR(out.f_d_W.y(), 0.0, 1e-12);
}

TEST(PushButton, MasslessButtonNeverPulls) {
  const PushButtonScene b = Button(1);
  EXPECT_DOUBLE_EQ(F(b, 0.05, -1.0), 0.0);
}

TEST(PushButton, LayerChangeEventsWhilePushingThrough) {
  PushButtonScene b = Button(1);
  SceneInput in;
  SceneOutput out;
  int changes = 0;
  uint32_t last = 0;
  for (int k = 0; k <= 1200; ++k) {
    in.self.p_W = Eigen::Vector3d(0, 0, -1e-4 * k);  // 0 → 12 cm
    b.Update(in, out);
    if (out.events & kEventLayerChange) {
      ++changes;
      EXPECT_EQ(out.state, last + 1);
    }
    last = out.state;
  }
  EXPECT_EQ(changes, 3);
  EXPECT_EQ(out.state, 3u);
}

TEST(PushButton, ColgateRefusesTheWallOnABackdrivableDevice) {
  DeviceLimits phantom;
  phantom.b_md_Nspm = 5.0;
  try {
    PushButtonScene b(PushButtonConfig{}, phantom, "buttons.json");
    FAIL();
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("buttons.json"), std::string::npos) << m;
    EXPECT_NE(m.find("k_wall_Npm"), std::string::npos) << m;
    EXPECT_NE(m.find("d_wall_Nspm"), std::string::npos) << m;
  }
}

TEST(PushButton, RejectsLayersOutOfOrder) {
  EXPECT_THROW(ParsePushButtonConfig({{"layer1_end_m", 0.03}}), core::InputError);
  EXPECT_THROW(ParsePushButtonConfig({{"button", 4}}), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes
