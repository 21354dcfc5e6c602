#pragma once
/// The non-real-time side of the loop's events: drains HapticLoop::events() on its own thread,
/// prints one line per fault (peer lost/back/restarted/duplicate, vr_server lost/back, a peer
/// or vr_server that never appears) and publishes every fault and scene event as a TrialEvent
/// (reliable) for eval_logger and trainer_console, and the cues the strategy sends to the
/// peer as Cue messages (reliable). The loop never waits for it.

#include <atomic>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::haptics {

/// The TrialEvent kind a loop event is published as (nullopt: printed only).
std::optional<core::TrialEventKind> TrialEventKindOf(const LoopEvent& e) noexcept;
/// The line printed for a fault event ("" for events that are not printed).
std::string DescribeEvent(const LoopEvent& e, const HapticLoopConfig& config);

class EventReporter {
 public:
  /// `participant` may be null (print only). `out` may be null (publish only).
  EventReporter(HapticLoop& loop, transport::Participant* participant, std::FILE* out);
  ~EventReporter();
  void Start();
  /// Drains what is left and stops. Idempotent.
  void Stop();
  uint64_t published() const noexcept { return published_.load(); }
  uint64_t printed() const noexcept { return printed_.load(); }
  /// Cues the strategy sent to the peer (Cue topic, reliable).
  uint64_t cues_sent() const noexcept { return cues_sent_.load(); }

 private:
  void Drain();
  void Publish(core::TrialEventKind kind, const LoopEvent& e);
  HapticLoop& loop_;
  std::FILE* out_;
  std::unique_ptr<transport::Writer<core::TrialEventMsg>> writer_;
  std::unique_ptr<transport::Writer<core::CueMsg>> cue_writer_;
  core::TrialEventMsg msg_{};
  core::CueMsg cue_{};
  std::atomic<uint64_t> published_{0}, printed_{0}, cues_sent_{0};
  std::atomic<bool> stop_{false};
  bool stopped_ = false;
  std::thread thread_;
};

}  // namespace hvt::haptics
