#pragma once
/// The acoustic cue stream of one user (thesis §2.4.2, §4.1.1): the scene sets a cue state
/// every tick (none / too small / drilling / excessive); this turns the sequence into
/// continuous 16-bit mono audio, one tone per state (scenes::CueFrequency), with continuous
/// phase so that state changes do not click. Output goes to the machine's audio device
/// through `aplay` when there is one, or to a WAV file (the recorded cue stream).
/// Not real-time: runs on the recorder thread, never on the loop.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hvt/scenes/cue_sound.hpp"

namespace hvt::haptics {

class CueStream {
 public:
  /// `target`: "auto" (device if present, else `fallback_wav`), "device", or a .wav path.
  /// Throws core::InputError naming the target when it cannot be opened.
  CueStream(const std::string& target, const std::string& fallback_wav, double tick_s,
            const scenes::CueSoundConfig& sound = {});
  ~CueStream();
  /// Appends one tick of audio for `cue`.
  void Push(scenes::AcousticCue cue);
  void Close();
  /// "device (aplay)" or the WAV path.
  const std::string& description() const noexcept { return description_; }
  uint64_t cue_changes() const noexcept { return changes_; }

  /// True when an ALSA playback device and aplay exist on this machine.
  static bool AudioDeviceAvailable();

 private:
  void OpenWav(const std::string& path);
  scenes::CueSoundConfig sound_;
  std::FILE* out_ = nullptr;
  bool is_pipe_ = false;
  std::string description_;
  int samples_per_tick_;
  double phase_ = 0.0;
  uint64_t data_bytes_ = 0;
  uint64_t changes_ = 0;
  scenes::AcousticCue last_ = scenes::AcousticCue::kNone;
  std::vector<int16_t> buf_;
};

}  // namespace hvt::haptics
