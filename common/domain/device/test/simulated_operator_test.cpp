#include "hvt/device/simulated_operator.hpp"

#include <gtest/gtest.h>

#include "hvt/core/error.hpp"

namespace hvt::device {
namespace {

TEST(ParseOperator, ReadsKeysAndAxis) {
  const OperatorConfig c = ParseOperator("track:to=0.1,speed=0.02,axis=-y");
  EXPECT_EQ(c.kind, OperatorKind::kTrack);
  EXPECT_DOUBLE_EQ(c.to_m, 0.1);
  EXPECT_DOUBLE_EQ(c.speed_mps, 0.02);
  EXPECT_EQ(c.axis, -Eigen::Vector3d::UnitY());
}

TEST(ParseOperator, RejectsUnknownOperatorNamingAccepted) {
  try {
    ParseOperator("dance");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("idle, sine, force, track"), std::string::npos);
  }
}

TEST(ParseOperator, RejectsUnknownKeyAndBadNumber) {
  EXPECT_THROW(ParseOperator("sine:amp=3"), core::InputError);
  EXPECT_THROW(ParseOperator("sine:amplitude=abc"), core::InputError);
  EXPECT_THROW(ParseOperator("sine:amplitude=nan"), core::InputError);
  EXPECT_THROW(ParseOperator("sine:amplitude"), core::InputError);
  EXPECT_THROW(ParseOperator("track:speed=-1"), core::InputError);
  EXPECT_THROW(ParseOperator("force:axis=w"), core::InputError);
}

TEST(SimulatedOperator, ForceRampsToHold) {
  SimulatedOperator op(ParseOperator("force:force=40,ramp=1"));
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  EXPECT_NEAR(op.Force(0.5, z, z, z).z(), 20.0, 1e-12);
  EXPECT_NEAR(op.Force(3.0, z, z, z).z(), 40.0, 1e-12);
}

TEST(SimulatedOperator, TrackPullsTowardsMovingTargetAndStops) {
  SimulatedOperator op(ParseOperator("track:to=0.1,speed=0.02,stiffness=1000,damping=0"));
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  // After 1 s the target is at 2 cm: 1000 N/m · 0.02 m = 20 N towards +z.
  EXPECT_NEAR(op.Force(1.0, z, z, z).z(), 20.0, 1e-9);
  // Long after arrival the target stays at 0.1 m.
  const Eigen::Vector3d at(0, 0, 0.1);
  EXPECT_NEAR(op.Force(100.0, at, z, z).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace hvt::device
