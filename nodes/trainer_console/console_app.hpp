#pragma once
/// trainer_console's terminal mode: the trainer at a terminal, or a script, drives a session
/// with line commands (console_commands.hpp). Commands leave as TrainingCommand and Cue
/// (reliable); the console shows the users present (name, role, one-way latency, loss), every
/// TrialEvent and every TrialResult as they arrive.

#include <condition_variable>
#include <deque>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "console_commands.hpp"
#include "hvt/transport/typed.hpp"

namespace hvt::console {

struct ConsoleConfig {
  std::string student = "student";  ///< default target of cues
};

struct UserSeen {
  std::string name;
  core::WireRole role = core::WireRole::kStudent;
  uint64_t samples = 0, lost = 0, last_sequence = 0;
  double latency_us = 0.0;  ///< one-way, smoothed (same host: monotonic clocks agree)
};

class ConsoleApp {
 public:
  ConsoleApp(const ConsoleConfig& c, transport::Participant& participant, std::ostream& out);
  ~ConsoleApp();
  /// Runs line commands until `quit` or end of input. Returns 0, or 2 when a line was refused
  /// and the input is not a terminal (a script with an error).
  int Run(std::istream& in, bool interactive);
  /// Executes one parsed command (not wait/quit). Returns "" or the reason it was refused.
  std::string Execute(const ConsoleCommand& c);
  std::map<std::string, UserSeen> Users() const;
  uint64_t sent() const { return sent_; }
  uint64_t refused() const { return refused_; }

 private:
  void Watch();
  bool WaitEvent(core::TrialEventKind k, double seconds);
  void Status();
  ConsoleConfig c_;
  std::ostream& out_;
  std::unique_ptr<transport::Writer<core::TrainingCommandMsg>> commands_;
  std::unique_ptr<transport::Writer<core::CueMsg>> cues_;
  std::unique_ptr<transport::LatestReader<core::HapticStateMsg>> states_;
  std::unique_ptr<transport::QueueReader<core::TrialEventMsg>> events_;
  std::unique_ptr<transport::QueueReader<core::TrialResultMsg>> results_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, UserSeen> users_;
  std::deque<core::TrialEventMsg> seen_events_;
  uint64_t events_seen_total_ = 0;
  uint64_t seq_ = 0, sent_ = 0, refused_ = 0;
  uint32_t trial_ = 0;
  bool stop_ = false;
  std::thread watcher_;
};

/// main(): flags, then Run() on stdin.
int Main(int argc, char** argv);

}  // namespace hvt::console
