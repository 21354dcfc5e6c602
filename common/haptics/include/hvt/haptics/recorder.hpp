#pragma once
/// Trial recorder: a non-real-time thread that drains the loop's wait-free record ring into a
/// CSV file. The file is flushed every 100 ms of data and on stop, so what was recorded
/// survives a crash of the node up to the last flush.

#include <atomic>
#include <cstdio>
#include <string>
#include <thread>

#include "hvt/haptics/haptic_loop.hpp"

namespace hvt::haptics {

class TrialRecorder {
 public:
  /// Opens `path` for writing (throws core::InputError naming the path if it cannot).
  TrialRecorder(const std::string& path, rt::SpscRing<TickRecord>& ring);
  ~TrialRecorder();
  void Start();
  /// Drains what is left and closes the file.
  void Stop();
  uint64_t rows() const noexcept { return rows_.load(); }
  static const char* Header();

 private:
  void Drain();
  std::string path_;
  rt::SpscRing<TickRecord>& ring_;
  std::FILE* file_ = nullptr;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> rows_{0};
  std::thread thread_;
};

/// Human-readable multi-line summary of LoopStats JSON (what haptic_node prints on exit).
std::string FormatSummary(const nlohmann::json& stats);

}  // namespace hvt::haptics
