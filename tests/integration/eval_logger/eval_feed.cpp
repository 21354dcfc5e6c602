// eval_feed — a test publisher for eval_logger: HapticState of several users at a fixed rate
// (contiguous sequence numbers), optionally a Contact per user and tick, and constructed
// drilling trials delimited by TrialEvents. Records what it sent and how long each
// TrialResult took after its EV_SIM_STOP, as JSON (--out).
//
// Trial of T seconds (τ = trial time): 0–0.1T free space, 0.1T SIM_START and contact (20 N),
// 0.2T DRILL_START, drilling to 0.85T (trainer 40 N; student 40 N, then 50 N in the second
// half), 0.85T SIM_STOP, free space to T, TRIAL_STOP; with --overshoot-at X an OVERSHOOT at
// X·T (and with --layer-events N, N EV_LAYER_CHANGE events after it, one per tick). An event's
// trial_time is the time since its trial's TRIAL_START on the clock that stamps send_time_ns (as
// the haptic node stamps them), so events and samples agree.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "hvt/cli/cli.hpp"
#include "hvt/cli/transport_options.hpp"
#include "hvt/core/clock.hpp"
#include "hvt/transport/typed.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

using namespace hvt;
using K = core::TrialEventKind;

struct Options {
  cli::TransportOptions net;
  std::vector<std::string> users = {"stud:student", "trainer:trainer"};
  double rate = 1000, seconds = 5, trial_seconds = 2, match_wait = 30, result_wait = 5, settle = 1;
  bool contacts = false;
  int nan_every = 0;
  double overshoot_at = 0;
  int layer_events = 0;
  int hold_before_stop = 0, hold_after_stop = 80;
  uint32_t in_contact_from = 0;
  std::string out;
};

void AddOptions(CLI::App& app, Options& o) {
  o.net.AddTo(app);
  app.add_option("--users", o.users, "NAME:ROLE (student|trainer), repeat")->delimiter(',');
  app.add_option("--rate", o.rate, "samples per second per user")
      ->check(cli::FiniteRange(1, 10000, "Hz"));
  app.add_option("--seconds", o.seconds, "publishing time [s]")->check(cli::FiniteRange(0.1, 1e5));
  app.add_option("--trial-seconds", o.trial_seconds, "length of one trial [s]")
      ->check(cli::FiniteRange(0.1, 3600));
  app.add_option("--match-wait", o.match_wait, "wait this long for the logger to match [s]");
  app.add_option("--result-wait", o.result_wait, "wait this long for the last results [s]");
  app.add_option("--settle", o.settle,
                 "after the first match, wait this long before publishing [s] (a writer may see "
                 "the match before the remote reader has matched it back)");
  app.add_flag("--contacts", o.contacts, "one Contact per user and tick too");
  app.add_option("--nan-every", o.nan_every, "every N-th sample carries a NaN force (0 = none)");
  app.add_option("--overshoot-at", o.overshoot_at,
                 "an OVERSHOOT event at this fraction of every trial (0 = none)")
      ->check(cli::FiniteRange(0, 1));
  app.add_option("--layer-events", o.layer_events,
                 "with --overshoot-at: this many EV_LAYER_CHANGE events after each OVERSHOOT, one "
                 "per tick (informational; they push the trial's earlier events out of the "
                 "writer's transient-local history, keep-last 64, as a long session does)")
      ->check(CLI::Range(0, 10000));
  app.add_option("--hold-before-stop", o.hold_before_stop,
                 "hold back every user's samples from this many ticks before SIM_STOP until "
                 "--hold-after-stop ticks after it, then send them in order (samples sent before "
                 "the stop event that arrive after it, as on a loaded network)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--hold-after-stop", o.hold_after_stop,
                 "with --hold-before-stop: release the held samples this many ticks after "
                 "SIM_STOP")
      ->check(CLI::Range(1, 100000));
  app.add_option("--in-contact-from-trial", o.in_contact_from,
                 "trials from this one on start in contact: 20 N and scene_state 1 from their "
                 "first tick, SIM_START at trial time 0 (0 = none)");
  app.add_option("--out", o.out, "write what was sent as JSON");
}

struct User {
  std::string name;
  core::WireRole role;
  std::unique_ptr<transport::Writer<core::HapticStateMsg>> writer;
  uint64_t seq = 0;
  std::vector<core::HapticStateMsg> held;
};

/// The feed: its writers, the TrialResult reader that times each result after its SIM_STOP,
/// and the counts it reports.
class Feed {
 public:
  Feed(const Options& o, transport::Participant& part)
      : o_(o),
        contact_w_(part, transport::kContactTopic),
        event_w_(part, transport::kTrialEventTopic) {
    for (const std::string& u : o.users) us_.push_back(MakeUser(u, part));
    result_r_ =
        part.CreateReader(transport::kTrialResultTopic, [this](const void* s, int64_t arrival_ns) {
          const auto& r = *static_cast<const core::TrialResultMsg*>(s);
          std::lock_guard<std::mutex> lock(mu_);
          ++results_;
          auto it = sim_stop_ns_.find({std::string(core::NameView(r.user_name)), r.trial});
          if (it != sim_stop_ns_.end()) latency_ms_.push_back((arrival_ns - it->second) * 1e-6);
        });
  }

  /// Until the logger matched the first user's samples, the events and the results (bounded by
  /// --match-wait), then --settle.
  void WaitForLogger() {
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.match_wait);
    while (!g_stop &&
           (us_[0].writer->MatchedReaders() < 1 || event_w_.MatchedReaders() < 1 ||
            result_r_->MatchedWriters() < 1) &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (us_[0].writer->MatchedReaders() < 1) throw std::runtime_error("no logger matched");
    std::this_thread::sleep_for(std::chrono::duration<double>(o_.settle));
  }

  void Publish() {
    ticks_ = static_cast<int64_t>(o_.seconds * o_.rate);
    trial_ticks_ = std::max<int64_t>(10, static_cast<int64_t>(o_.trial_seconds * o_.rate));
    const auto period = std::chrono::duration<double>(1.0 / o_.rate);
    t0_ = std::chrono::steady_clock::now();
    for (; k_ < ticks_ && !g_stop; ++k_) {
      // After a stall (a loaded machine) catch up at 4× the rate, never in one burst that
      // would overflow the receivers' socket buffers.
      const auto due =
          t0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * k_);
      if (std::chrono::steady_clock::now() > due) {
        std::this_thread::sleep_for(
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(period / 4));
      } else {
        std::this_thread::sleep_until(due);
      }
      Tick();
    }
    for (User& u : us_) Release(u);
  }

  /// Waits (--result-wait) for a result per user and trial; what was sent, as JSON.
  nlohmann::json Finish() {
    const double publish_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const auto rw =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.result_wait);
    while (std::chrono::steady_clock::now() < rw) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (results_ >= trials_ * us_.size()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    nlohmann::json j;
    for (const User& u : us_)
      j["users"][u.name] = {{"first_seq", 1}, {"last_seq", u.seq}, {"sent", u.seq}};
    j["contacts_sent"] = contacts_sent_;
    j["held_samples"] = held_samples_;
    j["events_sent"] = events_sent_;
    j["writes_refused"] = refused_;  // a sample the writer refused (never sent)
    j["trials"] = trials_;
    j["publish_seconds"] = publish_s;
    j["ticks"] = k_;
    {
      std::lock_guard<std::mutex> lock(mu_);
      j["results"] = results_;
      j["result_latency_ms"] = {{"p50", Percentile(latency_ms_, 0.5)},
                                {"p99", Percentile(latency_ms_, 0.99)},
                                {"max", Percentile(latency_ms_, 1.0)},
                                {"count", latency_ms_.size()}};
    }
    result_r_.reset();
    return j;
  }

 private:
  static User MakeUser(const std::string& u, transport::Participant& part) {
    const auto colon = u.find(':');
    User x;
    x.name = u.substr(0, colon);
    const std::string role = colon == std::string::npos ? "student" : u.substr(colon + 1);
    if (role != "student" && role != "trainer") {
      throw core::InputError("--users: role '" + role + "'; accepted: student | trainer");
    }
    x.role = role == "trainer" ? core::WireRole::kTrainer : core::WireRole::kStudent;
    transport::EndpointOptions eo;
    eo.partitions = {transport::StatePartition(x.name)};
    x.writer = std::make_unique<transport::Writer<core::HapticStateMsg>>(
        part, transport::kHapticStateTopic, eo);
    return x;
  }

  void Event(const User& u, uint32_t trial, K kind, double tt, int64_t now) {
    core::TrialEventMsg e;
    e.sample_sequence = u.seq + 1;  // this tick's sample, sent after its events
    e.sequence_number = ++event_seq_;
    e.send_time_ns = now;
    e.user_name = core::MakeName(u.name);
    e.trial = trial;
    e.kind = kind;
    e.trial_time = tt;
    if (kind == K::kSimStop) {
      std::lock_guard<std::mutex> lock(mu_);
      sim_stop_ns_[{u.name, trial}] = now;
    }
    refused_ += !event_w_.Write(e);
    ++events_sent_;
  }

  /// The events of tick `in_trial` of a complete trial (see the header of this file).
  void TrialEvents(const User& u, uint32_t trial, int64_t in_trial, double tt, int64_t now) {
    if (in_trial == 0) Event(u, trial, K::kTrialStart, 0.0, now);
    const bool in_contact = o_.in_contact_from > 0 && trial >= o_.in_contact_from;
    if (in_trial == (in_contact ? 0 : trial_ticks_ / 10)) Event(u, trial, K::kSimStart, tt, now);
    if (in_trial == trial_ticks_ / 5) Event(u, trial, K::kDrillStart, tt, now);
    const int64_t overshoot_tick = std::llround(trial_ticks_ * o_.overshoot_at);
    if (o_.overshoot_at > 0 && in_trial == overshoot_tick) Event(u, trial, K::kOvershoot, tt, now);
    if (o_.overshoot_at > 0 && in_trial > overshoot_tick &&
        in_trial <= overshoot_tick + o_.layer_events) {
      Event(u, trial, K::kLayerChange, tt, now);
    }
    if (in_trial == trial_ticks_ * 85 / 100) Event(u, trial, K::kSimStop, tt, now);
    if (in_trial == trial_ticks_ - 1) Event(u, trial, K::kTrialStop, tt, now);
  }

  /// The constructed drilling sample of a user at trial phase `phase` (0..1).
  core::HapticStateMsg Sample(User& u, double phase, bool starts_in_contact, int64_t now) const {
    core::HapticStateMsg m;
    m.user_id = core::UserId(u.name);
    m.user_name = core::MakeName(u.name);
    m.role = u.role;
    m.incarnation = incarnation_;
    m.sequence_number = ++u.seq;
    m.send_time_ns = now;
    uint32_t state = 0;
    double f = 0, v = 0;
    if ((phase >= 0.1 || starts_in_contact) && phase < 0.2) {
      state = 1;
      f = 20;
    } else if (phase >= 0.2 && phase < 0.85) {
      state = 2;
      f = u.role == core::WireRole::kTrainer || phase < 0.5 ? 40 : 50;
      v = 5.67e-6 * f * f;
    }
    m.scene_state = state;
    m.measured_force = {0, 0, f};
    m.linear_velocity = {0, 0, v};
    m.position = {0, 0, 0.01 * phase};
    m.progress = state == 2 ? 0.05 * (phase - 0.2) : 0.0;
    if (o_.nan_every > 0 && m.sequence_number % o_.nan_every == 0) {
      m.measured_force[2] = std::nan("");
    }
    return m;
  }

  void Release(User& u) {
    for (const auto& h : u.held) refused_ += !u.writer->Write(h);
    held_samples_ += u.held.size();
    u.held.clear();
  }

  void SendContact(const core::HapticStateMsg& m, int64_t now) {
    core::ContactMsg c;
    c.user_id = m.user_id;
    c.in_contact = m.scene_state != 0;
    c.depth = m.progress;
    c.pose_sequence = m.sequence_number;
    c.pose_send_time_ns = now;
    c.send_time_ns = core::MonotonicNs();
    refused_ += !contact_w_.Write(c);
    ++contacts_sent_;
  }

  void Tick() {
    const int64_t now = core::MonotonicNs();
    const int64_t in_trial = k_ % trial_ticks_;
    const uint32_t trial = static_cast<uint32_t>(k_ / trial_ticks_) + 1;
    const double phase = static_cast<double>(in_trial) / trial_ticks_;
    if (in_trial == 0) trial_start_ns_ = now;
    const double tt = (now - trial_start_ns_) * 1e-9;
    const bool complete_trial = (k_ / trial_ticks_ + 1) * trial_ticks_ <= ticks_;
    const int64_t stop_tick = trial_ticks_ * 85 / 100;
    for (User& u : us_) {
      if (complete_trial) TrialEvents(u, trial, in_trial, tt, now);
      const bool starts_in_contact =
          o_.in_contact_from > 0 && complete_trial && trial >= o_.in_contact_from;
      const core::HapticStateMsg m = Sample(u, phase, starts_in_contact, now);
      if (o_.hold_before_stop > 0 && complete_trial &&
          in_trial >= stop_tick - o_.hold_before_stop &&
          in_trial < stop_tick + o_.hold_after_stop) {
        u.held.push_back(m);
      } else {
        Release(u);
        refused_ += !u.writer->Write(m);
      }
      if (o_.contacts) SendContact(m, now);
    }
    if (complete_trial && in_trial == trial_ticks_ - 1) ++trials_;
  }

  const Options& o_;
  std::vector<User> us_;
  transport::Writer<core::ContactMsg> contact_w_;
  transport::Writer<core::TrialEventMsg> event_w_;
  std::mutex mu_;
  std::map<std::pair<std::string, uint32_t>, int64_t> sim_stop_ns_;
  std::vector<double> latency_ms_;
  uint64_t results_ = 0;
  std::unique_ptr<transport::RawReader> result_r_;
  // One incarnation per process, as a haptic node draws one: a feed started again on the
  // same database counts afresh instead of looking like duplicates of the earlier one.
  const uint64_t incarnation_ = static_cast<uint64_t>(core::MonotonicNs()) | 1u;
  int64_t ticks_ = 0, trial_ticks_ = 10, k_ = 0;
  std::chrono::steady_clock::time_point t0_;
  uint64_t refused_ = 0;
  uint64_t event_seq_ = 0, contacts_sent_ = 0, events_sent_ = 0, held_samples_ = 0;
  uint32_t trials_ = 0;
  int64_t trial_start_ns_ = 0;  // send time of the current trial's TRIAL_START
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval_feed: a test publisher for eval_logger", "eval_feed"};
  Options o;
  AddOptions(app, o);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  return cli::Guarded("eval_feed", [&]() -> int {
    auto part = transport::CreateParticipant(o.net.ToConfig("eval_feed"));
    Feed feed(o, *part);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    feed.WaitForLogger();
    feed.Publish();
    const nlohmann::json j = feed.Finish();
    // Reliable samples still unacknowledged when a writer goes are lost to late readers: give
    // the last trial's closing events time to arrive before the process ends.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (!o.out.empty()) {
      std::ofstream f(o.out);
      f << j.dump(2) << "\n";
    }
    std::printf("eval_feed: %s\n", j.dump().c_str());
    return 0;
  });
}
