#include "hvt/haptics/peer_validation.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace hvt::haptics {
namespace {

core::HapticStateMsg Good() {
  core::HapticStateMsg m;
  m.sequence_number = 10;
  m.position = {0.1, 0.2, 0.3};
  m.measured_force = {1, 2, 3};
  return m;
}

TEST(ValidateHapticState, AcceptsAPlausibleSample) {
  EXPECT_EQ(ValidateHapticState(Good(), {}, 9), Rejection::kAccepted);
  EXPECT_EQ(ValidateHapticState(Good(), {}, 0), Rejection::kAccepted);
}

TEST(ValidateHapticState, RejectsNaNAndInfAnywhere) {
  auto m = Good();
  m.position[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kNonFinite);
  m = Good();
  m.commanded_force[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kNonFinite);
  m = Good();
  m.orientation[0] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kNonFinite);
}

TEST(ValidateHapticState, RejectsForceBeyondDeviceLimit) {
  auto m = Good();
  m.measured_force = {0, 0, 171};
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kForceLimit);
}

TEST(ValidateHapticState, RejectsPositionOutsideWorkspace) {
  auto m = Good();
  m.position = {0, 0.61, 0};
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kWorkspace);
}

TEST(ValidateHapticState, RejectsSequenceGoingBackwardsOrRepeating) {
  EXPECT_EQ(ValidateHapticState(Good(), {}, 11), Rejection::kSequenceBackwards);
  EXPECT_EQ(ValidateHapticState(Good(), {}, 10), Rejection::kSequenceBackwards);
}

TEST(ValidateHapticState, RejectsNonUnitQuaternionAndExcessiveVelocity) {
  auto m = Good();
  m.orientation = {2, 0, 0, 0};
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kBadQuaternion);
  m = Good();
  m.linear_velocity = {5, 0, 0};
  EXPECT_EQ(ValidateHapticState(m, {}, 0), Rejection::kVelocityLimit);
}

}  // namespace
}  // namespace hvt::haptics
