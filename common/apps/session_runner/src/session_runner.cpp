#include "hvt/session_runner/session_runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/core/error.hpp"
#include "hvt/session_runner/study.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::session_runner {
// The protocols (hvt::session) this runner drives.
using session::ParseProtocol;
using session::PhaseName;
using session::StartGate;
using session::TrialPlan;
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point After(double s) {
  return Clock::now() + std::chrono::microseconds(static_cast<int64_t>(s * 1e6));
}

const char* EndName(core::TrialEventKind k) {
  switch (k) {
    case core::TrialEventKind::kSimStop:
      return "sim_stop";
    case core::TrialEventKind::kOvershoot:
      return "overshoot";
    case core::TrialEventKind::kTimeLimit:
      return "time_limit";
    default:
      return "";
  }
}

}  // namespace

SessionRunner::SessionRunner(const RunnerConfig& c, transport::Participant& p, std::ostream& out)
    : c_(c), out_(out), protocol_(c.protocol) {
  if (!core::IsValidUserName(c.student)) {
    throw core::InputError("--student: '" + core::Printable(c.student) +
                           "' is not a user name; accepted: " + core::kUserNameRule);
  }
  commands_ = std::make_unique<transport::Writer<core::TrainingCommandMsg>>(
      p, transport::kTrainingCommandTopic);
  events_ =
      std::make_unique<transport::QueueReader<core::TrialEventMsg>>(p, transport::kTrialEventTopic);
  results_ = std::make_unique<transport::QueueReader<core::TrialResultMsg>>(
      p, transport::kTrialResultTopic);
  transport::EndpointOptions opt;
  opt.partitions = {transport::StatePartition(c.student)};
  student_state_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
      p, transport::kHapticStateTopic, nullptr, opt);
  if (!c.trainer.empty()) {
    if (!core::IsValidUserName(c.trainer)) {
      throw core::InputError("--trainer: '" + core::Printable(c.trainer) +
                             "' is not a user name; accepted: " + core::kUserNameRule);
    }
    if (c.trainer == c.student) throw core::InputError("--trainer must differ from --student");
    opt.partitions = {transport::StatePartition(c.trainer)};
    trainer_state_ = std::make_unique<transport::LatestReader<core::HapticStateMsg>>(
        p, transport::kHapticStateTopic, nullptr, opt);
  }
  StartGate check(c.start);  // core::InputError for a nonsense rest speed or time
}

bool SessionRunner::AwaitStartState(uint32_t trial) {
  // A trial starts from the task's start state: a trial started with the drill still in the
  // bone began with sim_start and drill_start at t = 0 and scored a stub (README "Sessions").
  struct Watched {
    const std::string* name;
    const transport::LatestReader<core::HapticStateMsg>* reader;
    StartGate gate;
  };
  std::vector<Watched> users;
  users.push_back({&c_.student, student_state_.get(), StartGate(c_.start)});
  if (trainer_state_) users.push_back({&c_.trainer, trainer_state_.get(), StartGate(c_.start)});
  const auto t0 = Clock::now();
  const auto deadline = After(c_.start.timeout_s);
  for (;;) {
    bool all = true;
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    for (auto& u : users) {
      core::HapticStateMsg s;
      int64_t arrival = 0;
      uint64_t version = 0;
      const bool present = u.reader->TryTake(s, arrival, version) && version > 0;
      // The trainer is waited for only when his node is there (a student may train alone).
      if (!present) {
        if (u.name == &c_.student) all = false;
        continue;
      }
      const double v = std::sqrt(s.linear_velocity[0] * s.linear_velocity[0] +
                                 s.linear_velocity[1] * s.linear_velocity[1] +
                                 s.linear_velocity[2] * s.linear_velocity[2]);
      u.gate.Observe(t, s.scene_state, v);
      all = all && u.gate.ready();
    }
    if (all) return true;
    if (c_.cancel != nullptr && c_.cancel->load()) return false;
    if (Clock::now() > deadline) {
      for (const auto& u : users) {
        if (u.gate.observed() && !u.gate.ready()) {
          throw std::runtime_error("trial " + std::to_string(trial) + " not started: " + *u.name +
                                   "'s tool is not out of contact and at rest after " +
                                   core::FormatNumber(c_.start.timeout_s) + " s: " + u.gate.Why());
        }
      }
      throw std::runtime_error("trial " + std::to_string(trial) +
                               " not started: no HapticState from '" + c_.student + "' for " +
                               core::FormatNumber(c_.start.timeout_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void SessionRunner::Send(core::CommandKind kind, uint32_t trial, const std::string& strategy) {
  core::TrainingCommandMsg m;
  m.sequence_number = ++seq_;
  m.send_time_ns = core::MonotonicNs();
  m.kind = kind;
  m.trial = trial;
  core::SetText(m.strategy, strategy);
  if (!commands_->Write(m)) {
    std::fprintf(stderr, "session: the DDS writer refused TrainingCommand %u (trial %u)\n",
                 static_cast<unsigned>(kind), trial);
  }
}

bool SessionRunner::Cancelled() const { return c_.cancel != nullptr && c_.cancel->load(); }

bool SessionRunner::AwaitStudent() {
  // The student's node must be there before the first command (its TrainingControl takes
  // commands published before it started as history, never as a trial start).
  const auto deadline = After(c_.start_wait_s);
  core::HapticStateMsg s;
  int64_t arrival = 0;
  uint64_t version = 0;
  while (!student_state_->TryTake(s, arrival, version) || version == 0) {
    if (Cancelled()) return false;
    if (Clock::now() > deadline) {
      throw core::InputError("no HapticState from student '" + c_.student + "' within " +
                             core::FormatNumber(c_.start_wait_s) +
                             " s: is its haptic_node running on the same --domain?");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Let the reliable command and event topics match before the first trial.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // After trials of its own (a console's manual trial just stopped) the people withdraw
  // first, as between the protocol's trials: a first trial started with the drill still in
  // the bone began with sim_start and drill_start at t = 0.
  if (c_.first_trial > 1) {
    std::this_thread::sleep_for(std::chrono::duration<double>(c_.settle_s));
  }
  return true;
}

void SessionRunner::AwaitTaskEnd(uint32_t n, TrialOutcome& o) {
  // The task ends the trial: end point, overshoot or the time limit (one more second of
  // grace for the event to travel).
  const auto deadline = After(c_.protocol.trial_limit_s + 5.0);
  while (!o.ended_by_task && Clock::now() < deadline && !Cancelled()) {
    if (auto e = events_->Pop(std::chrono::milliseconds(50))) {
      if (std::string(core::TextView(e->user_name)) != c_.student || e->trial != n) continue;
      const char* end = EndName(e->kind);
      if (*end) {
        o.ended_by_task = true;
        o.end_event = end;
      }
    }
  }
}

void SessionRunner::AwaitResult(uint32_t n, TrialOutcome& o) {
  const auto result_deadline = After(c_.result_timeout_s);
  while (!o.has_result && Clock::now() < result_deadline) {
    if (auto r = results_->Pop(std::chrono::milliseconds(50))) {
      if (std::string(core::TextView(r->user_name)) == c_.student && r->trial == n) {
        o.has_result = true;
        o.result = *r;
      }
    }
  }
  // eval_logger scores a trial at T_simstop and corrects it once when the drill goes past the
  // end point just after (5.3: overshoot ⇒ L = 0): the last result of the trial counts.
  const auto correction_deadline = After(c_.correction_grace_s);
  while (o.has_result && Clock::now() < correction_deadline) {
    if (auto r = results_->Pop(std::chrono::milliseconds(20))) {
      if (std::string(core::TextView(r->user_name)) == c_.student && r->trial == n) {
        o.result = *r;
        ++o.corrections;
      }
    }
  }
  if (!o.has_result) {
    throw std::runtime_error("no TrialResult for trial " + std::to_string(n) + " within " +
                             core::FormatNumber(c_.result_timeout_s) +
                             " s: is eval_logger running on the same --domain?");
  }
}

bool SessionRunner::Score(uint32_t n, TrialOutcome& o) {
  // A trial eval_logger flags as started in contact (a person who never withdrew) is not a
  // trial of the protocol: it is stored, shown, and run again under the next number.
  o.excluded = (o.result.flags & core::kTrialFlagStartedInContact) != 0;
  char b[200];
  std::snprintf(b, sizeof b, "trial %2u  %-8s %-12s L = %5.1f %%  D_ts = %.3f  (%s)%s", n,
                PhaseName(o.plan.phase), o.plan.strategy.c_str(), o.result.skill_level,
                o.result.distance, o.ended_by_task ? o.end_event.c_str() : "runner timeout",
                o.excluded ? "  started in contact: not counted, run again" : "");
  out_ << b << std::endl;
  if (o.excluded) {
    ++excluded_;
    if (++excluded_in_a_row_ >= kMaxExcludedInARow) {
      throw std::runtime_error(std::to_string(kMaxExcludedInARow) +
                               " trials in a row started in contact; is the student's tool "
                               "out of the work piece between trials?");
    }
    return false;
  }
  excluded_in_a_row_ = 0;
  protocol_.Record(o.result.skill_level);
  return true;
}

int SessionRunner::Run(const std::function<void(const TrialOutcome&)>& on_trial) {
  if (!AwaitStudent()) return 0;
  int run = 0;
  while ((c_.trials == 0 || run < c_.trials) && !Cancelled()) {
    TrialOutcome o;
    o.plan = protocol_.Next();
    if (o.plan.done) {
      out_ << "session: done after " << run << " trials: " << o.plan.reason << std::endl;
      break;
    }
    // The trial's number on the wire: the protocol's trial, after the trials the session has
    // already run (nodes do not start a trial number they have run: it is history).
    const uint32_t n = c_.first_trial - 1 + static_cast<uint32_t>(o.plan.trial) + excluded_;
    if (!AwaitStartState(n)) {
      out_ << "session: cancelled before trial " << n << " after " << run << " scored trials"
           << std::endl;
      break;
    }
    Send(core::CommandKind::kSetStrategy, n, o.plan.strategy);
    Send(core::CommandKind::kStartTrial, n, o.plan.strategy);
    AwaitTaskEnd(n, o);
    Send(core::CommandKind::kStopTrial, n, o.plan.strategy);
    if (Cancelled()) {
      out_ << "session: cancelled in trial " << n << " after " << run << " scored trials"
           << std::endl;
      break;
    }
    AwaitResult(n, o);
    if (Score(n, o)) ++run;
    if (on_trial && !o.excluded) on_trial(o);
    for (double waited = 0; waited < c_.settle_s && !Cancelled(); waited += 0.02) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return run;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "session: training protocols (thesis Ch. 5).\n"
      "  session run    drives one student through a protocol over DDS: for every trial it sets\n"
      "                 the strategy, starts the trial, waits for the student's end of task,\n"
      "                 stops it and waits for eval_logger's TrialResult (L, D_ts). Needs the\n"
      "                 student's haptic_node and eval_logger on the same --domain.\n"
      "  session study  the in-silico study: a population of simulated students per group runs\n"
      "                 the group's protocol on a virtual clock in this process (the product's\n"
      "                 loops, scenes, strategies, collision server and metrics), and writes the\n"
      "                 result tables and pictures.",
      "session"};
  app.require_subcommand(1);
  CLI::App* run = app.add_subcommand("run", "drive one student through a protocol over DDS");
  cli::TransportOptions net;
  RunnerConfig c;
  std::string protocol = "trainer-model";
  run->add_option("--protocol", protocol, "multi-user | trainer-model | control")
      ->check(CLI::IsMember({"multi-user", "trainer-model", "control"}))
      ->capture_default_str();
  run->add_option("--strategy", c.protocol.strategy,
                  "the group's strategy in training trials:" + training::StrategyHelp())
      ->check(CLI::IsMember(training::StrategyNames()))
      ->capture_default_str();
  run->add_option("--student", c.student, "the student's user name")
      ->check(cli::UserName())
      ->capture_default_str();
  run->add_option("--trainer", c.trainer,
                  "the trainer's user name: when his node is present, his tool must be out of "
                  "contact and at rest before a trial starts too (\"\" = the student alone)")
      ->capture_default_str();
  run->add_option("--start-timeout", c.start.timeout_s,
                  "before a trial, wait this long for every tool to be out of contact and at "
                  "rest (|v| < 5 mm/s for 0.2 s), then refuse the trial [s]")
      ->check(cli::FiniteRange(0.5, 600.0, "s"))
      ->capture_default_str();
  run->add_option("--trials", c.trials, "stop after N trials (default: as the protocol decides)")
      ->check(cli::IntRange(1, 1000));
  run->add_option("--max-trials", c.protocol.max_trials, "the protocol's maximum")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  run->add_option("--trial-limit", c.protocol.trial_limit_s, "time limit of a trial [s]")
      ->check(cli::FiniteRange(1.0, 3600.0, "s"))
      ->capture_default_str();
  run->add_option("--result-timeout", c.result_timeout_s, "wait for the TrialResult [s]")
      ->check(cli::FiniteRange(0.1, 600.0, "s"))
      ->capture_default_str();
  run->add_option("--start-wait", c.start_wait_s, "wait for the student's node [s]")
      ->check(cli::FiniteRange(0.1, 600.0, "s"))
      ->capture_default_str();
  run->add_option(
         "--settle", c.settle_s,
         "least pause between trials (the people withdraw; the trial then waits for rest) [s]")
      ->check(cli::FiniteRange(0.0, 60.0, "s"))
      ->capture_default_str();
  net.AddTo(*run);

  CLI::App* study = app.add_subcommand("study", "the in-silico study on a virtual clock");
  StudyConfig sc;
  std::string groups = "control,hvo,fd,fvl";
  std::string group_list;  // one per strategy (its study group), then the ablations
  for (const GroupSpec& g : StudyGroups()) {
    group_list += (group_list.empty() ? "" : ", ") + g.name +
                  (g.ablation_of.empty() ? "" : " (ablation of " + g.ablation_of + ")");
  }
  study->add_option("--groups", groups, "comma-separated: " + group_list)->capture_default_str();
  study->add_option("--students", sc.students, "simulated students per group")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  study->add_option("--seed", sc.seed, "seed of the population and the trainers")
      ->check(cli::NonNegativeInteger())
      ->capture_default_str();
  study->add_option("--out", sc.out_dir, "folder for the tables and pictures")->required();
  study->add_option("--threads", sc.threads, "students simulated in parallel")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  study->add_option("--trainer-model", sc.trainer_model,
                    "identified trainer model for the *-model groups (skillid's JSON; default: "
                    "common/protocols/training/models/drilling_trainer.json)");
  study->add_option("--trainer-reference", sc.trainer_reference,
                    "the model's reference velocity (t,xd CSV or a haptic_node record)");
  study->add_option("--max-trials", sc.max_trials, "the protocols' maximum")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  study->add_option("--learner", sc.learner, "the students' learning model: two-rate | emken")
      ->check(CLI::IsMember({"two-rate", "emken"}))
      ->capture_default_str();
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  return cli::Guarded("session", [&]() -> int {
    if (study->parsed()) {
      sc.groups.clear();
      std::stringstream ss(groups);
      for (std::string g; std::getline(ss, g, ',');) {
        if (!g.empty()) sc.groups.push_back(g);
      }
      if (sc.groups.empty()) throw core::InputError("--groups: name at least one group");
      RunStudy(sc, std::cerr);
      return 0;
    }
    c.protocol.kind = ParseProtocol(protocol);
    auto participant = transport::CreateParticipant(net.ToConfig("session", "session"));
    SessionRunner runner(c, *participant, std::cout);
    try {
      runner.Run();
    } catch (const core::InputError&) {
      throw;
    } catch (const std::runtime_error& e) {
      std::cerr << "session: " << e.what() << std::endl;
      return 1;
    }
    return 0;
  });
}

}  // namespace hvt::session_runner
