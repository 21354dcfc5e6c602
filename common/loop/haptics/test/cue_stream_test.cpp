#include "hvt/haptics/cue_stream.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

#include "hvt/core/error.hpp"

namespace hvt::haptics {
namespace {

std::vector<int16_t> ReadSamples(const std::string& path, uint32_t& data_bytes) {
  std::ifstream f(path, std::ios::binary);
  std::vector<char> all((std::istreambuf_iterator<char>(f)), {});
  EXPECT_GE(all.size(), 44u);
  EXPECT_EQ(std::string(all.data(), 4), "RIFF");
  std::memcpy(&data_bytes, all.data() + 40, 4);
  std::vector<int16_t> s((all.size() - 44) / 2);
  std::memcpy(s.data(), all.data() + 44, s.size() * 2);
  return s;
}

TEST(CueStream, RecordsOneToneSegmentPerCueWithTheCueFrequency) {
  const std::string path = "/tmp/hvt_cue_test_" + std::to_string(getpid()) + ".wav";
  {
    CueStream c(path, "", 1e-3);
    for (int i = 0; i < 500; ++i) c.Push(scenes::AcousticCue::kTooSmall);   // 220 Hz
    for (int i = 0; i < 500; ++i) c.Push(scenes::AcousticCue::kExcessive);  // 880 Hz
    for (int i = 0; i < 100; ++i) c.Push(scenes::AcousticCue::kNone);
    EXPECT_EQ(c.cue_changes(), 3u);
  }
  uint32_t bytes = 0;
  const std::vector<int16_t> s = ReadSamples(path, bytes);
  ASSERT_EQ(s.size(), 1100u * 16u);
  EXPECT_EQ(bytes, s.size() * 2);
  auto crossings = [&](std::size_t from, std::size_t to) {
    int n = 0;
    for (std::size_t i = from + 1; i < to; ++i) n += (s[i - 1] < 0) != (s[i] < 0);
    return n;
  };
  // Half a second of a tone f has ≈ f zero crossings.
  EXPECT_NEAR(crossings(0, 8000), 220, 3);
  EXPECT_NEAR(crossings(8000, 16000), 880, 3);
  for (std::size_t i = 16000; i < s.size(); ++i) ASSERT_EQ(s[i], 0);
  std::remove(path.c_str());
}

TEST(CueStream, UnwritablePathIsAnInputError) {
  EXPECT_THROW(CueStream("/nonexistent-dir/cues.wav", "", 1e-3), core::InputError);
}

}  // namespace
}  // namespace hvt::haptics
