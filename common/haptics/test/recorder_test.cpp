#include "hvt/haptics/recorder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "hvt/core/error.hpp"

namespace hvt::haptics {
namespace {

TEST(TrialRecorder, WritesOneRowPerRecordAndSurvivesTheRingGoingFirst) {
  const std::string path = "/tmp/hvt_recorder_test_" + std::to_string(getpid()) + ".csv";
  auto ring = std::make_unique<rt::SpscRing<TickRecord>>(1024);
  auto rec = std::make_unique<TrialRecorder>(path, *ring);
  rec->Start();
  for (int i = 0; i < 300; ++i) {
    TickRecord r{};
    r.sequence = static_cast<uint64_t>(i + 1);
    ASSERT_TRUE(ring->TryPush(r));
  }
  rec->Stop();
  EXPECT_EQ(rec->rows(), 300u);
  ring.reset();  // the loop (owner of the ring) may go before the recorder
  rec.reset();   // must not drain the ring again
  std::ifstream f(path);
  std::string line;
  int lines = 0;
  while (std::getline(f, line)) ++lines;
  EXPECT_EQ(lines, 301);  // header + rows
  std::remove(path.c_str());
}

TEST(TrialRecorder, UnwritablePathIsAnInputError) {
  rt::SpscRing<TickRecord> ring(16);
  EXPECT_THROW(TrialRecorder("/nonexistent-dir/x.csv", ring), core::InputError);
}

}  // namespace
}  // namespace hvt::haptics
