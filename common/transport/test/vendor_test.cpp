// The vendor's names and its code in HapticState.vendor.
#include <gtest/gtest.h>

#include "hvt/core/error.hpp"
#include "hvt/transport/transport.hpp"

namespace hvt::transport {
namespace {

TEST(Vendor, EveryVendorRoundTripsThroughItsNameAndItsWireCode) {
  for (const Vendor v : {Vendor::kFastDds, Vendor::kCycloneDds, Vendor::kInProcess}) {
    EXPECT_EQ(ParseVendor(VendorName(v)), v);
    EXPECT_STREQ(WireVendorName(WireVendor(v)), VendorName(v));
  }
  EXPECT_EQ(WireVendor(Vendor::kFastDds), 1);
  EXPECT_EQ(WireVendor(Vendor::kCycloneDds), 2);
  EXPECT_EQ(WireVendor(Vendor::kInProcess), 3);
  // 0 is a publisher that did not say (an older build); anything else is unknown too.
  EXPECT_STREQ(WireVendorName(0), "unknown");
  EXPECT_STREQ(WireVendorName(4), "unknown");
  EXPECT_STREQ(WireVendorName(255), "unknown");
}

TEST(Vendor, AnUnknownNameIsRefusedWithTheAcceptedOnes) {
  try {
    ParseVendor("opendds");
    FAIL() << "accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cyclonedds"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hvt::transport
