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

// Found by the DDS-sample fuzzer: a Contact with NaN depth (or any garbage) reached the
// drilling scene unchecked and made its published state non-finite.
core::ContactMsg GoodContact() {
  core::ContactMsg c;
  c.in_contact = true;
  c.object_id = 1;
  c.entry_point = {0.0, 0.0, 0.02};
  c.normal = {0.0, 0.0, -1.0};
  c.axis = {0.0, 0.0, 1.0};
  c.depth = 0.01;
  return c;
}

TEST(IsValidContact, AcceptsWhatVrServerSends) {
  EXPECT_TRUE(IsValidContact(GoodContact()));
  EXPECT_TRUE(IsValidContact(core::ContactMsg{}));  // free: object 0, +z normal and axis
}

TEST(IsValidContact, RejectsNonFiniteNonUnitAndInconsistentContacts) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto c = GoodContact();
  c.depth = nan;
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.entry_point[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.axis = {0.0, 0.0, 2.0};
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.normal = {0.0, 0.0, 0.0};
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.depth = -0.001;
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.depth = 1e300;
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.entry_point = {1e6, 0.0, 0.0};
  EXPECT_FALSE(IsValidContact(c));
  c = GoodContact();
  c.object_id = 0;
  EXPECT_FALSE(IsValidContact(c));
}

}  // namespace
}  // namespace hvt::haptics
