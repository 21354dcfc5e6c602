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

// The subjects security-setup writes (CN=NAME) in the forms the vendors report them.
TEST(SecurityIdentity, TheCnOfASubjectIsTheIdentity) {
  EXPECT_EQ(IdentityOfSubject("/CN=bob"), "bob");  // OpenSSL one-line (Fast DDS dds.cert.sn)
  EXPECT_EQ(IdentityOfSubject("CN=bob"), "bob");   // RFC 2253
  EXPECT_EQ(IdentityOfSubject("/O=hvt/CN=carol/OU=x"), "carol");
  EXPECT_EQ(IdentityOfSubject("CN=carol,O=hvt"), "carol");
  EXPECT_EQ(IdentityOfSubject("O=hvt,CN=vr_server"), "vr_server");
  EXPECT_EQ(IdentityOfSubject(""), "");
  EXPECT_EQ(IdentityOfSubject("/O=hvt"), "");
  EXPECT_EQ(IdentityOfSubject("/CN="), "");
  EXPECT_EQ(IdentityOfSubject("/XCN=bob"), "");
}

TEST(SecurityIdentity, AnIdentityPublishesOnlyAsItsOwnUser) {
  EXPECT_TRUE(MayPublishAs("bob", "bob"));
  EXPECT_FALSE(MayPublishAs("carol", "bob"));
  EXPECT_FALSE(MayPublishAs("bob", "bobby"));
  EXPECT_FALSE(MayPublishAs("", ""));  // an unknown writer publishes as nobody
  EXPECT_FALSE(MayPublishAs("", "bob"));
}

}  // namespace
}  // namespace hvt::transport
