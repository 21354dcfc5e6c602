#pragma once
/// The live session runner: drives one student through a protocol (hvt/session/protocol.hpp)
/// over DDS. For every trial it sets the trial's strategy (TrainingCommand, reliable), starts
/// the trial, waits for the student's end-of-task event (T_simstop, overshoot or time limit),
/// stops the trial, waits for eval_logger's TrialResult and lets the protocol decide the next.

#include <atomic>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

#include "hvt/session/protocol.hpp"
#include "hvt/session/start_gate.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::session_runner {

struct RunnerConfig {
  session::ProtocolConfig protocol;
  std::string student = "student";
  /// The trainer's user name: when its node is present, its tool must be out of contact and
  /// at rest before a trial starts too. "" = only the student is waited for.
  std::string trainer = "trainer";
  int trials = 0;  ///< stop after this many trials (0 = the protocol decides)
  /// The wire number of the protocol's first trial (a console that already ran trials in
  /// this session starts the protocol after them).
  uint32_t first_trial = 1;
  double start_wait_s = 10.0;      ///< wait this long for the student's node to appear
  double result_timeout_s = 10.0;  ///< wait this long for the TrialResult after the stop
  /// Pause between trials, and before the first when first_trial > 1 (the people withdraw);
  /// after it the runner waits until every present user's tool is out of contact and at rest
  /// (`start`), and refuses the trial after start.timeout_s with one line naming the user.
  double settle_s = 2.0;
  session::StartGateConfig start;
  /// After a trial's TrialResult, wait this long for eval_logger's correction of it (an
  /// overshoot just after T_simstop); the last result counts.
  double correction_grace_s = 0.5;
  /// Set to true (by another thread) to end the session: the running trial is stopped and
  /// Run() returns. nullptr: runs to the protocol's end.
  const std::atomic<bool>* cancel = nullptr;
};

struct TrialOutcome {
  session::TrialPlan plan;
  bool ended_by_task = false;  ///< T_simstop / overshoot / time limit seen (else our timeout)
  std::string end_event;
  bool has_result = false;
  core::TrialResultMsg result{};
  int corrections = 0;  ///< later results of the same trial that replaced the first
  /// eval_logger flagged it as started in contact: not recorded in the protocol, run again.
  bool excluded = false;
};

class SessionRunner {
 public:
  SessionRunner(const RunnerConfig& c, transport::Participant& participant, std::ostream& out);
  /// Runs the session; `on_trial` (may be empty) after every trial. Returns the number of
  /// trials run. Throws core::InputError when the student never appears, std::runtime_error
  /// when a TrialResult does not come (eval_logger missing) or when a user's tool is not out
  /// of contact and at rest within start.timeout_s before a trial.
  int Run(const std::function<void(const TrialOutcome&)>& on_trial = {});
  const session::Protocol& protocol() const noexcept { return protocol_; }

 private:
  void Send(core::CommandKind kind, uint32_t trial, const std::string& strategy);
  [[nodiscard]] bool Cancelled() const;
  /// Waits for the student's node (core::InputError after start_wait_s). False: cancelled.
  [[nodiscard]] bool AwaitStudent();
  /// Waits until every present user's tool is out of contact and at rest. False: cancelled.
  [[nodiscard]] bool AwaitStartState(uint32_t trial);
  /// Waits for the student's end of task of trial `n` (or the time limit, or a cancel).
  void AwaitTaskEnd(uint32_t n, TrialOutcome& o);
  /// Waits for trial `n`'s TrialResult and its corrections (std::runtime_error: none came).
  void AwaitResult(uint32_t n, TrialOutcome& o);
  /// Prints the trial and records it in the protocol. False: excluded (started in contact).
  [[nodiscard]] bool Score(uint32_t n, TrialOutcome& o);
  RunnerConfig c_;
  std::ostream& out_;
  session::Protocol protocol_;
  std::unique_ptr<transport::Writer<core::TrainingCommandMsg>> commands_;
  std::unique_ptr<transport::QueueReader<core::TrialEventMsg>> events_;
  std::unique_ptr<transport::QueueReader<core::TrialResultMsg>> results_;
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> student_state_;
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> trainer_state_;
  uint64_t seq_ = 0;
  uint32_t excluded_ = 0;  ///< trials left out of the protocol (their wire numbers are used)
  int excluded_in_a_row_ = 0;
  static constexpr int kMaxExcludedInARow = 3;
};

[[nodiscard]] int Main(int argc, char** argv);

}  // namespace hvt::session_runner
