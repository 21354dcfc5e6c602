#pragma once
/// trainer_console's terminal mode: the trainer at a terminal, or a script, drives a session
/// with line commands (console_commands.hpp). Commands leave as TrainingCommand and Cue
/// (reliable); the console shows the users present (name, role, one-way latency, loss), every
/// TrialEvent and every TrialResult as they arrive.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "console_commands.hpp"
#include "hvt/session/start_gate.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::console {

struct ConsoleConfig {
  std::string student = "student";  ///< default target of cues and the protocol's student
  double settle_s = 2.0;            ///< protocol: pause between trials
  double result_timeout_s = 10.0;   ///< protocol: wait this long for eval_logger's TrialResult
  /// `start`: the users it waits for when the line names none (empty: any one user).
  std::vector<std::string> users;
  /// `start`: wait this long for the users to be present (their HapticState received) [s].
  double start_wait_s = 10.0;
  /// `start`: then wait up to gate.timeout_s until every present user's tool is out of
  /// contact and at rest (scene_state 0, |v| < gate.max_speed_mps for gate.rest_s).
  session::StartGateConfig gate;  // 30 s, as the session runner
  /// A user is present while his last HapticState is at most this old [s].
  double present_within_s = 1.0;
};

/// A protocol the console runs (`protocol NAME [STRATEGY]`), as the dashboard shows it.
struct ProtocolProgress {
  bool active = false;   ///< one was started in this console
  bool running = false;  ///< still running
  std::string name, strategy, phase, reason;
  int trial = 0, max_trials = 0;
  double check_average = -1.0;  ///< trainer-model: L_avg of the best 5 of the last 6 checks
  std::vector<double> L;        ///< skill level of every trial so far [%]
  std::vector<std::string> phases;
};

struct UserSeen {
  std::string name;
  core::WireRole role = core::WireRole::kStudent;
  uint8_t vendor = 0;  ///< the user's DDS (HapticState.vendor, transport::WireVendorName)
  uint64_t samples = 0, lost = 0, last_sequence = 0;
  double latency_us = 0.0;      ///< one-way, smoothed (same host: monotonic clocks agree)
  int64_t last_arrival_ns = 0;  ///< core::MonotonicNs of the last HapticState
};

class ConsoleApp {
 public:
  ConsoleApp(const ConsoleConfig& c, transport::Participant& participant, std::ostream& out);
  ~ConsoleApp();
  /// Runs line commands until `quit` or end of input. Returns 0, or 2 when a line was refused
  /// and the input is not a terminal (a script with an error).
  [[nodiscard]] int Run(std::istream& in, bool interactive);
  /// Executes one parsed command (not wait/quit). Returns "" or the reason it was refused.
  [[nodiscard]] std::string Execute(const ConsoleCommand& c);
  std::map<std::string, UserSeen> Users() const;
  /// Every TrialResult so far, and the last `n` TrialEvents (oldest first).
  std::vector<core::TrialResultMsg> Results() const;
  std::vector<core::TrialEventMsg> Events(std::size_t n) const;
  uint32_t trial() const;
  ProtocolProgress Protocol() const;
  /// Called on the DDS receive thread with every HapticState (the dashboard's live plots).
  /// Must not block: the web layer only appends to a bounded queue.
  void SetSampleSink(std::function<void(const core::HapticStateMsg&, int64_t arrival_ns)> sink);
  uint64_t sent() const { return sent_; }
  uint64_t refused() const { return refused_; }

 private:
  void Watch();
  bool WaitEvent(core::TrialEventKind k, double seconds, const std::string& user = "");
  void Status();
  [[nodiscard]] std::string StartProtocol(const ConsoleCommand& c);
  /// `start`: waits until the users are present and every present user's tool is out of
  /// contact and at rest. Returns "" or the one-line reason the start is refused.
  [[nodiscard]] std::string AwaitStartState(const ConsoleCommand& c, uint32_t trial);
  /// Stamps and writes a command (under exec_mu_); false if it could not be written.
  bool Send(core::TrainingCommandMsg& m);
  ConsoleConfig c_;
  transport::Participant& participant_;
  std::ostream& out_;
  std::unique_ptr<transport::Writer<core::TrainingCommandMsg>> commands_;
  std::unique_ptr<transport::Writer<core::CueMsg>> cues_;
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> states_;
  std::unique_ptr<transport::QueueReader<core::TrialEventMsg>> events_;
  std::unique_ptr<transport::QueueReader<core::TrialResultMsg>> results_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, UserSeen> users_;
  std::map<std::string, session::StartGate> gates_;  // per user, fed from HapticState
  std::deque<core::TrialEventMsg> seen_events_;
  std::vector<core::TrialResultMsg> seen_results_;
  std::function<void(const core::HapticStateMsg&, int64_t)> sink_;
  uint64_t events_seen_total_ = 0;
  // Under mu_: events_seen_total_ when this console's `start` opened the trial (a wait_event in
  // it also counts the trial's events seen before the wait); UINT64_MAX when none is open.
  uint64_t trial_events_from_ = UINT64_MAX;
  std::mutex exec_mu_;  // Execute: the terminal and the browsers' requests, one at a time
  uint64_t seq_ = 0;
  bool manual_trial_open_ = false;  // under exec_mu_: `start` sent, no `stop` yet
  std::atomic<uint64_t> sent_{0}, refused_{0};
  std::atomic<uint32_t> trial_{0};
  bool stop_ = false;
  std::thread watcher_;
  ProtocolProgress progress_;  // under mu_
  std::atomic<bool> cancel_protocol_{false};
  std::thread protocol_thread_;
};

}  // namespace hvt::console
