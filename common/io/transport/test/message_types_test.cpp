// The message-type table (topics.hpp, HVT_MESSAGE_TYPES) and what expands it: the enum, the
// topics, the type traits and every backend. A row the backends cannot create, or a sample that
// does not come back, fails here for the vendor that lacks it.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "hvt/transport/typed.hpp"

namespace hvt::transport {
namespace {

#define HVT_TRAITS_MATCH(N, T_, Q_)                                           \
  static_assert(MessageTraits<core::N##Msg>::kType == MessageType::k##N, #N); \
  static_assert(k##N##Topic.type == MessageType::k##N, #N);
HVT_MESSAGE_TYPES(HVT_TRAITS_MATCH)
#undef HVT_TRAITS_MATCH

// launch-scripts/security-setup lists the topics other than HapticState by name (its grants
// restrict HapticState to the user's own partitions): a new row of the table must be there too,
// or a secure node could not publish it.
TEST(MessageTypes, SecuritySetupGrantsEveryOtherTopic) {
  std::ifstream f(HVT_SECURITY_SETUP);
  ASSERT_TRUE(f) << HVT_SECURITY_SETUP;
  std::string script((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto line = script.find("for t in hvt_");
  ASSERT_NE(line, std::string::npos) << "the other-topics loop of security-setup";
  const std::string list = script.substr(line, script.find(';', line) - line) + " ";
  for (const TopicSpec& t : kAllTopics) {
    const bool listed = list.find(std::string(" ") + t.name + " ") != std::string::npos;
    EXPECT_EQ(listed, t.type != MessageType::kHapticState) << t.name << " in: " << list;
  }
}

TEST(MessageTypes, EveryRowHasOneEnumValueOneTopicAndItsName) {
  ASSERT_EQ(std::size(kAllTopics), kMessageTypeCount);
  std::set<std::string> topics, names;
  for (std::size_t i = 0; i < kMessageTypeCount; ++i) {
    const TopicSpec& t = kAllTopics[i];
    EXPECT_EQ(static_cast<std::size_t>(t.type), i) << t.name;
    EXPECT_TRUE(topics.insert(t.name).second) << "topic name twice: " << t.name;
    EXPECT_TRUE(names.insert(MessageTypeName(t.type)).second) << MessageTypeName(t.type);
    EXPECT_STRNE(MessageTypeName(t.type), "?");
    EXPECT_EQ(std::string(t.name).rfind("hvt_", 0), 0u) << t.name;
  }
  EXPECT_STREQ(MessageTypeName(MessageType::kHapticState), "HapticState");
  EXPECT_STREQ(MessageTypeName(static_cast<MessageType>(kMessageTypeCount)), "?");
  EXPECT_EQ(kHapticStateTopic.qos, QosProfile::kState);
  EXPECT_EQ(kTrainingCommandTopic.qos, QosProfile::kCommand);
}

// Writes a sample of type T from one participant until the other's reader has it (a second
// participant: Cyclone's state readers ignore their own participant's writers).
template <class T>
bool RoundTrips(Participant& from, Participant& to, const TopicSpec& topic) {
  Writer<T> writer(from, topic);
  QueueReader<T> reader(to, topic);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  int refused = 0;  // a write the vendor refuses is retried, and reported if none came back
  while (std::chrono::steady_clock::now() < until) {
    if (!writer.Write(T{})) ++refused;
    if (reader.Pop(std::chrono::milliseconds(20))) return true;
  }
  ADD_FAILURE() << topic.name << ": no sample came back; " << refused << " writes refused";
  return false;
}

class EveryVendor : public ::testing::TestWithParam<Vendor> {};

TEST_P(EveryVendor, CreatesAWriterAndAReaderOfEveryRowAndASampleComesBack) {
  TransportConfig c;
  c.vendor = GetParam();
  c.domain_id = 231 + static_cast<int>(GetParam());
  c.participant_name = "message_types_test";
  auto from = CreateParticipant(c);
  c.participant_name = "message_types_test_reader";
  auto to = CreateParticipant(c);
#define HVT_ROUND_TRIP(N, T_, Q_)                                \
  EXPECT_TRUE(RoundTrips<core::N##Msg>(*from, *to, k##N##Topic)) \
      << #N << " on " << VendorName(c.vendor);
  HVT_MESSAGE_TYPES(HVT_ROUND_TRIP)
#undef HVT_ROUND_TRIP
}

INSTANTIATE_TEST_SUITE_P(Vendors, EveryVendor,
                         ::testing::Values(Vendor::kFastDds, Vendor::kCycloneDds,
                                           Vendor::kInProcess),
                         [](const auto& info) { return std::string(VendorName(info.param)); });

}  // namespace
}  // namespace hvt::transport
