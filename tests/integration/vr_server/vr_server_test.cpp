// vr_server as a real process: it answers well-formed poses with Contacts, survives a flood
// of malformed HapticStates (NaN, inf, huge values, bad quaternions, sequence going
// backwards) without crashing or answering them, and rejects bad files and flags with exit 2.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "hvt/core/clock.hpp"
#include "hvt/proc/process.hpp"
#include "hvt/transport/typed.hpp"

namespace {

using namespace hvt;

std::string Tmp(const std::string& leaf) {
  static const std::string dir = [] {
    char t[] = "/tmp/hvt_vr_server_test.XXXXXX";
    return std::string(mkdtemp(t));
  }();
  return dir + "/" + leaf;
}

TEST(VrServer, SurvivesMalformedStatesAndAnswersOnlyValidPoses) {
  const int domain = 210 + getpid() % 20;
  // Runs until SIGTERM: the test sends a fixed number of poses after discovery, however long
  // that takes on a loaded machine, and asserts counts, never times.
  // --rt as latency_bench runs it: the receive threads that answer poses SCHED_FIFO.
  proc::Child server = proc::Spawn({HVT_VR_SERVER, "--domain", std::to_string(domain), "--duration",
                                    "0", "--stats-json", Tmp("vr.json"), "--rt"},
                                   Tmp("vr.log"));
  transport::TransportConfig tc;
  tc.vendor = transport::Vendor::kCycloneDds;
  tc.domain_id = domain;
  auto part = transport::CreateParticipant(tc);
  transport::EndpointOptions own;
  own.partitions = {transport::StatePartition("fuzz")};  // vr_server reads every user's
  transport::Writer<core::HapticStateMsg> w(*part, transport::kHapticStateTopic, own);
  std::atomic<uint64_t> contacts{0};
  transport::LatestReader<core::ContactMsg> r(*part, transport::kContactTopic,
                                              [&](const core::ContactMsg& c, int64_t) {
                                                if (c.user_id == core::UserId("fuzz")) ++contacts;
                                                return true;
                                              });
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  core::HapticStateMsg m;
  m.user_id = core::UserId("fuzz");
  m.user_name = core::MakeName("fuzz");
  uint64_t seq = 1000;
  uint64_t valid_sent = 0;
  uint64_t refused = 0;  // writes the vendor refused: like best-effort loss below
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((w.MatchedReaders() < 1 || r.MatchedWriters() < 1) &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(w.MatchedReaders(), 1) << "vr_server never matched";
  ASSERT_GE(r.MatchedWriters(), 1) << "vr_server's contact writer never matched";
  constexpr int kPoses = 8000;
  for (int i = 0; i < kPoses; ++i) {
    m.sequence_number = ++seq;
    m.send_time_ns = core::MonotonicNs();
    m.position = {0, 0, 0.01};
    m.orientation = {1, 0, 0, 0};
    switch (i % 8) {
      case 0:
        m.position = {nan, 0, 0};
        break;
      case 1:
        m.position = {0, inf, 0};
        break;
      case 2:
        m.position = {1e300, -1e300, 0};
        break;
      case 3:
        m.orientation = {0, 0, 0, 0};
        break;
      case 4:
        m.orientation = {nan, nan, nan, nan};
        break;
      case 5:
        m.sequence_number = 1;
        break;  // backwards
      default:
        ++valid_sent;
        break;  // a valid pose
    }
    if (!w.Write(m)) ++refused;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // last contacts in flight
  kill(server.pid, SIGTERM);
  ASSERT_EQ(proc::WaitFor(server, 20), 0) << proc::ReadFile(Tmp("vr.log"));
  // Raised, or one line saying why not (a container without CAP_SYS_NICE).
  const std::string log = proc::ReadFile(Tmp("vr.log"));
  EXPECT_TRUE(log.find("threads SCHED_FIFO 70, memory locked") != std::string::npos ||
              log.find("cannot raise") != std::string::npos)
      << log;
  const auto j = nlohmann::json::parse(proc::ReadFile(Tmp("vr.json")));
  const auto& u = j["users"]["fuzz"];
  // 5 of 8 poses are invalid and 1 of 8 goes backwards; matched before the first, so only
  // best-effort loss on loopback (well under half) can reduce the counts.
  EXPECT_GT(u["invalid_poses"].get<uint64_t>(), kPoses * 5 / 8 / 2) << refused << " refused";
  EXPECT_GT(u["out_of_order"].get<uint64_t>(), kPoses / 8 / 2);
  // Each Contact is written inline from the receive thread and its allocations are counted.
  // Not asserted: Cyclone's serdata pool misses at a rate that depends on the load (measured
  // 0.016 to 0.12 per write; Fast DDS 0), see README "Contact round trip".
  EXPECT_GT(j["contact_writes"].get<uint64_t>(), 200u);
  EXPECT_TRUE(j.contains("contact_write_allocations"));
  // Only valid poses are answered.
  EXPECT_GT(contacts.load(), valid_sent / 2);
  EXPECT_LE(contacts.load(), valid_sent);
}

struct Bad {
  const char* name;
  std::vector<std::string> args;
  const char* mention;
};
void PrintTo(const Bad& b, std::ostream* os) { *os << b.name; }
class VrServerUsage : public ::testing::TestWithParam<Bad> {};

TEST_P(VrServerUsage, OneLineAndExitCode2) {
  std::vector<std::string> a = {HVT_VR_SERVER};
  a.insert(a.end(), GetParam().args.begin(), GetParam().args.end());
  proc::Child c = proc::Spawn(a, Tmp("usage.log"));
  EXPECT_EQ(proc::WaitFor(c, 30), 2);
  const std::string out = proc::ReadFile(Tmp("usage.log"));
  EXPECT_NE(out.find(GetParam().mention), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, VrServerUsage,
    ::testing::Values(
        Bad{"MissingMesh", {"--skull", "/nonexistent/skull.stl"}, "/nonexistent/skull.stl"},
        Bad{"MalformedMesh", {"--skull", HVT_TESTDATA "/garbage.stl"}, "garbage.stl"},
        Bad{"NoTriangles", {"--drill", HVT_TESTDATA "/no_triangles.obj"}, "no triangles"},
        Bad{"NaNVertex", {"--skull", HVT_TESTDATA "/nan_vertex.obj"}, "non-finite"},
        Bad{"BadBv", {"--bv", "aabb"}, "obbrss"},
        Bad{"UnknownFlag", {"--frobnicate"}, "--frobnicate"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
