#pragma once
/// Trial recorder: a non-real-time thread that drains the loop's wait-free record ring into a
/// CSV file (optional) and the acoustic cue stream (optional). The CSV is flushed every 100 ms
/// and on stop, so what was recorded survives a crash of the node up to the last flush.

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "hvt/haptics/cue_stream.hpp"
#include "hvt/haptics/haptic_loop.hpp"

namespace hvt::haptics {

class TrialRecorder {
 public:
  /// Opens `path` for writing ("" = no CSV; throws core::InputError naming the path if it
  /// cannot). `cues` (may be null) receives every tick's acoustic cue.
  TrialRecorder(const std::string& path, rt::SpscRing<TickRecord>& ring,
                std::unique_ptr<CueStream> cues = nullptr);
  ~TrialRecorder();
  void Start();
  /// Drains what is left and closes the file. Idempotent; call it before the ring's owner
  /// (the HapticLoop) goes away.
  void Stop();
  uint64_t rows() const noexcept { return rows_.load(); }
  static const char* Header();

 private:
  void Drain();
  std::string path_;
  rt::SpscRing<TickRecord>& ring_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<CueStream> cues_;
  std::atomic<bool> stop_{false};
  bool stopped_ = false;
  std::atomic<uint64_t> rows_{0};
  std::thread thread_;
};

/// Human-readable multi-line summary of LoopStats JSON (what haptic_node prints on exit).
[[nodiscard]] std::string FormatSummary(const nlohmann::json& stats);

}  // namespace hvt::haptics
