#pragma once
/// Acoustic cues (thesis §2.4.2, Fig. 2.12; §4.1.1): one tone per cue state — low for "too
/// small force", middle for "drilling", high for "excessive force", silence for none.
/// NOT real-time safe: allocates and does I/O. Call it from a non-RT thread of the node when
/// SceneOutput::cue changes; pipe the WAV to `aplay -q` when an audio device exists, or write it
/// to a file to record the cue stream.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "hvt/scenes/scene.hpp"

namespace hvt::scenes {

struct CueSoundConfig {
  int sample_rate_Hz = 16000;
  double duration_s = 0.25;
  double amplitude = 0.3;       ///< of full scale, 0 … 1
  double too_small_Hz = 220.0;  ///< low
  double drilling_Hz = 440.0;   ///< middle
  double excessive_Hz = 880.0;  ///< high
  double fade_s = 0.01;         ///< linear fade in/out (no clicks)
};

/// Tone frequency for a cue [Hz]; 0 for kNone.
double CueFrequency(AcousticCue cue, const CueSoundConfig& c = {}) noexcept;
/// 16-bit mono PCM samples of the cue's tone (silence for kNone). Throws core::InputError on
/// an invalid config (sample rate, duration, amplitude).
std::vector<int16_t> SynthesizeCue(AcousticCue cue, const CueSoundConfig& c = {});
/// Writes a RIFF/WAVE (PCM, 16-bit, mono) file image to `os`.
void WriteWav(std::ostream& os, const std::vector<int16_t>& samples, int sample_rate_Hz);
/// Writes the cue's WAV to `path`, or to stdout when path is "-". Throws core::InputError
/// naming the path when it cannot be written.
void WriteCueWav(AcousticCue cue, const std::string& path, const CueSoundConfig& c = {});
/// "none", "too_small", "drilling", "excessive".
const char* CueName(AcousticCue cue) noexcept;

}  // namespace hvt::scenes
