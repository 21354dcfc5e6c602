#include "hvt/haptics/recorder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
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

TEST(TrialRecorder, EveryRowHasOneFieldPerHeaderColumn) {
  const std::string path = "/tmp/hvt_recorder_cols_" + std::to_string(getpid()) + ".csv";
  rt::SpscRing<TickRecord> ring(16);
  {
    TrialRecorder rec(path, ring);
    TickRecord r{};
    r.f_render[0] = 1.25;
    r.f_render[2] = -3.5;
    ASSERT_TRUE(ring.TryPush(r));
    rec.Stop();
  }
  std::ifstream f(path);
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(count(row), count(header));
  EXPECT_NE(header.find(",f_render_x,f_render_y,f_render_z"), std::string::npos);
  EXPECT_NE(row.find(",1.25,0,-3.5"), std::string::npos) << row;
  std::remove(path.c_str());
}

TEST(TrialRecorder, UnwritablePathIsAnInputError) {
  rt::SpscRing<TickRecord> ring(16);
  EXPECT_THROW(TrialRecorder("/nonexistent-dir/x.csv", ring), core::InputError);
}

}  // namespace
}  // namespace hvt::haptics
