#pragma once
/// The trainer console's line commands (terminal mode, scripts): parsed and validated here,
/// before anything leaves as a TrainingCommand or Cue. A refused line is never forwarded.
///
///   start [N] [USER...]       start trial N (default: the next one) once every USER (default:
///                             the console's --users, else any one user) is present and every
///                             present user's tool is out of contact and at rest (bounded)
///   stop                      stop the running trial
///   strategy NAME [USER]      switch the training strategy (every user, or USER)
///   param NAME VALUE [USER]   set a strategy parameter
///   cue WHAT [USER]           verbal cue to the student (larger | less | much_larger |
///                             much_less | correct, or its code 1-5)
///   protocol NAME [STRATEGY [TRIALS]]
///                             run a session protocol (multi-user | trainer-model | control)
///                             with the group's STRATEGY, at most TRIALS trials (default: the
///                             protocol decides); the console then starts and stops the
///                             trials and waits for eval_logger's TrialResults
///   end_protocol              end the running protocol (its running trial is stopped)
///   wait SECONDS              pause the script
///   wait_event KIND [SECONDS [USER]]
///                             wait for a TrialEvent (sim_start, drill_start, sim_stop,
///                             overshoot, time_limit, trial_start, trial_stop, ...) of the
///                             current trial, from any user or from USER
///   shutdown [USER]           end the haptic nodes (every user, or USER)
///   status                    print the users present and the last events
///   quit                      leave
/// Empty lines and lines starting with '#' are ignored.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hvt/core/messages.hpp"

namespace hvt::console {

struct ConsoleCommand {
  enum class Kind {
    kNone,
    kStart,
    kStop,
    kStrategy,
    kParam,
    kCue,
    kProtocol,
    kEndProtocol,
    kWait,
    kWaitEvent,
    kShutdown,
    kStatus,
    kQuit
  };
  Kind kind = Kind::kNone;
  std::string name;                ///< strategy / parameter / protocol name
  std::string strategy;            ///< protocol: the group's strategy ("" = the protocol's default)
  std::vector<std::string> users;  ///< start: the users it waits for (none: the default)
  std::string user;                ///< target user ("" = every user; cue: the default student;
                                   ///< wait_event: the event's user, "" = any)
  double value = 0.0;              ///< parameter value / seconds to wait
  uint32_t trial = 0;              ///< start: 0 = the next trial
  uint32_t cue = 0;                ///< cue code
  core::TrialEventKind event = core::TrialEventKind::kTrialStart;
};

/// Parses one line. Returns the command, or nullopt and sets `error` to one line naming the
/// problem and the accepted values.
std::optional<ConsoleCommand> ParseLine(const std::string& line, std::string& error);

/// "sim_stop" for a TrialEventKind.
const char* EventName(core::TrialEventKind k) noexcept;
/// The kind of a name, nullopt if unknown.
std::optional<core::TrialEventKind> EventByName(const std::string& name) noexcept;

}  // namespace hvt::console
