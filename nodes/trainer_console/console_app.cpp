#include "console_app.hpp"

#include <unistd.h>

#include <chrono>
#include <iostream>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::console {
namespace {

const char* RoleName(core::WireRole r) {
  return r == core::WireRole::kTrainer ? "trainer"
         : r == core::WireRole::kModel ? "model"
                                       : "student";
}

}  // namespace

ConsoleApp::ConsoleApp(const ConsoleConfig& c, transport::Participant& p, std::ostream& out)
    : c_(c), out_(out) {
  commands_ = std::make_unique<transport::Writer<core::TrainingCommandMsg>>(
      p, transport::kTrainingCommandTopic);
  cues_ = std::make_unique<transport::Writer<core::CueMsg>>(p, transport::kCueTopic);
  transport::EndpointOptions all;
  all.partitions = {transport::kAllStatePartitions};
  states_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
      p, transport::kHapticStateTopic,
      [this](const core::HapticStateMsg& m, int64_t arrival_ns) {
        std::lock_guard<std::mutex> lock(mu_);
        UserSeen& u = users_[std::string(core::TextView(m.user_name))];
        u.name = std::string(core::TextView(m.user_name));
        u.role = m.role;
        if (u.samples > 0 && m.sequence_number > u.last_sequence + 1) {
          u.lost += m.sequence_number - u.last_sequence - 1;
        }
        u.last_sequence = m.sequence_number;
        const double lat = static_cast<double>(arrival_ns - m.send_time_ns) * 1e-3;
        u.latency_us = u.samples == 0 ? lat : 0.99 * u.latency_us + 0.01 * lat;
        ++u.samples;
        return false;  // the table is all the console keeps
      },
      all);
  events_ =
      std::make_unique<transport::QueueReader<core::TrialEventMsg>>(p, transport::kTrialEventTopic);
  results_ = std::make_unique<transport::QueueReader<core::TrialResultMsg>>(
      p, transport::kTrialResultTopic);
  watcher_ = std::thread([this] { Watch(); });
}

ConsoleApp::~ConsoleApp() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (watcher_.joinable()) watcher_.join();
}

void ConsoleApp::Watch() {
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stop_) return;
    }
    bool any = false;
    while (auto e = events_->TryPop()) {
      any = true;
      char b[200];
      std::snprintf(b, sizeof b, "event  %-15s trial %-3u %-15s t=%.3f s  F=%.1f N",
                    std::string(core::TextView(e->user_name)).c_str(), e->trial, EventName(e->kind),
                    e->trial_time, e->force);
      {
        std::lock_guard<std::mutex> lock(mu_);
        out_ << b << std::endl;
        seen_events_.push_back(*e);
        if (seen_events_.size() > 256) seen_events_.pop_front();
        ++events_seen_total_;
      }
      cv_.notify_all();
    }
    while (auto r = results_->TryPop()) {
      any = true;
      char b[200];
      std::snprintf(b, sizeof b, "result %-15s trial %-3u L=%.1f %%  D_ts=%.3f  %s",
                    std::string(core::TextView(r->user_name)).c_str(), r->trial, r->skill_level,
                    r->distance, r->success ? "success" : "not yet");
      std::lock_guard<std::mutex> lock(mu_);
      out_ << b << std::endl;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::map<std::string, UserSeen> ConsoleApp::Users() const {
  std::lock_guard<std::mutex> lock(mu_);
  return users_;
}

void ConsoleApp::Status() {
  const auto users = Users();
  std::lock_guard<std::mutex> lock(mu_);
  out_ << "users: " << users.size() << ", trial " << trial_ << ", commands sent " << sent_
       << ", refused " << refused_ << "\n";
  for (const auto& [name, u] : users) {
    char b[160];
    std::snprintf(b, sizeof b, "  %-15s %-7s samples %-8llu lost %-6llu one-way %.0f µs",
                  name.c_str(), RoleName(u.role), static_cast<unsigned long long>(u.samples),
                  static_cast<unsigned long long>(u.lost), u.latency_us);
    out_ << b << "\n";
  }
  out_.flush();
}

bool ConsoleApp::WaitEvent(core::TrialEventKind k, double seconds) {
  std::unique_lock<std::mutex> lock(mu_);
  const uint64_t from = events_seen_total_;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6));
  return cv_.wait_until(lock, deadline, [&] {
    if (stop_) return true;
    const uint64_t fresh = events_seen_total_ - from;
    for (std::size_t i = 0; i < std::min<uint64_t>(fresh, seen_events_.size()); ++i) {
      const auto& e = seen_events_[seen_events_.size() - 1 - i];
      if (e.kind == k && (trial_ == 0 || e.trial == trial_)) return true;
    }
    return false;
  });
}

std::string ConsoleApp::Execute(const ConsoleCommand& c) {
  core::TrainingCommandMsg m;
  m.sequence_number = ++seq_;
  core::SetText(m.target_user, c.user);
  switch (c.kind) {
    case ConsoleCommand::Kind::kStart:
      trial_ = c.trial != 0 ? c.trial : trial_ + 1;
      m.kind = core::CommandKind::kStartTrial;
      m.trial = trial_;
      break;
    case ConsoleCommand::Kind::kStop:
      m.kind = core::CommandKind::kStopTrial;
      m.trial = trial_;
      break;
    case ConsoleCommand::Kind::kStrategy:
      m.kind = core::CommandKind::kSetStrategy;
      core::SetText(m.strategy, c.name);
      break;
    case ConsoleCommand::Kind::kParam:
      m.kind = core::CommandKind::kSetParameter;
      core::SetText(m.parameter, c.name);
      m.value = c.value;
      break;
    case ConsoleCommand::Kind::kCue: {
      core::CueMsg q;
      q.sequence_number = seq_;
      q.send_time_ns = core::MonotonicNs();
      core::SetText(q.target_user, c.user.empty() ? c_.student : c.user);
      q.kind = core::CueKind::kVerbal;
      q.code = c.cue;
      q.intensity = 1.0;
      core::SetText(q.text, training::CueText(c.cue));
      if (!cues_->Write(q)) return "the cue could not be written";
      ++sent_;
      return "";
    }
    case ConsoleCommand::Kind::kStatus:
      Status();
      return "";
    default:
      return "";
  }
  m.send_time_ns = core::MonotonicNs();
  if (!commands_->Write(m)) return "the command could not be written";
  ++sent_;
  return "";
}

int ConsoleApp::Run(std::istream& in, bool interactive) {
  int rc = 0;
  for (std::string line; std::getline(in, line);) {
    std::string error;
    const auto c = ParseLine(line, error);
    if (!c) {
      ++refused_;
      out_ << "refused: " << error << std::endl;
      if (!interactive) rc = 2;
      continue;
    }
    if (c->kind == ConsoleCommand::Kind::kQuit) break;
    if (c->kind == ConsoleCommand::Kind::kWait) {
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(c->value * 1e6)));
      continue;
    }
    if (c->kind == ConsoleCommand::Kind::kWaitEvent) {
      if (!WaitEvent(c->event, c->value)) {
        out_ << "timeout: no " << EventName(c->event) << " within " << c->value << " s"
             << std::endl;
        if (!interactive) rc = 2;
      }
      continue;
    }
    if (const std::string why = Execute(*c); !why.empty()) {
      ++refused_;
      out_ << "refused: " << why << std::endl;
      if (!interactive) rc = 2;
    }
  }
  // Reliable samples still in flight when the script ends: give them a moment to leave.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return rc;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "trainer_console: the trainer's console. In terminal mode (--no-http) it reads line\n"
      "commands on stdin (start [N], stop, strategy NAME [USER], param NAME VALUE [USER],\n"
      "cue WHAT [USER], wait S, wait_event KIND [S], status, quit), sends them as\n"
      "TrainingCommand / Cue (reliable), and prints the users present, every TrialEvent and\n"
      "every TrialResult.",
      "trainer_console"};
  cli::TransportOptions net;
  ConsoleConfig c;
  bool no_http = false;
  app.add_flag("--no-http", no_http, "terminal mode: line commands on stdin (the only mode yet)");
  app.add_option("--student", c.student, "the student's user name (target of cues)")
      ->capture_default_str();
  net.AddTo(app);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  return cli::Guarded("trainer_console", [&]() -> int {
    if (!no_http) {
      throw core::InputError(
          "the browser dashboard is not built yet; run the terminal mode with --no-http");
    }
    auto participant = transport::CreateParticipant(net.ToConfig("trainer_console", "console"));
    ConsoleApp console(c, *participant, std::cout);
    return console.Run(std::cin, isatty(0) != 0);
  });
}

}  // namespace hvt::console
