#include "hvt/scenes/cue_sound.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <ostream>

#include "hvt/core/error.hpp"

namespace hvt::scenes {

double CueFrequency(AcousticCue cue, const CueSoundConfig& c) noexcept {
  switch (cue) {
    case AcousticCue::kTooSmall:
      return c.too_small_Hz;
    case AcousticCue::kDrilling:
      return c.drilling_Hz;
    case AcousticCue::kExcessive:
      return c.excessive_Hz;
    case AcousticCue::kNone:
      break;
  }
  return 0.0;
}

const char* CueName(AcousticCue cue) noexcept {
  switch (cue) {
    case AcousticCue::kTooSmall:
      return "too_small";
    case AcousticCue::kDrilling:
      return "drilling";
    case AcousticCue::kExcessive:
      return "excessive";
    case AcousticCue::kNone:
      break;
  }
  return "none";
}

std::vector<int16_t> SynthesizeCue(AcousticCue cue, const CueSoundConfig& c) {
  if (c.sample_rate_Hz < 1000 || c.sample_rate_Hz > 192000) {
    throw core::InputError("cue sound: field 'sample_rate_Hz' must be in [1000, 192000]");
  }
  if (!(c.duration_s > 0.0 && c.duration_s <= 10.0)) {
    throw core::InputError("cue sound: field 'duration_s' must be in (0, 10] s");
  }
  if (!(c.amplitude >= 0.0 && c.amplitude <= 1.0)) {
    throw core::InputError("cue sound: field 'amplitude' must be in [0, 1]");
  }
  const auto n = static_cast<size_t>(std::lround(c.duration_s * c.sample_rate_Hz));
  std::vector<int16_t> s(n, 0);
  const double f = CueFrequency(cue, c);
  if (f <= 0.0) return s;
  const double fade_n = std::max(1.0, c.fade_s * c.sample_rate_Hz);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / c.sample_rate_Hz;
    const double env = std::min({1.0, (i + 1) / fade_n, (n - i) / fade_n});
    s[i] =
        static_cast<int16_t>(std::lround(32767.0 * c.amplitude * env * std::sin(2 * M_PI * f * t)));
  }
  return s;
}

namespace {
void Put32(std::ostream& os, uint32_t v) {
  const char b[4] = {static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 24)};
  os.write(b, 4);
}
void Put16(std::ostream& os, uint16_t v) {
  const char b[2] = {static_cast<char>(v), static_cast<char>(v >> 8)};
  os.write(b, 2);
}
}  // namespace

void WriteWav(std::ostream& os, const std::vector<int16_t>& samples, int rate) {
  const auto data_bytes = static_cast<uint32_t>(samples.size() * 2);
  os.write("RIFF", 4);
  Put32(os, 36 + data_bytes);
  os.write("WAVEfmt ", 8);
  Put32(os, 16);  // PCM fmt chunk size
  Put16(os, 1);   // PCM
  Put16(os, 1);   // mono
  Put32(os, static_cast<uint32_t>(rate));
  Put32(os, static_cast<uint32_t>(rate) * 2);  // byte rate
  Put16(os, 2);                                // block align
  Put16(os, 16);                               // bits per sample
  os.write("data", 4);
  Put32(os, data_bytes);
  for (int16_t v : samples) Put16(os, static_cast<uint16_t>(v));
}

void WriteCueWav(AcousticCue cue, const std::string& path, const CueSoundConfig& c) {
  const std::vector<int16_t> s = SynthesizeCue(cue, c);
  if (path == "-") {
    WriteWav(std::cout, s, c.sample_rate_Hz);
    std::cout.flush();
    if (!std::cout) throw core::InputError("cue sound: cannot write to stdout");
    return;
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw core::InputError(path + ": cannot open for writing the cue sound");
  WriteWav(f, s, c.sample_rate_Hz);
  f.close();
  if (!f) throw core::InputError(path + ": write failed for the cue sound");
}

}  // namespace hvt::scenes
