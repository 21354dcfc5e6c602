#include "hvt/scenes/drilling.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

// A device that follows the scene exactly: p += v_d·dt in admittance.
struct DrillRig {
  explicit DrillRig(DrillingConfig c = {}) : scene(c, DeviceLimits{}) {
    in.contact_valid = true;
    in.contact.in_contact = true;
    in.contact.axis_W = Eigen::Vector3d::UnitZ();
    in.contact.depth_m = 0.0;
  }
  SceneOutput Tick(const Eigen::Vector3d& f_W) {
    in.self.f_meas_W = f_W;
    scene.Update(in, out);
    in.t_s += in.dt_s;
    if (out.causality == Causality::kAdmittance) {
      in.self.p_W += out.v_d_W * in.dt_s;
      in.self.v_W = out.v_d_W;
    }
    return out;
  }
  DrillingScene scene;
  SceneInput in;
  SceneOutput out;
};

TEST(Drilling, FortyTwoNewtonsGiveOneCentimetrePerSecond) {
  DrillingScene scene({}, DeviceLimits{});
  EXPECT_NEAR(scene.FeedVelocity(42.0), 0.010, 0.010 * 0.01);  // eq. 2.23, ±1 %
  DrillRig rig;
  const SceneOutput out = rig.Tick(Eigen::Vector3d(0, 0, 42.0));
  EXPECT_EQ(out.causality, Causality::kAdmittance);
  EXPECT_NEAR(out.v_d_W.z(), 0.010, 1e-4);
}

TEST(Drilling, FreeSpaceIsImpedanceWithZeroForce) {
  DrillingScene scene({}, DeviceLimits{});
  SceneInput in;
  in.self.f_meas_W = Eigen::Vector3d(5, -3, 20);
  SceneOutput out;
  scene.Update(in, out);
  EXPECT_EQ(out.causality, Causality::kImpedance);
  EXPECT_EQ(out.f_d_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(out.state, kDrillFree);
  EXPECT_FALSE(out.lock_rotation);
  EXPECT_EQ(out.force_indicator, ForceIndicator::kOff);
  EXPECT_EQ(out.cue, AcousticCue::kNone);
}

TEST(Drilling, VelocityFixingBlocksEveryOffAxisDirection) {
  DrillRig rig;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -2).normalized();
  rig.in.contact.axis_W = axis;
  const Eigen::Vector3d f = 40.0 * axis + Eigen::Vector3d(30, -20, 10).cross(axis);
  const SceneOutput out = rig.Tick(f);
  EXPECT_TRUE(out.lock_rotation);
  const Eigen::Vector3d off_axis = out.v_d_W - out.v_d_W.dot(axis) * axis;
  EXPECT_LT(off_axis.norm(), 1e-15);
  EXPECT_NEAR(out.v_d_W.dot(axis), 5.67e-6 * 40.0 * 40.0, 1e-12);
  // Pure off-axis force: no motion at all.
  const SceneOutput side = rig.Tick(Eigen::Vector3d(30, -20, 10).cross(axis));
  EXPECT_LT(side.v_d_W.norm(), 1e-15);
}

TEST(Drilling, PullingRetracts) {
  DrillRig rig;
  const SceneOutput out = rig.Tick(Eigen::Vector3d(0, 0, -42.0));
  EXPECT_NEAR(out.v_d_W.z(), -0.010, 1e-4);  // sgn f
}

TEST(Drilling, BandIndicatorsAndCues) {
  DrillRig rig;
  struct Case {
    double f;
    ForceIndicator fi;
    AcousticCue cue;
  } cases[] = {{30.0, ForceIndicator::kTooSmall, AcousticCue::kTooSmall},
               {37.0, ForceIndicator::kCorrect, AcousticCue::kDrilling},
               {42.0, ForceIndicator::kCorrect, AcousticCue::kDrilling},
               {44.0, ForceIndicator::kCorrect, AcousticCue::kDrilling},
               {50.0, ForceIndicator::kTooLarge, AcousticCue::kExcessive}};
  for (const auto& c : cases) {
    const SceneOutput out = rig.Tick(Eigen::Vector3d(0, 0, c.f));
    EXPECT_EQ(out.force_indicator, c.fi) << c.f;
    EXPECT_EQ(out.cue, c.cue) << c.f;
    EXPECT_DOUBLE_EQ(out.indicator_force_N, c.f);
  }
}

TEST(Drilling, EnhancementsCanBeSwitchedOff) {
  DrillingConfig c;
  c.visual_force_indicator = c.acoustic_cue = c.motion_indicators = c.end_position_warning = false;
  DrillRig rig(c);
  const SceneOutput out = rig.Tick(Eigen::Vector3d(0, 0, 50.0));
  EXPECT_EQ(out.force_indicator, ForceIndicator::kOff);
  EXPECT_EQ(out.cue, AcousticCue::kNone);
  EXPECT_EQ(out.indicator_velocity_mps, 0.0);
}

TEST(Drilling, HapticEnhancementStopsOutsideTheBand) {  // eq. 4.1
  DrillingConfig c;
  c.haptic_enhancement = true;
  DrillRig rig(c);
  EXPECT_EQ(rig.Tick(Eigen::Vector3d(0, 0, 30.0)).v_d_W.norm(), 0.0);
  EXPECT_EQ(rig.Tick(Eigen::Vector3d(0, 0, 50.0)).v_d_W.norm(), 0.0);
  EXPECT_NEAR(rig.Tick(Eigen::Vector3d(0, 0, 40.0)).v_d_W.z(), 5.67e-6 * 1600.0, 1e-12);
}

TEST(Drilling, EventsAlongACorrectTrial) {
  DrillRig rig;
  uint32_t all = 0;
  int collisions = 0, drill_starts = 0, end_points = 0;
  double depth_at_end = -1.0;
  bool warned_before_end = false;
  for (int k = 0; k < 4900 && depth_at_end < 0.0; ++k) {  // 42 N ⇒ 1 cm/s ⇒ ≈ 4.8 s to 4.8 cm
    const SceneOutput out = rig.Tick(Eigen::Vector3d(0, 0, 42.0));
    all |= out.events;
    collisions += (out.events & kEventCollision) ? 1 : 0;
    drill_starts += (out.events & kEventDrillStart) ? 1 : 0;
    if (out.end_position_warning && !(out.events & kEventEndPoint)) warned_before_end = true;
    if (out.events & kEventEndPoint) {
      ++end_points;
      depth_at_end = out.progress_m;
      EXPECT_EQ(out.state, kDrillEndPoint);
    }
  }
  EXPECT_EQ(collisions, 1);
  EXPECT_EQ(drill_starts, 1);
  EXPECT_EQ(end_points, 1);
  EXPECT_TRUE(warned_before_end);
  EXPECT_NEAR(depth_at_end, 0.048, 2e-5);  // 5.0 cm − 2 mm window
  EXPECT_FALSE(all & kEventOvershoot);
  EXPECT_FALSE(all & kEventTimeLimit);
}

TEST(Drilling, OvershootPastTheWindowFailsTheTrial) {
  DrillRig rig;
  int overshoots = 0;
  double depth = 0.0;
  for (int k = 0; k < 5600; ++k) {
    const SceneOutput out = rig.Tick(Eigen::Vector3d(0, 0, 42.0));
    if (out.events & kEventOvershoot) {
      ++overshoots;
      depth = out.progress_m;
    }
  }
  EXPECT_EQ(overshoots, 1);
  EXPECT_GT(depth, 0.052);
  EXPECT_LT(depth, 0.052 + 2e-5);
  EXPECT_EQ(rig.out.state, kDrillOvershoot);
}

TEST(Drilling, StopAtEndPointPreventsOvershoot) {
  DrillingConfig c;
  c.stop_at_end_point = true;
  DrillRig rig(c);
  uint32_t all = 0;
  for (int k = 0; k < 8000; ++k) all |= rig.Tick(Eigen::Vector3d(0, 0, 44.0)).events;
  EXPECT_TRUE(all & kEventEndPoint);
  EXPECT_FALSE(all & kEventOvershoot);
}

TEST(Drilling, TimeLimitRaisedOnce) {
  DrillingConfig c;
  c.time_limit_s = 0.5;
  DrillRig rig(c);
  int n = 0;
  for (int k = 0; k < 1000; ++k)
    n += (rig.Tick(Eigen::Vector3d(0, 0, 10.0)).events & kEventTimeLimit) ? 1 : 0;
  EXPECT_EQ(n, 1);
}

TEST(Drilling, RetractingOutOfTheHoleReturnsToFreeSpace) {
  DrillRig rig;
  for (int k = 0; k < 500; ++k) rig.Tick(Eigen::Vector3d(0, 0, 42.0));  // ≈ 5 mm deep
  EXPECT_EQ(rig.out.state, kDrillDrilling);
  int k = 0;
  while (rig.out.state != kDrillFree && k++ < 100000) rig.Tick(Eigen::Vector3d(0, 0, -80.0));
  EXPECT_EQ(rig.out.state, kDrillFree);
  EXPECT_EQ(rig.out.causality, Causality::kImpedance);
  // The stale Contact still says in_contact: no re-collision until contact was lost once.
  EXPECT_EQ(rig.Tick(Eigen::Vector3d::Zero()).state, kDrillFree);
  rig.in.contact.in_contact = false;
  rig.Tick(Eigen::Vector3d::Zero());
  rig.in.contact.in_contact = true;
  EXPECT_TRUE(rig.Tick(Eigen::Vector3d::Zero()).events & kEventCollision);
}

TEST(Drilling, ResetStartsANewTrial) {
  DrillRig rig;
  for (int k = 0; k < 100; ++k) rig.Tick(Eigen::Vector3d(0, 0, 42.0));
  rig.scene.Reset();
  rig.in.t_s = 0.0;
  EXPECT_TRUE(rig.Tick(Eigen::Vector3d(0, 0, 42.0)).events & kEventCollision);
}

TEST(Drilling, RejectsBandWithMinAboveMax) {
  try {
    ParseDrillingConfig({{"f_min_N", 50.0}, {"f_max_N", 40.0}}, "bd.json");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bd.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("f_min_N"), std::string::npos);
  }
}

}  // namespace
}  // namespace hvt::scenes
