#include "console_app.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/scenes/factory.hpp"
#include "hvt/session_runner/session_runner.hpp"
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
    : c_(c), participant_(p), out_(out) {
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
        u.vendor = m.vendor;
        if (u.samples > 0 && m.sequence_number > u.last_sequence + 1) {
          u.lost += m.sequence_number - u.last_sequence - 1;
        }
        u.last_sequence = m.sequence_number;
        const double lat = static_cast<double>(arrival_ns - m.send_time_ns) * 1e-3;
        u.latency_us = u.samples == 0 ? lat : 0.99 * u.latency_us + 0.01 * lat;
        ++u.samples;
        u.last_arrival_ns = arrival_ns;
        auto g = gates_.try_emplace(u.name, c_.gate).first;
        const auto& v = m.linear_velocity;
        g->second.Observe(static_cast<double>(arrival_ns) * 1e-9, m.scene_state,
                          std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
        if (sink_) sink_(m, arrival_ns);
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
  cancel_protocol_ = true;
  if (protocol_thread_.joinable()) protocol_thread_.join();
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
        if (e->trial > trial_.load()) trial_ = e->trial;  // a protocol's trials count too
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
      // eval_logger corrects a result once (an overshoot just after T_simstop): replace it.
      auto same = std::find_if(seen_results_.begin(), seen_results_.end(), [&](const auto& x) {
        return x.trial == r->trial && core::TextView(x.user_name) == core::TextView(r->user_name);
      });
      if (same != seen_results_.end()) {
        *same = *r;
      } else {
        seen_results_.push_back(*r);
      }
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::map<std::string, UserSeen> ConsoleApp::Users() const {
  std::lock_guard<std::mutex> lock(mu_);
  return users_;
}

std::vector<core::TrialResultMsg> ConsoleApp::Results() const {
  std::lock_guard<std::mutex> lock(mu_);
  return seen_results_;
}

std::vector<core::TrialEventMsg> ConsoleApp::Events(std::size_t n) const {
  std::lock_guard<std::mutex> lock(mu_);
  const std::size_t from = seen_events_.size() > n ? seen_events_.size() - n : 0;
  return {seen_events_.begin() + static_cast<std::ptrdiff_t>(from), seen_events_.end()};
}

uint32_t ConsoleApp::trial() const { return trial_.load(); }

void ConsoleApp::SetSampleSink(
    std::function<void(const core::HapticStateMsg&, int64_t arrival_ns)> sink) {
  std::lock_guard<std::mutex> lock(mu_);
  sink_ = std::move(sink);
}

void ConsoleApp::Status() {
  const auto users = Users();
  std::lock_guard<std::mutex> lock(mu_);
  out_ << "users: " << users.size() << ", trial " << trial_.load() << ", commands sent "
       << sent_.load() << ", refused " << refused_.load() << "\n";
  for (const auto& [name, u] : users) {
    char b[192];
    std::snprintf(b, sizeof b, "  %-15s %-7s %-10s samples %-8llu lost %-6llu one-way %.0f µs",
                  name.c_str(), RoleName(u.role), transport::WireVendorName(u.vendor),
                  static_cast<unsigned long long>(u.samples),
                  static_cast<unsigned long long>(u.lost), u.latency_us);
    out_ << b << "\n";
  }
  out_.flush();
}

bool ConsoleApp::WaitEvent(core::TrialEventKind k, double seconds, const std::string& user) {
  std::unique_lock<std::mutex> lock(mu_);
  // In a trial this console started, the trial's events seen before the wait count too: in
  // `wait_event sim_stop 40 student` then `wait_event sim_stop 30 trainer` the model may have
  // reached its end point first (found by the Chain test).
  const uint64_t from = trial_events_from_ != UINT64_MAX ? trial_events_from_ : events_seen_total_;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6));
  return cv_.wait_until(lock, deadline, [&] {
    if (stop_) return true;
    const uint64_t fresh = events_seen_total_ - from;
    for (std::size_t i = 0; i < std::min<uint64_t>(fresh, seen_events_.size()); ++i) {
      const auto& e = seen_events_[seen_events_.size() - 1 - i];
      if (e.kind == k && (trial_ == 0 || e.trial == trial_) &&
          (user.empty() || core::NameView(e.user_name) == user)) {
        return true;
      }
    }
    return false;
  });
}

std::string ConsoleApp::AwaitStartState(const ConsoleCommand& c, uint32_t trial) {
  const std::vector<std::string>& named = c.users.empty() ? c_.users : c.users;
  const std::string what = "start " + std::to_string(trial);
  const int64_t window_ns = static_cast<int64_t>(c_.present_within_s * 1e9);
  auto present = [&](const UserSeen& u, int64_t now) {
    return u.samples > 0 && now - u.last_arrival_ns <= window_ns;
  };
  using Clock = std::chrono::steady_clock;
  auto until = [](double s) {
    return Clock::now() + std::chrono::microseconds(static_cast<int64_t>(s * 1e6));
  };
  bool said = false;
  // 1. The users named (or any one user) are present.
  for (const auto deadline = until(c_.start_wait_s);;) {
    std::string missing;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const int64_t now = core::MonotonicNs();
      if (named.empty()) {
        bool any = false;
        for (const auto& [name, u] : users_) any = any || present(u, now);
        if (!any) missing = "a user";
      }
      for (const auto& n : named) {
        const auto it = users_.find(n);
        if (it == users_.end() || !present(it->second, now)) {
          missing += (missing.empty() ? "'" : ", '") + n + "'";
        }
      }
      if (!missing.empty() && !said) {
        out_ << what << ": waiting for " << (named.empty() ? "a user" : missing) << " (up to "
             << c_.start_wait_s << " s)" << std::endl;
        said = true;
      }
    }
    if (missing.empty()) break;
    if (Clock::now() >= deadline) {
      return what + ": no HapticState from " + (named.empty() ? "any user" : missing) + " within " +
             core::FormatNumber(c_.start_wait_s) + " s (--start-wait)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // 2. Every present user's tool is out of contact and at rest (session::StartGate).
  said = false;
  for (const auto deadline = until(c_.gate.timeout_s);;) {
    std::string user, why;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const int64_t now = core::MonotonicNs();
      for (const auto& [name, u] : users_) {
        if (!present(u, now)) continue;
        const auto g = gates_.find(name);
        if (g == gates_.end() || !g->second.ready()) {
          user = name;
          why = g == gates_.end() ? "nothing received" : g->second.Why();
          break;
        }
      }
      if (!user.empty() && !said) {
        out_ << what << ": waiting for '" << user << "' to be out of contact and at rest (" << why
             << ")" << std::endl;
        said = true;
      }
    }
    if (user.empty()) return "";
    if (Clock::now() >= deadline) {
      return what + ": '" + user + "' is not out of contact and at rest after " +
             core::FormatNumber(c_.gate.timeout_s) + " s (--rest-wait): " + why;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::string ConsoleApp::Execute(const ConsoleCommand& c) {
  if (c.kind == ConsoleCommand::Kind::kStart && !Protocol().running) {
    // Wait outside exec_mu_: the dashboard's cues and strategy switches still go out meanwhile.
    const uint32_t next = c.trial != 0 ? c.trial : trial_.load() + 1;
    if (std::string why = AwaitStartState(c, next); !why.empty()) return why;
  }
  std::lock_guard<std::mutex> exec(exec_mu_);
  core::TrainingCommandMsg m;
  m.sequence_number = ++seq_;
  core::SetText(m.target_user, c.user);
  switch (c.kind) {
    case ConsoleCommand::Kind::kStart:
    case ConsoleCommand::Kind::kStop:
      // The protocol's runner starts and stops its own trials: a second voice would start a
      // trial the protocol does not score, or stop the one it is waiting for.
      if (Protocol().running)
        return "a protocol is running: it starts and stops the trials; "
               "end_protocol first";
      if (c.kind == ConsoleCommand::Kind::kStart) {
        trial_ = c.trial != 0 ? c.trial : trial_.load() + 1;
        m.kind = core::CommandKind::kStartTrial;
      } else {
        m.kind = core::CommandKind::kStopTrial;
      }
      m.trial = trial_;
      manual_trial_open_ = c.kind == ConsoleCommand::Kind::kStart;
      {
        std::lock_guard<std::mutex> lock(mu_);
        trial_events_from_ = manual_trial_open_ ? events_seen_total_ : UINT64_MAX;
      }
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
    case ConsoleCommand::Kind::kShutdown:
      m.kind = core::CommandKind::kShutdown;
      break;
    case ConsoleCommand::Kind::kStatus:
      Status();
      return "";
    case ConsoleCommand::Kind::kProtocol:
      return StartProtocol(c);
    case ConsoleCommand::Kind::kEndProtocol: {
      if (!Protocol().running) return "no protocol is running";
      cancel_protocol_ = true;
      return "";
    }
    default:
      return "";
  }
  return Send(m) ? "" : "the command could not be written";
}

bool ConsoleApp::Send(core::TrainingCommandMsg& m) {
  m.send_time_ns = core::MonotonicNs();
  if (!commands_->Write(m)) return false;
  ++sent_;
  return true;
}

ProtocolProgress ConsoleApp::Protocol() const {
  std::lock_guard<std::mutex> lock(mu_);
  return progress_;
}

std::string ConsoleApp::StartProtocol(const ConsoleCommand& c) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (progress_.running) return "a protocol is running; end_protocol first";
  }
  if (protocol_thread_.joinable()) protocol_thread_.join();
  if (manual_trial_open_) {  // a trial started by hand is stopped first, and says so
    core::TrainingCommandMsg m;
    m.sequence_number = ++seq_;
    m.kind = core::CommandKind::kStopTrial;
    m.trial = trial_;
    if (!Send(m)) return "the open trial's stop could not be written";
    manual_trial_open_ = false;
    std::lock_guard<std::mutex> lock(mu_);
    out_ << "trial " << trial_.load() << " stopped: the protocol runs its own trials" << std::endl;
  }
  session_runner::RunnerConfig rc;
  rc.protocol.kind = session::ParseProtocol(c.name);
  if (!c.strategy.empty()) {
    rc.protocol.strategy = c.strategy;
  } else if (rc.protocol.kind == session::ProtocolKind::kMultiUser) {
    rc.protocol.strategy = "fvl";  // a person as the trainer
  }
  rc.student = c_.student;
  rc.trials = static_cast<int>(c.trial);
  rc.first_trial = trial_.load() + 1;
  rc.settle_s = c_.settle_s;
  rc.result_timeout_s = c_.result_timeout_s;
  rc.cancel = &cancel_protocol_;
  cancel_protocol_ = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    progress_ = ProtocolProgress{};
    progress_.active = progress_.running = true;
    progress_.name = c.name;
    progress_.strategy = rc.protocol.strategy;
    progress_.max_trials = rc.protocol.max_trials;
    progress_.phase = session::PhaseName(session::Phase::kPre);
    out_ << "protocol " << c.name << " (" << rc.protocol.strategy << ") for '" << c_.student
         << "' started" << std::endl;
  }
  protocol_thread_ = std::thread([this, rc, c] {
    std::ostringstream runner_out;  // the console prints its own lines, under its lock
    std::string reason;
    try {
      session_runner::SessionRunner runner(rc, participant_, runner_out);
      runner.Run([&](const session_runner::TrialOutcome& o) {
        std::lock_guard<std::mutex> lock(mu_);
        progress_.trial = o.plan.trial;
        progress_.L.push_back(o.result.skill_level);
        progress_.phases.push_back(session::PhaseName(o.plan.phase));
        progress_.check_average = runner.protocol().CheckAverage();
        const session::TrialPlan next = runner.protocol().Next();
        progress_.phase = session::PhaseName(next.done ? o.plan.phase : next.phase);
        char b[200];
        std::snprintf(b, sizeof b, "protocol trial %d  %-8s %-12s L = %5.1f %%", o.plan.trial,
                      session::PhaseName(o.plan.phase), o.plan.strategy.c_str(),
                      o.result.skill_level);
        out_ << b << std::endl;
      });
      const session::TrialPlan last = runner.protocol().Next();
      reason = cancel_protocol_.load() ? "ended by the trainer"
               : last.done             ? last.reason
                           : "stopped after the " + std::to_string(c.trial) + " trial(s) asked for";
    } catch (const std::exception& e) {
      reason = e.what();
    }
    std::lock_guard<std::mutex> lock(mu_);
    progress_.running = false;
    progress_.reason = reason;
    out_ << "protocol " << progress_.name << " ended: " << reason << std::endl;
  });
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
      if (!WaitEvent(c->event, c->value, c->user)) {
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

}  // namespace hvt::console
