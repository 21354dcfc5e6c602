// The real-time state writer of each vendor, across processes and vendors: a writer in its own
// user's partition (as the haptic loop makes it) sends to a sink process of the same or the
// other vendor, which decodes every sample and checks it field by field; the sink answers from
// its own partition so that the pair exchanges both ways. In the test process, a reader of the
// peer's partition stands where the loop's peer reader stands: the writer must not match it
// (Fast DDS), and after warm-up a write must allocate nothing.
//
// Run as `realtime_writer_test --sink VENDOR DOMAIN COUNT` it is the sink.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "hvt/core/clock.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/proc/process.hpp"
#include "hvt/rt/alloc_counter.hpp"
#include "hvt/transport/typed.hpp"

namespace {

using namespace hvt;
using core::HapticStateMsg;

constexpr int kWarmup = 200;
constexpr int kMeasured = 2000;
constexpr uint16_t kPadding = 100;

// Every field a function of the sequence number, so the sink can check the decoding.
void Fill(HapticStateMsg& m, uint64_t seq) {
  m.sequence_number = seq;
  const double x = static_cast<double>(seq);
  m.position = {x * 1e-3, -x * 1e-3, 0.5};
  m.orientation = {1, 0, 0, 0};
  m.linear_velocity = {x, 2 * x, 3 * x};
  m.measured_force = {0.25, x * 0.5, -1};
  m.scene_state = static_cast<uint32_t>(seq % 7);
  m.padding_bytes = static_cast<uint16_t>(seq % kPadding);
}

bool Check(const HapticStateMsg& m) {
  HapticStateMsg e = m;
  Fill(e, m.sequence_number);
  return m.position == e.position && m.linear_velocity == e.linear_velocity &&
         m.measured_force == e.measured_force && m.scene_state == e.scene_state &&
         m.padding_bytes == e.padding_bytes && m.orientation == e.orientation;
}

transport::Vendor VendorOf(const std::string& s) { return transport::ParseVendor(s); }

// The sink: reads every user's state (the vr_server's wildcard partition), echoes from its own.
int RunSink(const std::string& vendor, int domain, uint64_t count) {
  transport::TransportConfig tc;
  tc.vendor = VendorOf(vendor);
  tc.domain_id = domain;
  tc.participant_name = "rt_sink";
  auto part = transport::CreateParticipant(tc);
  std::atomic<uint64_t> good{0}, bad{0}, last{0};
  transport::EndpointOptions all;
  all.partitions = {transport::kAllStatePartitions};
  transport::LatestReader<HapticStateMsg> r(
      *part, transport::kHapticStateTopic,
      [&](const HapticStateMsg& m, int64_t) {
        if (core::NameView(m.user_name) != "rt_writer") return false;
        (Check(m) ? good : bad).fetch_add(1);
        last.store(m.sequence_number);
        return true;
      },
      all);
  transport::EndpointOptions own;
  own.partitions = {transport::StatePartition("rt_sink")};
  transport::Writer<HapticStateMsg> w(*part, transport::kHapticStateTopic, own);
  HapticStateMsg echo{};
  echo.user_id = core::UserId("rt_sink");
  echo.user_name = core::MakeName("rt_sink");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  uint64_t seq = 0, failed = 0;
  while (std::chrono::steady_clock::now() < end && last.load() < count) {
    Fill(echo, ++seq);
    failed += !w.Write(echo);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::printf(
      "{\"good\": %llu, \"bad\": %llu, \"last\": %llu, \"echo_writes_failed\": %llu}\n",
      static_cast<unsigned long long>(good.load()), static_cast<unsigned long long>(bad.load()),
      static_cast<unsigned long long>(last.load()), static_cast<unsigned long long>(failed));
  // Best effort promises no delivery ratio (on a loaded machine the sink's history of one is
  // overwritten before it is read: 732 of 2200 beside three CPU hogs), so the check is what
  // the wire promises: whatever arrives decodes field by field, and samples do arrive.
  return bad.load() == 0 && good.load() > 0 ? 0 : 1;
}

std::string Self() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "realtime_writer_test";
}

struct Pair {
  std::string writer, sink;
};

class RealtimeWriter : public ::testing::TestWithParam<Pair> {};

TEST_P(RealtimeWriter, DecodesRemotelyAllocatesNothingAndNeverMatchesItsOwnProcess) {
  const Pair p = GetParam();
  const transport::Vendor wv = VendorOf(p.writer);
  const auto available = transport::AvailableVendors();
  for (const auto v : {wv, VendorOf(p.sink)}) {
    if (std::find(available.begin(), available.end(), v) == available.end()) {
      GTEST_SKIP() << "vendor not built";
    }
  }
  const int domain = 170 + static_cast<int>(getpid() % 30);
  const uint64_t total = kWarmup + kMeasured;
  const std::string log = testing::TempDir() + "rt_sink_" + p.writer + "_" + p.sink + ".log";
  proc::Child sink =
      proc::Spawn({Self(), "--sink", p.sink, std::to_string(domain), std::to_string(total)}, log);

  transport::TransportConfig tc;
  tc.vendor = wv;
  tc.domain_id = domain;
  tc.participant_name = "rt_writer";
  auto part = transport::CreateParticipant(tc);
  HapticStateMsg m{};
  m.user_id = core::UserId("rt_writer");
  m.user_name = core::MakeName("rt_writer");
  transport::EndpointOptions own;
  own.partitions = {transport::StatePartition("rt_writer")};
  own.realtime_key_sample = &m;
  transport::Writer<HapticStateMsg> w(*part, transport::kHapticStateTopic, own);
  // Where the loop's peer reader stands: the same topic, the peer's partition.
  std::atomic<uint64_t> echoes{0};
  transport::EndpointOptions peer;
  peer.partitions = {transport::StatePartition("rt_sink")};
  transport::LatestReader<HapticStateMsg> r(
      *part, transport::kHapticStateTopic,
      [&](const HapticStateMsg& e, int64_t) {
        if (Check(e)) echoes.fetch_add(1);
        return true;
      },
      peer);

  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((w.MatchedReaders() < 1 || echoes.load() == 0) &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(w.MatchedReaders(), 1) << "the sink never matched";
  EXPECT_EQ(w.MatchedReaders(), 1) << "the writer matched a reader of its own process";
  EXPECT_GT(echoes.load(), 0u) << "no sample came back from the sink";
  EXPECT_TRUE(w.RealtimeSafe()) << w.RealtimeNote();

  uint64_t armed_at = 0, failed = 0;  // writes the writer did not take (counted, printed)
  for (uint64_t seq = 1; seq <= total; ++seq) {
    if (seq == kWarmup + 1) {
      armed_at = rt::AllocCounter::ArmedAllocations();
      rt::AllocCounter::ArmThisThread();
    }
    Fill(m, seq);
    m.send_time_ns = core::MonotonicNs();
    failed += !w.Write(m);
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  rt::AllocCounter::DisarmThisThread();
  const uint64_t allocations = rt::AllocCounter::ArmedAllocations() - armed_at;
  // The last sample again for a while, so a sink that lost it still sees the end.
  for (int i = 0; i < 100; ++i) {
    failed += !w.Write(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::printf("%s -> %s: %llu allocations in %d writes, %llu not taken (counter %s); %s\n",
              p.writer.c_str(), p.sink.c_str(), static_cast<unsigned long long>(allocations),
              kMeasured, static_cast<unsigned long long>(failed),
              rt::AllocCounter::Available() ? "linked" : "absent", w.RealtimeNote().c_str());
  const int rc = proc::WaitFor(sink, 60);
  EXPECT_EQ(rc, 0) << proc::ReadFile(log);
  if (rt::AllocCounter::Available() && w.RealtimeSafe()) {
    EXPECT_EQ(allocations, 0u) << "in " << kMeasured << " writes; " << w.RealtimeNote();
  }
  EXPECT_TRUE(w.RealtimeSafe()) << w.RealtimeNote();
}

INSTANTIATE_TEST_SUITE_P(Vendors, RealtimeWriter,
                         ::testing::Values(Pair{"cyclonedds", "cyclonedds"},
                                           Pair{"cyclonedds", "fastdds"},
                                           Pair{"fastdds", "fastdds"},
                                           Pair{"fastdds", "cyclonedds"}),
                         [](const auto& i) { return i.param.writer + "_to_" + i.param.sink; });

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::strcmp(argv[1], "--sink") == 0) {
    try {
      return RunSink(argv[2], std::atoi(argv[3]), std::strtoull(argv[4], nullptr, 10));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sink: %s\n", e.what());
      return 2;
    }
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
