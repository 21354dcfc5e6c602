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

std::optional<ConsoleCommand> ParseLine(const std::string& line, std::string& error) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string t; in >> t;) w.push_back(t);
  ConsoleCommand c;
  if (w.empty() || w[0][0] == '#') return c;  // kNone
  const std::string& verb = w[0];
  auto fail = [&](const std::string& why) -> std::optional<ConsoleCommand> {
    error = why;
    return std::nullopt;
  };
  auto user_at = [&](std::size_t i) -> bool {
    if (w.size() > i + 1) return false;
    if (w.size() == i + 1) {
      if (w[i].size() >= core::kNameLength) return false;
      c.user = w[i];
    }
    return true;
  };
  if (verb == "start") {
    c.kind = ConsoleCommand::Kind::kStart;
    std::size_t i = 1;
    double n = 0;
    if (w.size() > 1 && (Number(w[1], n) || std::isdigit(static_cast<unsigned char>(w[1][0])))) {
      if (!Number(w[1], n) || n < 1 || n > 1e6 || n != static_cast<uint32_t>(n)) {
        return fail("start: trial number must be a whole number ≥ 1, got '" + w[1] + "'");
      }
      c.trial = static_cast<uint32_t>(n);
      i = 2;
    }
    for (; i < w.size(); ++i) {  // the users the start waits for
      if (!core::IsValidUserName(w[i])) {
        return fail("start: '" + core::Printable(w[i]) + "' is not a user name (" +
                    core::kUserNameRule + "); usage: start [N] [USER...]");
      }
      if (std::find(c.users.begin(), c.users.end(), w[i]) == c.users.end()) c.users.push_back(w[i]);
    }
    return c;
  }
  if (verb == "stop") {
    if (w.size() != 1) return fail("stop takes no argument");
    c.kind = ConsoleCommand::Kind::kStop;
    return c;
  }
  if (verb == "strategy") {
    c.kind = ConsoleCommand::Kind::kStrategy;
    if (w.size() < 2 || !user_at(2)) return fail("usage: strategy NAME [USER]");
    c.name = w[1];
    bool known = false;
    for (const auto& n : training::StrategyNames()) known = known || n == c.name;
    if (!known) {
      return fail("unknown strategy '" + c.name +
                  "'; accepted: " + Join(training::StrategyNames()));
    }
    return c;
  }
  if (verb == "param") {
    c.kind = ConsoleCommand::Kind::kParam;
    if (w.size() < 3 || !user_at(3)) return fail("usage: param NAME VALUE [USER]");
    c.name = w[1];
    if (!Number(w[2], c.value)) return fail("param " + c.name + ": '" + w[2] + "' is not a number");
    try {
      training::ValidateParameter(c.name, c.value);
    } catch (const core::InputError& e) {
      return fail(e.what());
    }
    return c;
  }
  if (verb == "cue") {
    c.kind = ConsoleCommand::Kind::kCue;
    if (w.size() < 2 || !user_at(2)) return fail("usage: cue WHAT [USER]");
    static const std::pair<const char*, uint32_t> kCues[] = {
        {"larger", training::kCueApplyLarger},
        {"less", training::kCueApplyLess},
        {"much_larger", training::kCueApplyMuchLarger},
        {"much_less", training::kCueApplyMuchLess},
        {"correct", training::kCueCorrect}};
    for (const auto& [n, code] : kCues) {
      if (w[1] == n || w[1] == std::to_string(code)) c.cue = code;
    }
    if (c.cue == 0) {
      return fail("unknown cue '" + w[1] +
                  "'; accepted: larger, less, much_larger, much_less, correct (or 1-5)");
    }
    return c;
  }
  if (verb == "protocol") {
    c.kind = ConsoleCommand::Kind::kProtocol;
    if (w.size() < 2 || w.size() > 4) return fail("usage: protocol NAME [STRATEGY [TRIALS]]");
    try {
      session::ParseProtocol(w[1]);
    } catch (const core::InputError& e) {
      return fail(e.what());
    }
    c.name = w[1];
    if (w.size() >= 3) {
      c.strategy = w[2];
      bool known = false;
      for (const auto& n : training::StrategyNames()) known = known || n == c.strategy;
      if (!known) {
        return fail("protocol: unknown strategy '" + c.strategy +
                    "'; accepted: " + Join(training::StrategyNames()));
      }
    }
    if (w.size() == 4) {
      double n = 0;
      if (!Number(w[3], n) || n < 1 || n > 54 || n != static_cast<uint32_t>(n)) {
        return fail("protocol: TRIALS must be a whole number from 1 to 54, got '" + w[3] + "'");
      }
      c.trial = static_cast<uint32_t>(n);  // at most this many trials (0 = the protocol decides)
    }
    return c;
  }
  if (verb == "end_protocol") {
    if (w.size() != 1) return fail("end_protocol takes no argument");
    c.kind = ConsoleCommand::Kind::kEndProtocol;
    return c;
  }
  if (verb == "wait") {
    c.kind = ConsoleCommand::Kind::kWait;
    if (w.size() != 2 || !Number(w[1], c.value) || c.value < 0 || c.value > 3600) {
      return fail("usage: wait SECONDS (0 to 3600)");
    }
    return c;
  }
  if (verb == "wait_event") {
    c.kind = ConsoleCommand::Kind::kWaitEvent;
    if (w.size() < 2 || !user_at(3)) return fail("usage: wait_event KIND [SECONDS [USER]]");
    const auto k = EventByName(w[1]);
    if (!k) {
      std::string names;
      for (const char* n : kEventNames) names += (names.empty() ? "" : ", ") + std::string(n);
      return fail("unknown event '" + w[1] + "'; accepted: " + names);
    }
    c.event = *k;
    c.value = 60.0;
    if (w.size() >= 3 && (!Number(w[2], c.value) || c.value < 0 || c.value > 3600)) {
      return fail("wait_event: timeout must be 0 to 3600 s, got '" + w[2] + "'");
    }
    return c;
  }
  if (verb == "shutdown") {
    c.kind = ConsoleCommand::Kind::kShutdown;
    if (!user_at(1)) return fail("usage: shutdown [USER]");
    return c;
  }
  if (verb == "status" || verb == "quit") {
    if (w.size() != 1) return fail(verb + " takes no argument");
    c.kind = verb == "status" ? ConsoleCommand::Kind::kStatus : ConsoleCommand::Kind::kQuit;
    return c;
  }
  return fail("unknown command '" + verb +
              "'; accepted: start, stop, strategy, param, cue, protocol, end_protocol, wait, "
              "wait_event, shutdown, status, quit");
}

}  // namespace hvt::console
