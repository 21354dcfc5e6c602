#include "hvt/session/protocol.hpp"

#include <algorithm>

#include "hvt/core/error.hpp"

namespace hvt::session {

const char* PhaseName(Phase p) noexcept {
  switch (p) {
    case Phase::kPre:
      return "pre";
    case Phase::kTraining:
      return "training";
    case Phase::kChecking:
      return "checking";
    case Phase::kAlone:
      return "alone";
  }
  return "?";
}

ProtocolKind ParseProtocol(const std::string& name) {
  if (name == "multi-user") return ProtocolKind::kMultiUser;
  if (name == "trainer-model") return ProtocolKind::kTrainerModel;
  if (name == "control") return ProtocolKind::kControl;
  if (name == "study") return ProtocolKind::kStudy;
  throw core::InputError("unknown protocol '" + name +
                         "'; accepted: multi-user, trainer-model, control, study");
}

const char* ProtocolName(ProtocolKind k) noexcept {
  switch (k) {
    case ProtocolKind::kMultiUser:
      return "multi-user";
    case ProtocolKind::kTrainerModel:
      return "trainer-model";
    case ProtocolKind::kControl:
      return "control";
    case ProtocolKind::kStudy:
      return "study";
  }
  return "?";
}

Protocol::Protocol(const ProtocolConfig& c) : c_(c) {
  if (c.max_trials < 1 || c.max_trials > 1000) {
    throw core::InputError("max trials must be 1 to 1000, got " + std::to_string(c.max_trials));
  }
  if (!(c.success_L >= 0 && c.success_L <= 100) ||
      !(c.criterion_L_avg >= 0 && c.criterion_L_avg <= 100)) {
    throw core::InputError("success level and criterion must be in [0, 100] %");
  }
  if (c.strategy.empty()) throw core::InputError("the protocol needs the group's strategy");
}

Phase Protocol::PhaseOf(int trial) const {
  if (c_.kind == ProtocolKind::kMultiUser) {
    // Blocks: 5 training, then alone until 3 successes in a row, or 5 alone, then again.
    // The phase of trial n is decided from what happened before it.
    int block_training = 0, block_alone = 0;
    Phase last = Phase::kTraining;
    for (int t = 1; t < trial; ++t) {
      last = phases_[t - 1];
      if (last == Phase::kTraining) {
        ++block_training;
        block_alone = 0;
      } else {
        ++block_alone;
      }
    }
    if (trial == 1) return Phase::kTraining;
    if (last == Phase::kTraining) return block_training % 5 == 0 ? Phase::kAlone : Phase::kTraining;
    return block_alone >= 5 ? Phase::kTraining : Phase::kAlone;
  }
  if (c_.kind == ProtocolKind::kStudy) {
    // A fixed schedule, the same for every group: the session ends only by the criterion.
    if (trial <= kStudyBeginningTrials) return Phase::kPre;
    const int period = kStudyTrainingTrials + kStudyCheckingTrials;
    return ((trial - kStudyBeginningTrials - 1) % period) < kStudyTrainingTrials ? Phase::kTraining
                                                                                 : Phase::kChecking;
  }
  // Trainer-model (and control): 3 pre, (6 T + 6 C) × 2 up to trial 27, then (3 T + 6 C).
  if (trial <= 3) return Phase::kPre;
  if (trial <= 27) return ((trial - 4) % 12) < 6 ? Phase::kTraining : Phase::kChecking;
  return ((trial - 28) % 9) < 3 ? Phase::kTraining : Phase::kChecking;
}

double Protocol::CheckAverage() const {
  std::vector<double> checks;
  for (std::size_t i = L_.size(); i-- > 0 && checks.size() < 6;) {
    if (phases_[i] == Phase::kChecking) checks.push_back(L_[i]);
  }
  if (checks.size() < 6) return -1.0;
  std::sort(checks.begin(), checks.end());
  double sum = 0.0;
  for (std::size_t i = 1; i < checks.size(); ++i) sum += checks[i];  // drop the worst
  return sum / 5.0;
}

bool Protocol::Alone(int trial) const {
  if (trial < 1 || trial > static_cast<int>(phases_.size())) return false;
  const Phase ph = phases_[static_cast<std::size_t>(trial - 1)];
  if (ph == Phase::kChecking || ph == Phase::kAlone) return true;
  return ph == Phase::kTraining && c_.strategy == "control";
}

TrialPlan Protocol::Next() const {
  TrialPlan p;
  const int n = static_cast<int>(L_.size());
  if (c_.kind == ProtocolKind::kStudy && n >= kStudyEarliestTrial) {
    bool streak = true;
    for (int t = n - kStudyStreak + 1; t <= n; ++t) {
      streak = streak && Alone(t) && L_[static_cast<std::size_t>(t - 1)] >= c_.success_L;
    }
    if (streak) {
      p.done = true;
      p.reason = std::to_string(kStudyStreak) + " successful trials alone in a row";
      return p;
    }
  }
  if (c_.kind == ProtocolKind::kMultiUser && n >= 3) {
    bool three = true;
    for (int i = n - 3; i < n; ++i) {
      three = three && phases_[i] == Phase::kAlone && L_[i] >= c_.success_L;
    }
    if (three) {
      p.done = true;
      p.reason = "3 successful trials alone in a row";
      return p;
    }
  }
  if ((c_.kind == ProtocolKind::kTrainerModel || c_.kind == ProtocolKind::kControl) && n >= 27) {
    // Judged at the end of every checking period from trial 27 on.
    const bool period_end = n == 27 || (n > 27 && (n - 27) % 9 == 0);
    if (period_end && CheckAverage() >= c_.criterion_L_avg) {
      p.done = true;
      p.reason = "L_avg of the best 5 of the last 6 checks ≥ " +
                 std::to_string(static_cast<int>(c_.criterion_L_avg)) + " %";
      return p;
    }
  }
  if (n >= c_.max_trials) {
    p.done = true;
    p.reason = "maximum of " + std::to_string(c_.max_trials) + " trials";
    return p;
  }
  p.trial = n + 1;
  p.phase = PhaseOf(p.trial);
  const bool trains = p.phase == Phase::kTraining && c_.kind != ProtocolKind::kControl;
  p.strategy = trains ? c_.strategy : "control";
  p.reason = PhaseName(p.phase);
  return p;
}

void Protocol::Record(double skill_level) {
  const TrialPlan p = Next();
  if (p.done) throw core::InputError("the session is over: " + p.reason);
  phases_.push_back(p.phase);
  L_.push_back(skill_level);
}

}  // namespace hvt::session
