#pragma once
/// The non-real-time side of training commands: takes TrainingCommand and Cue (both reliable)
/// for this user from DDS on its own thread, validates each one and pushes it, already
/// checked, into the loop's control ring (HapticLoop::control()). A command the loop must not
/// apply — an unknown strategy or parameter, an out-of-range value, a multi-user strategy
/// without a peer, a trial number that goes backwards — is refused with one printed line and
/// counted; the previous strategy stays. The loop never waits for it and never sees a
/// command it cannot apply.
///
/// Commands published before this node started (a reliable, transient-local topic hands a
/// late joiner the history) set the strategy and parameters, but never start or stop a trial.

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "hvt/haptics/haptic_loop.hpp"
#include "hvt/training/strategy.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::haptics {

class TrainingControl {
 public:
  /// `participant` may be null (commands only through Apply(), e.g. in tests). `out` may be
  /// null (nothing printed).
  TrainingControl(HapticLoop& loop, transport::Participant* participant, std::FILE* out);
  ~TrainingControl();
  void Start();
  /// Idempotent.
  void Stop();

  /// Validates `c` and, when accepted, pushes it to the loop. Returns "" when accepted or
  /// ignored (another user's command), else the reason it was refused (also printed, counted).
  /// `history`: published before this node started. Not real-time safe; one thread at a time.
  std::string Apply(const core::TrainingCommandMsg& c, bool history = false);
  /// A cue for this user (target_user = this user): pushed to the loop, which presents it.
  std::string ApplyCue(const core::CueMsg& c);

  uint64_t accepted() const noexcept { return accepted_.load(); }
  uint64_t rejected() const noexcept { return rejected_.load(); }
  uint64_t cues() const noexcept { return cues_.load(); }
  /// The strategy and parameters as this side last pushed them.
  const training::StrategyParams& params() const noexcept { return params_; }
  int strategy() const noexcept { return strategy_; }

 private:
  std::string Refuse(const core::TrainingCommandMsg& c, const std::string& why);
  bool Push(const LoopControl& c);
  HapticLoop& loop_;
  std::FILE* out_;
  std::string user_;
  bool has_peer_;
  int64_t start_ns_;
  training::StrategyRunner names_;  // for IndexOf and NeedsPeer
  training::StrategyParams params_;
  int strategy_ = 0;
  uint32_t last_trial_ = 0;
  std::unique_ptr<transport::QueueReader<core::TrainingCommandMsg>> commands_;
  std::unique_ptr<transport::QueueReader<core::CueMsg>> cue_reader_;
  std::atomic<uint64_t> accepted_{0}, rejected_{0}, cues_{0};
  std::atomic<bool> stop_{false};
  bool stopped_ = false;
  std::thread thread_;
};

}  // namespace hvt::haptics
