// The dashboard's JSON with any bytes in the DDS strings it shows (issue 20): HapticState,
// TrialEvent and TrialResult user names arrive over the in-process bus, /api/state and the
// live frame stay valid JSON, invalid names are shown escaped and flagged.
#include "console_web.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "hvt/transport/topics.hpp"
#include "hvt/transport/transport.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::console {
namespace {

std::unique_ptr<transport::Participant> InProcess(const std::string& name) {
  transport::TransportConfig c;
  c.vendor = transport::Vendor::kInProcess;
  c.participant_name = name;
  return transport::CreateParticipant(c);
}

template <std::size_t N>
void Raw(std::array<char, N>& a, const std::string& bytes) {
  a.fill(0);
  std::memcpy(a.data(), bytes.data(), std::min(bytes.size(), N));
}

bool Ascii(const std::string& s) {
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) return false;
    if (c == '<' || c == '>' || c == '"' || c == '&') return false;
  }
  return true;
}

TEST(ConsoleWeb, AnyBytesInADdsUserNameKeepTheStateJsonValidAndFlagged) {
  auto console_p = InProcess("console");
  auto node_p = InProcess("node");
  std::ostringstream out;
  ConsoleApp app(ConsoleConfig{}, *console_p, out);
  web::ServerConfig sc;
  sc.token = "t0k";
  web::Server server(sc);
  ConsoleWeb page(WebConfig{}, app, server);
  transport::EndpointOptions o;
  o.partitions = {transport::StatePartition("student")};
  transport::Writer<core::HapticStateMsg> states(*node_p, transport::kHapticStateTopic, o);
  transport::Writer<core::TrialEventMsg> events(*node_p, transport::kTrialEventTopic);
  transport::Writer<core::TrialResultMsg> results(*node_p, transport::kTrialResultTopic);
  const std::vector<std::string> names = {
      "student",    "\xff\xfe", "a\"b<script>x</script>", std::string(64, '\x80'),
      "ok\xc3\x28", "tab\there"};
  uint32_t id = 0;
  for (const std::string& n : names) {
    core::HapticStateMsg m{};
    m.user_id = ++id;
    Raw(m.user_name, n);
    m.sequence_number = 1;
    ASSERT_TRUE(states.Write(m));
    core::TrialEventMsg e{};
    e.sequence_number = id;
    Raw(e.user_name, n);
    ASSERT_TRUE(events.Write(e));
    core::TrialResultMsg r{};
    r.sequence_number = id;
    r.trial = id;
    Raw(r.user_name, n);
    ASSERT_TRUE(results.Write(r));
  }
  nlohmann::json j;
  for (int i = 0; i < 500; ++i) {
    j = nlohmann::json::parse(page.StateJson());  // throws (fails the test) if not JSON
    if (j["users"].size() == names.size() && j["events"].size() == names.size() &&
        j["results"].size() == names.size()) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(j["users"].size(), names.size()) << j.dump();
  ASSERT_EQ(j["events"].size(), names.size());
  ASSERT_EQ(j["results"].size(), names.size());
  int valid = 0;
  for (const auto& u : j["users"]) {
    const std::string shown = u["name"];
    EXPECT_TRUE(Ascii(shown)) << shown;
    valid += u["name_valid"].get<bool>();
    if (u["name_valid"]) {
      EXPECT_EQ(shown, "student");
    }
  }
  EXPECT_EQ(valid, 1) << "only 'student' is a valid name";
  for (const char* list : {"events", "results"}) {
    for (const auto& e : j[list]) EXPECT_TRUE(Ascii(e["user"])) << e.dump();
  }
  // The live frame of a sample with such a name is JSON too.
  core::HapticStateMsg m{};
  Raw(m.user_name, "\xff\"\\\n");
  const std::string frame = SampleFrame(m, 1, 0);
  const auto f = nlohmann::json::parse(frame);
  EXPECT_EQ(f["u"], "\\xff\\x22\\x5c\\x0a");
}

}  // namespace
}  // namespace hvt::console
