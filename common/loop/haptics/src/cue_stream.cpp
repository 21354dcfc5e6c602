#include "hvt/haptics/cue_stream.hpp"

#include <dirent.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "hvt/core/error.hpp"

namespace hvt::haptics {
namespace {

constexpr double kTwoPi = 6.283185307179586;

void PutLe(std::FILE* f, uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) std::fputc(static_cast<int>((v >> (8 * i)) & 0xff), f);
}

void WriteHeader(std::FILE* f, int rate, uint32_t data_bytes) {
  std::fwrite("RIFF", 1, 4, f);
  PutLe(f, 36 + data_bytes, 4);
  std::fwrite("WAVEfmt ", 1, 8, f);
  PutLe(f, 16, 4);
  PutLe(f, 1, 2);  // PCM
  PutLe(f, 1, 2);  // mono
  PutLe(f, static_cast<uint32_t>(rate), 4);
  PutLe(f, static_cast<uint32_t>(rate * 2), 4);
  PutLe(f, 2, 2);
  PutLe(f, 16, 2);
  std::fwrite("data", 1, 4, f);
  PutLe(f, data_bytes, 4);
}

}  // namespace

bool CueStream::AudioDeviceAvailable() {
  DIR* d = opendir("/dev/snd");
  if (!d) return false;
  bool playback = false;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.rfind("pcm", 0) == 0 && !n.empty() && n.back() == 'p') playback = true;
  }
  closedir(d);
  return playback && access("/usr/bin/aplay", X_OK) == 0;
}

CueStream::CueStream(const std::string& target, const std::string& fallback_wav, double tick_s,
                     const scenes::CueSoundConfig& sound)
    : sound_(sound),
      samples_per_tick_(std::max(1, static_cast<int>(std::lround(sound.sample_rate_Hz * tick_s)))),
      buf_(static_cast<std::size_t>(samples_per_tick_)) {
  const bool device = target == "device" || (target == "auto" && AudioDeviceAvailable());
  if (device) {
    if (!AudioDeviceAvailable()) {
      throw core::InputError(
          "--sound device: no ALSA playback device (/dev/snd/pcm*p) or no aplay");
    }
    const std::string cmd =
        "aplay -q -t raw -f S16_LE -c 1 -r " + std::to_string(sound.sample_rate_Hz);
    out_ = popen(cmd.c_str(), "w");
    if (!out_) throw core::InputError("--sound: cannot start aplay");
    is_pipe_ = true;
    description_ = "device (aplay)";
    return;
  }
  OpenWav(target == "auto" ? fallback_wav : target);
}

void CueStream::OpenWav(const std::string& path) {
  out_ = std::fopen(path.c_str(), "wb");
  if (!out_) {
    throw core::InputError("--sound: cannot write '" + path + "': " + std::strerror(errno));
  }
  WriteHeader(out_, sound_.sample_rate_Hz, 0);  // sizes fixed on Close()
  description_ = path;
}

CueStream::~CueStream() { Close(); }

void CueStream::Push(scenes::AcousticCue cue) {
  if (!out_) return;
  if (cue != last_) ++changes_;
  last_ = cue;
  const double f = scenes::CueFrequency(cue, sound_);
  const double amp = f > 0 ? sound_.amplitude * 32767.0 : 0.0;
  const double dphi = kTwoPi * f / sound_.sample_rate_Hz;
  for (int i = 0; i < samples_per_tick_; ++i) {
    buf_[static_cast<std::size_t>(i)] = static_cast<int16_t>(std::lround(amp * std::sin(phase_)));
    phase_ += dphi;
    if (phase_ > kTwoPi) phase_ -= kTwoPi;
  }
  std::fwrite(buf_.data(), sizeof(int16_t), buf_.size(), out_);
  data_bytes_ += buf_.size() * sizeof(int16_t);
}

void CueStream::Close() {
  if (!out_) return;
  if (is_pipe_) {
    pclose(out_);
  } else {
    std::fseek(out_, 0, SEEK_SET);
    WriteHeader(out_, sound_.sample_rate_Hz, static_cast<uint32_t>(data_bytes_));
    std::fclose(out_);
  }
  out_ = nullptr;
}

}  // namespace hvt::haptics
