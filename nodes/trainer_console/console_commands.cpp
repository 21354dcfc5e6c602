#include "console_commands.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <vector>

#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"
#include "hvt/session/protocol.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::console {
namespace {

constexpr const char* kEventNames[] = {
    "trial_start",  "sim_start",      "drill_start",     "sim_stop",    "end_point", "overshoot",
    "time_limit",   "trial_stop",     "layer_change",    "peer_lost",   "peer_back", "contact_lost",
    "contact_back", "duplicate_user", "strategy_switch", "model_pause", "model_play"};

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

bool Number(const std::string& t, double& v) {
  try {
    std::size_t used = 0;
    v = std::stod(t, &used);
    return used == t.size() && std::isfinite(v);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

const char* EventName(core::TrialEventKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < std::size(kEventNames) ? kEventNames[i] : "?";
}

std::optional<core::TrialEventKind> EventByName(const std::string& name) noexcept {
  for (std::size_t i = 0; i < std::size(kEventNames); ++i) {
    if (name == kEventNames[i]) return static_cast<core::TrialEventKind>(i);
  }
  return std::nullopt;
}

namespace {

/// One command line split into words, the command being filled and the error of a refusal.
struct Line {
  const std::vector<std::string>& w;
  ConsoleCommand& c;
  std::string& error;
  const char* usage;  ///< the command's row: "strategy NAME [USER]"

  bool Fail(const std::string& why) {
    error = why;
    return false;
  }
  bool Usage() { return Fail(std::string("usage: ") + usage); }
  /// The optional USER as the last word at index i (none, or a name shorter than the field).
  bool UserAt(std::size_t i) {
    if (w.size() > i + 1) return false;
    if (w.size() == i + 1) {
      if (w[i].size() >= core::kNameLength) return false;
      c.user = w[i];
    }
    return true;
  }
};

bool KnownStrategy(const std::string& name) {
  bool known = false;
  for (const auto& n : training::StrategyNames()) known = known || n == name;
  return known;
}

bool ParseStart(Line& l) {
  const auto& w = l.w;
  std::size_t i = 1;
  double n = 0;
  if (w.size() > 1 && (Number(w[1], n) || std::isdigit(static_cast<unsigned char>(w[1][0])))) {
    if (!Number(w[1], n) || n < 1 || n > 1e6 || n != static_cast<uint32_t>(n)) {
      return l.Fail("start: trial number must be a whole number ≥ 1, got '" + w[1] + "'");
    }
    l.c.trial = static_cast<uint32_t>(n);
    i = 2;
  }
  for (; i < w.size(); ++i) {  // the users the start waits for
    if (!core::IsValidUserName(w[i])) {
      return l.Fail("start: '" + core::Printable(w[i]) + "' is not a user name (" +
                    core::kUserNameRule + "); " + "usage: " + l.usage);
    }
    auto& users = l.c.users;
    if (std::find(users.begin(), users.end(), w[i]) == users.end()) users.push_back(w[i]);
  }
  return true;
}

bool ParseNoArgument(Line& l) { return l.w.size() == 1 || l.Fail(l.w[0] + " takes no argument"); }

bool ParseStrategy(Line& l) {
  if (l.w.size() < 2 || !l.UserAt(2)) return l.Usage();
  l.c.name = l.w[1];
  if (!KnownStrategy(l.c.name)) {
    return l.Fail("unknown strategy '" + l.c.name +
                  "'; accepted: " + Join(training::StrategyNames()));
  }
  return true;
}

bool ParseParam(Line& l) {
  if (l.w.size() < 3 || !l.UserAt(3)) return l.Usage();
  l.c.name = l.w[1];
  if (!Number(l.w[2], l.c.value)) {
    return l.Fail("param " + l.c.name + ": '" + l.w[2] + "' is not a number");
  }
  try {
    training::ValidateParameter(l.c.name, l.c.value);
  } catch (const core::InputError& e) {
    return l.Fail(e.what());
  }
  return true;
}

bool ParseCue(Line& l) {
  if (l.w.size() < 2 || !l.UserAt(2)) return l.Usage();
  static const std::pair<const char*, uint32_t> kCues[] = {
      {"larger", training::kCueApplyLarger},
      {"less", training::kCueApplyLess},
      {"much_larger", training::kCueApplyMuchLarger},
      {"much_less", training::kCueApplyMuchLess},
      {"correct", training::kCueCorrect}};
  for (const auto& [n, code] : kCues) {
    if (l.w[1] == n || l.w[1] == std::to_string(code)) l.c.cue = code;
  }
  if (l.c.cue == 0) {
    return l.Fail("unknown cue '" + l.w[1] +
                  "'; accepted: larger, less, much_larger, much_less, correct (or 1-5)");
  }
  return true;
}

bool ParseProtocol(Line& l) {
  const auto& w = l.w;
  if (w.size() < 2 || w.size() > 4) return l.Usage();
  try {
    session::ParseProtocol(w[1]);
  } catch (const core::InputError& e) {
    return l.Fail(e.what());
  }
  l.c.name = w[1];
  if (w.size() >= 3) {
    l.c.strategy = w[2];
    if (!KnownStrategy(l.c.strategy)) {
      return l.Fail("protocol: unknown strategy '" + l.c.strategy +
                    "'; accepted: " + Join(training::StrategyNames()));
    }
  }
  if (w.size() == 4) {
    double n = 0;
    if (!Number(w[3], n) || n < 1 || n > 54 || n != static_cast<uint32_t>(n)) {
      return l.Fail("protocol: TRIALS must be a whole number from 1 to 54, got '" + w[3] + "'");
    }
    l.c.trial = static_cast<uint32_t>(n);  // at most this many trials (0 = the protocol decides)
  }
  return true;
}

bool ParseWait(Line& l) {
  const bool ok =
      l.w.size() == 2 && Number(l.w[1], l.c.value) && l.c.value >= 0 && l.c.value <= 3600;
  return ok || l.Usage();
}

bool ParseWaitEvent(Line& l) {
  const auto& w = l.w;
  if (w.size() < 2 || !l.UserAt(3)) return l.Usage();
  const auto k = EventByName(w[1]);
  if (!k) {
    std::string names;
    for (const char* n : kEventNames) names += (names.empty() ? "" : ", ") + std::string(n);
    return l.Fail("unknown event '" + w[1] + "'; accepted: " + names);
  }
  l.c.event = *k;
  l.c.value = 60.0;
  if (w.size() >= 3 && (!Number(w[2], l.c.value) || l.c.value < 0 || l.c.value > 3600)) {
    return l.Fail("wait_event: timeout must be 0 to 3600 s, got '" + w[2] + "'");
  }
  return true;
}

bool ParseShutdown(Line& l) { return l.UserAt(1) || l.Usage(); }

/// The command table: one row per command (its name, kind, usage and parser); the refusal of
/// an unknown command lists the names from here. What each does: console_commands.hpp.
struct CommandRow {
  const char* name;
  ConsoleCommand::Kind kind;
  const char* usage;
  bool (*parse)(Line&);
};
using Kind = ConsoleCommand::Kind;
constexpr CommandRow kCommands[] = {
    {"start", Kind::kStart, "start [N] [USER...]", ParseStart},
    {"stop", Kind::kStop, "stop", ParseNoArgument},
    {"strategy", Kind::kStrategy, "strategy NAME [USER]", ParseStrategy},
    {"param", Kind::kParam, "param NAME VALUE [USER]", ParseParam},
    {"cue", Kind::kCue, "cue WHAT [USER]", ParseCue},
    {"protocol", Kind::kProtocol, "protocol NAME [STRATEGY [TRIALS]]", ParseProtocol},
    {"end_protocol", Kind::kEndProtocol, "end_protocol", ParseNoArgument},
    {"wait", Kind::kWait, "wait SECONDS (0 to 3600)", ParseWait},
    {"wait_event", Kind::kWaitEvent, "wait_event KIND [SECONDS [USER]]", ParseWaitEvent},
    {"shutdown", Kind::kShutdown, "shutdown [USER]", ParseShutdown},
    {"status", Kind::kStatus, "status", ParseNoArgument},
    {"quit", Kind::kQuit, "quit", ParseNoArgument},
};

}  // namespace

std::optional<ConsoleCommand> ParseLine(const std::string& line, std::string& error) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string t; in >> t;) w.push_back(t);
  ConsoleCommand c;
  if (w.empty() || w[0][0] == '#') return c;  // kNone
  for (const CommandRow& row : kCommands) {
    if (w[0] != row.name) continue;
    c.kind = row.kind;
    Line l{w, c, error, row.usage};
    if (!row.parse(l)) return std::nullopt;
    return c;
  }
  std::string names;
  for (const CommandRow& row : kCommands)
    names += (names.empty() ? "" : ", ") + std::string(row.name);
  error = "unknown command '" + w[0] + "'; accepted: " + names;
  return std::nullopt;
}

}  // namespace hvt::console
