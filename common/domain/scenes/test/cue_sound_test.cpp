#include "hvt/scenes/cue_sound.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::scenes {
namespace {

int ZeroCrossings(const std::vector<int16_t>& s) {
  int n = 0;
  for (size_t i = 1; i < s.size(); ++i) n += (s[i - 1] < 0) != (s[i] < 0) ? 1 : 0;
  return n;
}

TEST(CueSound, DistinctTonePerCueAndSilenceForNone) {
  const CueSoundConfig c;
  const auto low = SynthesizeCue(AcousticCue::kTooSmall, c);
  const auto mid = SynthesizeCue(AcousticCue::kDrilling, c);
  const auto high = SynthesizeCue(AcousticCue::kExcessive, c);
  ASSERT_EQ(low.size(), 4000u);  // 0.25 s at 16 kHz
  // A sine of f Hz crosses zero 2·f·T times.
  EXPECT_NEAR(ZeroCrossings(low), 2 * 220 * 0.25, 3);
  EXPECT_NEAR(ZeroCrossings(mid), 2 * 440 * 0.25, 3);
  EXPECT_NEAR(ZeroCrossings(high), 2 * 880 * 0.25, 3);
  for (int16_t v : SynthesizeCue(AcousticCue::kNone, c)) ASSERT_EQ(v, 0);
  EXPECT_STREQ(CueName(AcousticCue::kExcessive), "excessive");
}

TEST(CueSound, WritesAPcmWavFile) {
  const std::string path = testing::TempDir() + "cue.wav";
  WriteCueWav(AcousticCue::kDrilling, path);
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string b = ss.str();
  ASSERT_EQ(b.size(), 44u + 2 * 4000u);
  EXPECT_EQ(b.substr(0, 4), "RIFF");
  EXPECT_EQ(b.substr(8, 8), "WAVEfmt ");
  EXPECT_EQ(b.substr(36, 4), "data");
  EXPECT_EQ(static_cast<uint8_t>(b[22]), 1);   // mono
  EXPECT_EQ(static_cast<uint8_t>(b[34]), 16);  // bits per sample
}

TEST(CueSound, UnwritablePathIsNamed) {
  try {
    WriteCueWav(AcousticCue::kDrilling, "/nonexistent/dir/cue.wav");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/cue.wav"), std::string::npos);
  }
  CueSoundConfig bad;
  bad.sample_rate_Hz = 10;
  EXPECT_THROW(SynthesizeCue(AcousticCue::kDrilling, bad), core::InputError);
}

}  // namespace
}  // namespace hvt::scenes
