#include "hvt/haptics/training_control.hpp"

#include <chrono>
#include <cstring>

#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"

namespace hvt::haptics {
namespace {

const char* KindName(core::CommandKind k) {
  switch (k) {
    case core::CommandKind::kConfigure:
      return "configure";
    case core::CommandKind::kStartTrial:
      return "start_trial";
    case core::CommandKind::kStopTrial:
      return "stop_trial";
    case core::CommandKind::kSetStrategy:
      return "set_strategy";
    case core::CommandKind::kSetParameter:
      return "set_parameter";
    case core::CommandKind::kLoadModel:
      return "load_model";
    case core::CommandKind::kShutdown:
      return "shutdown";
  }
  return "?";
}

std::string StrategyList() {
  std::string s;
  for (const auto& n : training::StrategyNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

TrainingControl::TrainingControl(HapticLoop& loop, transport::Participant* participant,
                                 std::FILE* out)
    : loop_(loop),
      out_(out),
      user_(loop.config().user),
      has_peer_(!loop.config().peer.empty()),
      start_ns_(core::MonotonicNs()),
      names_(loop.config().strategy, loop.config().strategy_params),
      params_(loop.config().strategy_params),
      strategy_(names_.active()) {
  if (participant) {
    commands_ = std::make_unique<transport::QueueReader<core::TrainingCommandMsg>>(
        *participant, transport::kTrainingCommandTopic, 1024);
    cue_reader_ =
        std::make_unique<transport::QueueReader<core::CueMsg>>(*participant, transport::kCueTopic);
  }
}

TrainingControl::~TrainingControl() { Stop(); }

void TrainingControl::Start() {
  if (!commands_) return;
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      bool any = false;
      while (auto c = commands_->TryPop()) {
        Apply(*c, c->send_time_ns != 0 && c->send_time_ns < start_ns_);
        any = true;
      }
      while (auto q = cue_reader_->TryPop()) {
        ApplyCue(*q);
        any = true;
      }
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
}

void TrainingControl::Stop() {
  if (stopped_) return;
  stopped_ = true;
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool TrainingControl::Push(const LoopControl& c) {
  // The ring holds 64 commands; the loop takes 4 per tick. Wait for room rather than drop:
  // a command is never lost.
  for (int i = 0; i < 2000; ++i) {
    if (loop_.control().TryPush(c)) return true;
    if (!loop_.running()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

std::string TrainingControl::Refuse(const core::TrainingCommandMsg& c, const std::string& why) {
  rejected_.fetch_add(1);
  const std::string line = user_ + ": TrainingCommand " + KindName(c.kind) + " #" +
                           std::to_string(c.sequence_number) + " refused: " + why;
  if (out_) {
    std::fprintf(out_, "haptic_node: %s\n", line.c_str());
    std::fflush(out_);
  }
  return why;
}

std::string TrainingControl::Apply(const core::TrainingCommandMsg& c, bool history) {
  const std::string target = std::string(core::TextView(c.target_user));
  if (!target.empty() && target != user_) return "";  // another user's
  LoopControl lc;
  switch (c.kind) {
    case core::CommandKind::kStartTrial:
      if (history) return "";
      if (c.trial == 0) return Refuse(c, "trial numbers start at 1");
      if (c.trial <= last_trial_) {
        return Refuse(c, "trial " + std::to_string(c.trial) + " is not after trial " +
                             std::to_string(last_trial_));
      }
      last_trial_ = c.trial;
      lc.kind = LoopControl::Kind::kStartTrial;
      lc.trial = c.trial;
      break;
    case core::CommandKind::kStopTrial:
      if (history) return "";
      if (c.trial != 0 && c.trial != last_trial_) {
        return Refuse(c, "trial " + std::to_string(c.trial) + " is not the running trial " +
                             std::to_string(last_trial_));
      }
      lc.kind = LoopControl::Kind::kStopTrial;
      lc.trial = last_trial_;
      break;
    case core::CommandKind::kSetStrategy: {
      const std::string name = std::string(core::TextView(c.strategy));
      const int index = names_.IndexOf(name);
      if (index < 0)
        return Refuse(c, "unknown strategy '" + name + "'; accepted: " + StrategyList());
      if (!has_peer_ && training::MakeStrategy(name)->NeedsPeer()) {
        return Refuse(c, "strategy " + name + " needs a peer (this node runs without --peer)");
      }
      strategy_ = index;
      lc.kind = LoopControl::Kind::kSetStrategy;
      lc.strategy = index;
      lc.params = params_;
      break;
    }
    case core::CommandKind::kSetParameter: {
      const std::string name = std::string(core::TextView(c.parameter));
      training::StrategyParams p = params_;
      if (!training::SetParameter(p, name, c.value)) {
        try {
          training::ValidateParameter(name, c.value);
        } catch (const core::InputError& e) {
          return Refuse(c, e.what());
        }
        return Refuse(c, "parameter '" + name + "' refused");
      }
      params_ = p;
      lc.kind = LoopControl::Kind::kSetParams;
      lc.params = params_;
      break;
    }
    case core::CommandKind::kShutdown:
      if (history) return "";
      loop_.RequestStop();
      accepted_.fetch_add(1);
      return "";
    case core::CommandKind::kConfigure:
      accepted_.fetch_add(1);  // scene configuration is for vr_server and the logger
      return "";
    case core::CommandKind::kLoadModel:
      return Refuse(c, "a trainer model is loaded at start-up (--trainer-model FILE)");
  }
  if (!Push(lc)) return Refuse(c, "the loop is not running");
  accepted_.fetch_add(1);
  return "";
}

std::string TrainingControl::ApplyCue(const core::CueMsg& c) {
  if (std::string(core::TextView(c.target_user)) != user_) return "";
  LoopControl lc;
  lc.kind = LoopControl::Kind::kCue;
  lc.cue = c.code;
  if (!Push(lc)) return "the loop is not running";
  cues_.fetch_add(1);
  return "";
}

}  // namespace hvt::haptics
