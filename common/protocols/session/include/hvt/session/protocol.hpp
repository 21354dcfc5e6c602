#pragma once
/// Training protocols of the thesis (thesis §5.3–5.4) as pure state machines: given
/// the skill level L of every trial so far, which trial comes next, in which phase, with which
/// strategy — or the end of the session. The same code decides for the live session runner
/// (nodes/session, trainer_console) and for the in-silico study.
///
///  * multi-user: 5 training trials with the group's strategy, then trials alone; 3 successes
///    (L ≥ 90 %) in a row alone end the session; else another 5 training trials, and so on;
///    60 s per trial; at most max_trials.
///  * trainer-model: 3 trials without training, then 6 training + 6 checking (alone) twice;
///    after trial 27 the worst of the last 6 checks is dropped and, if the other 5 average
///    L_avg ≥ 80 %, the session ends; otherwise periods of 3 training + 6 checking follow,
///    judged the same way after each, until the criterion holds or trial 54.
///  * control: the trainer-model protocol's trials with no training in any of them.
///  * study: the thesis's general procedure (§5.3.1) with one stopping rule for every group
///    of the in-silico study: 3 beginning trials alone, then periods of 5 training trials
///    (the group's strategy; the control group's are trials alone) and 5 checking trials
///    alone. After every trial from trial kStudyEarliestTrial on, the session ends when the
///    last 3 trials were all done alone (not beginning trials) and each had L ≥ success_L;
///    at most max_trials (never reached: censored). common/protocols/session/README.md.

#include <cstdint>
#include <string>
#include <vector>

namespace hvt::session {

enum class Phase : uint8_t { kPre, kTraining, kChecking, kAlone };
const char* PhaseName(Phase p) noexcept;

enum class ProtocolKind : uint8_t { kMultiUser, kTrainerModel, kControl, kStudy };
/// "multi-user", "trainer-model", "control", "study"; throws core::InputError for another name,
/// listing the accepted ones.
ProtocolKind ParseProtocol(const std::string& name);
const char* ProtocolName(ProtocolKind k) noexcept;

/// Study protocol: beginning trials, training and checking period lengths, the streak of
/// successes alone that ends a session, and the first trial after which it is checked.
inline constexpr int kStudyBeginningTrials = 3;
inline constexpr int kStudyTrainingTrials = 5;
inline constexpr int kStudyCheckingTrials = 5;
inline constexpr int kStudyStreak = 3;
inline constexpr int kStudyEarliestTrial = kStudyBeginningTrials + kStudyStreak;

struct ProtocolConfig {
  ProtocolKind kind = ProtocolKind::kTrainerModel;
  std::string strategy = "fvl_model";  ///< the group's strategy in training trials
  double success_L = 90.0;             ///< a skillful trial (eq. 5.3)
  double criterion_L_avg = 80.0;       ///< trainer-model: L_avg of the best 5 of 6 checks
  int max_trials = 54;
  double trial_limit_s = 60.0;
};

struct TrialPlan {
  bool done = false;  ///< no further trial: the session is over
  int trial = 0;      ///< 1-based
  Phase phase = Phase::kPre;
  std::string strategy;  ///< the strategy of this trial ("control" = no training)
  std::string reason;    ///< why the session ended (done) or the phase
};

class Protocol {
 public:
  /// Throws core::InputError for max_trials < 1 or a criterion outside [0, 100].
  explicit Protocol(const ProtocolConfig& c);
  /// The next trial given the results so far (trial i's L is results[i-1]).
  TrialPlan Next() const;
  /// Records the skill level L [%] of the trial Next() announced.
  void Record(double skill_level);
  const std::vector<double>& results() const noexcept { return L_; }
  const std::vector<Phase>& phases() const noexcept { return phases_; }
  /// L_avg of the last 6 checking trials without the worst (trainer-model), −1 if fewer.
  double CheckAverage() const;
  /// Trial i (1-based, recorded) was done alone, without the strategy (study protocol: a
  /// checking trial, or any non-beginning trial of the control group).
  bool Alone(int trial) const;
  const ProtocolConfig& config() const noexcept { return c_; }

 private:
  Phase PhaseOf(int trial) const;
  ProtocolConfig c_;
  std::vector<double> L_;
  std::vector<Phase> phases_;
};

}  // namespace hvt::session
