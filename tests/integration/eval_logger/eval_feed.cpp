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
}  // namespace

int main(int argc, char** argv) {
  using namespace hvt;
  CLI::App app{"eval_feed: a test publisher for eval_logger", "eval_feed"};
  cli::TransportOptions net;
  net.AddTo(app);
  std::vector<std::string> users = {"stud:student", "trainer:trainer"};
  double rate = 1000, seconds = 5, trial_seconds = 2, match_wait = 30, result_wait = 5, settle = 1;
  bool contacts = false;
  int nan_every = 0;
  double overshoot_at = 0;
  int layer_events = 0;
  int hold_before_stop = 0, hold_after_stop = 80;
  uint32_t in_contact_from = 0;
  std::string out;
  app.add_option("--users", users, "NAME:ROLE (student|trainer), repeat")->delimiter(',');
  app.add_option("--rate", rate, "samples per second per user")
      ->check(cli::FiniteRange(1, 10000, "Hz"));
  app.add_option("--seconds", seconds, "publishing time [s]")->check(cli::FiniteRange(0.1, 1e5));
  app.add_option("--trial-seconds", trial_seconds, "length of one trial [s]")
      ->check(cli::FiniteRange(0.1, 3600));
  app.add_option("--match-wait", match_wait, "wait this long for the logger to match [s]");
  app.add_option("--result-wait", result_wait, "wait this long for the last results [s]");
  app.add_option("--settle", settle,
                 "after the first match, wait this long before publishing [s] (a writer may see "
                 "the match before the remote reader has matched it back)");
  app.add_flag("--contacts", contacts, "one Contact per user and tick too");
  app.add_option("--nan-every", nan_every, "every N-th sample carries a NaN force (0 = none)");
  app.add_option("--overshoot-at", overshoot_at,
                 "an OVERSHOOT event at this fraction of every trial (0 = none)")
      ->check(cli::FiniteRange(0, 1));
  app.add_option("--layer-events", layer_events,
                 "with --overshoot-at: this many EV_LAYER_CHANGE events after each OVERSHOOT, one "
                 "per tick (informational; they push the trial's earlier events out of the "
                 "writer's transient-local history, keep-last 64, as a long session does)")
      ->check(CLI::Range(0, 10000));
  app.add_option("--hold-before-stop", hold_before_stop,
                 "hold back every user's samples from this many ticks before SIM_STOP until "
                 "--hold-after-stop ticks after it, then send them in order (samples sent before "
                 "the stop event that arrive after it, as on a loaded network)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--hold-after-stop", hold_after_stop,
                 "with --hold-before-stop: release the held samples this many ticks after "
                 "SIM_STOP")
      ->check(CLI::Range(1, 100000));
  app.add_option("--in-contact-from-trial", in_contact_from,
                 "trials from this one on start in contact: 20 N and scene_state 1 from their "
                 "first tick, SIM_START at trial time 0 (0 = none)");
  app.add_option("--out", out, "write what was sent as JSON");
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  return cli::Guarded("eval_feed", [&]() -> int {
    auto part = transport::CreateParticipant(net.ToConfig("eval_feed"));
    struct User {
      std::string name;
      core::WireRole role;
      std::unique_ptr<transport::Writer<core::HapticStateMsg>> writer;
      uint64_t seq = 0;
      std::vector<core::HapticStateMsg> held;
    };
    std::vector<User> us;
    for (const std::string& u : users) {
      const auto colon = u.find(':');
      User x;
      x.name = u.substr(0, colon);
      const std::string role = colon == std::string::npos ? "student" : u.substr(colon + 1);
      if (role != "student" && role != "trainer") {
        throw core::InputError("--users: role '" + role + "'; accepted: student | trainer");
      }
      x.role = role == "trainer" ? core::WireRole::kTrainer : core::WireRole::kStudent;
      transport::EndpointOptions o;
      o.partitions = {transport::StatePartition(x.name)};
      x.writer = std::make_unique<transport::Writer<core::HapticStateMsg>>(
          *part, transport::kHapticStateTopic, o);
      us.push_back(std::move(x));
    }
    transport::Writer<core::ContactMsg> contact_w(*part, transport::kContactTopic);
    transport::Writer<core::TrialEventMsg> event_w(*part, transport::kTrialEventTopic);
    std::mutex mu;
    std::map<std::pair<std::string, uint32_t>, int64_t> sim_stop_ns;
    std::vector<double> latency_ms;
    uint64_t results = 0;
    auto result_r =
        part->CreateReader(transport::kTrialResultTopic, [&](const void* s, int64_t arrival_ns) {
          const auto& r = *static_cast<const core::TrialResultMsg*>(s);
          std::lock_guard<std::mutex> lock(mu);
          ++results;
          auto it = sim_stop_ns.find({std::string(core::NameView(r.user_name)), r.trial});
          if (it != sim_stop_ns.end()) latency_ms.push_back((arrival_ns - it->second) * 1e-6);
        });
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(match_wait);
    while (!g_stop &&
           (us[0].writer->MatchedReaders() < 1 || event_w.MatchedReaders() < 1 ||
            result_r->MatchedWriters() < 1) &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (us[0].writer->MatchedReaders() < 1) throw std::runtime_error("no logger matched");
    std::this_thread::sleep_for(std::chrono::duration<double>(settle));
    const int64_t ticks = static_cast<int64_t>(seconds * rate);
    const int64_t trial_ticks = std::max<int64_t>(10, static_cast<int64_t>(trial_seconds * rate));
    const auto period = std::chrono::duration<double>(1.0 / rate);
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t event_seq = 0, contacts_sent = 0, events_sent = 0, held_samples = 0;
    uint32_t trials = 0;
    int64_t trial_start_ns = 0;  // send time of the current trial's TRIAL_START
    auto event = [&](const User& u, uint32_t trial, core::TrialEventKind kind, double tt,
                     int64_t now) {
      core::TrialEventMsg e;
      e.sample_sequence = u.seq + 1;  // this tick's sample, sent after its events
      e.sequence_number = ++event_seq;
      e.send_time_ns = now;
      e.user_name = core::MakeName(u.name);
      e.trial = trial;
      e.kind = kind;
      e.trial_time = tt;
      if (kind == core::TrialEventKind::kSimStop) {
        std::lock_guard<std::mutex> lock(mu);
        sim_stop_ns[{u.name, trial}] = now;
      }
      event_w.Write(e);
      ++events_sent;
    };
    // One incarnation per process, as a haptic node draws one: a feed started again on the
    // same database counts afresh instead of looking like duplicates of the earlier one.
    const uint64_t incarnation = static_cast<uint64_t>(core::MonotonicNs()) | 1u;
    int64_t k = 0;
    for (; k < ticks && !g_stop; ++k) {
      // After a stall (a loaded machine) catch up at 4× the rate, never in one burst that
      // would overflow the receivers' socket buffers.
      const auto due =
          t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * k);
      if (std::chrono::steady_clock::now() > due) {
        std::this_thread::sleep_for(
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(period / 4));
      } else {
        std::this_thread::sleep_until(due);
      }
      const int64_t now = core::MonotonicNs();
      const int64_t in_trial = k % trial_ticks;
      const uint32_t trial = static_cast<uint32_t>(k / trial_ticks) + 1;
      const double phase = static_cast<double>(in_trial) / trial_ticks;
      if (in_trial == 0) trial_start_ns = now;
      const double tt = (now - trial_start_ns) * 1e-9;
      const bool complete_trial = (k / trial_ticks + 1) * trial_ticks <= ticks;
      for (User& u : us) {
        if (complete_trial) {
          using K = core::TrialEventKind;
          if (in_trial == 0) event(u, trial, K::kTrialStart, 0.0, now);
          const bool in_contact = in_contact_from > 0 && trial >= in_contact_from;
          if (in_trial == (in_contact ? 0 : trial_ticks / 10)) {
            event(u, trial, K::kSimStart, tt, now);
          }
          if (in_trial == trial_ticks / 5) event(u, trial, K::kDrillStart, tt, now);
          const int64_t overshoot_tick = std::llround(trial_ticks * overshoot_at);
          if (overshoot_at > 0 && in_trial == overshoot_tick) {
            event(u, trial, K::kOvershoot, tt, now);
          }
          if (overshoot_at > 0 && in_trial > overshoot_tick &&
              in_trial <= overshoot_tick + layer_events) {
            event(u, trial, K::kLayerChange, tt, now);
          }
          if (in_trial == trial_ticks * 85 / 100) event(u, trial, K::kSimStop, tt, now);
          if (in_trial == trial_ticks - 1) event(u, trial, K::kTrialStop, tt, now);
        }
        core::HapticStateMsg m;
        m.user_id = core::UserId(u.name);
        m.user_name = core::MakeName(u.name);
        m.role = u.role;
        m.incarnation = incarnation;
        m.sequence_number = ++u.seq;
        m.send_time_ns = now;
        uint32_t state = 0;
        double f = 0, v = 0;
        const bool starts_in_contact =
            in_contact_from > 0 && complete_trial && trial >= in_contact_from;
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
        if (nan_every > 0 && m.sequence_number % nan_every == 0) m.measured_force[2] = std::nan("");
        const int64_t stop_tick = trial_ticks * 85 / 100;
        if (hold_before_stop > 0 && complete_trial && in_trial >= stop_tick - hold_before_stop &&
            in_trial < stop_tick + hold_after_stop) {
          u.held.push_back(m);
        } else {
          for (const auto& h : u.held) u.writer->Write(h);
          held_samples += u.held.size();
          u.held.clear();
          u.writer->Write(m);
        }
        if (contacts) {
          core::ContactMsg c;
          c.user_id = m.user_id;
          c.in_contact = state != 0;
          c.depth = m.progress;
          c.pose_sequence = m.sequence_number;
          c.pose_send_time_ns = now;
          c.send_time_ns = core::MonotonicNs();
          contact_w.Write(c);
          ++contacts_sent;
        }
      }
      if (complete_trial && in_trial == trial_ticks - 1) ++trials;
    }
    for (User& u : us) {
      for (const auto& h : u.held) u.writer->Write(h);
      held_samples += u.held.size();
      u.held.clear();
    }
    const double publish_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto rw = std::chrono::steady_clock::now() + std::chrono::duration<double>(result_wait);
    while (std::chrono::steady_clock::now() < rw) {
      {
        std::lock_guard<std::mutex> lock(mu);
        if (results >= trials * us.size()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    nlohmann::json j;
    for (const User& u : us)
      j["users"][u.name] = {{"first_seq", 1}, {"last_seq", u.seq}, {"sent", u.seq}};
    j["contacts_sent"] = contacts_sent;
    j["held_samples"] = held_samples;
    j["events_sent"] = events_sent;
    j["trials"] = trials;
    j["publish_seconds"] = publish_s;
    j["ticks"] = k;
    {
      std::lock_guard<std::mutex> lock(mu);
      j["results"] = results;
      j["result_latency_ms"] = {{"p50", Percentile(latency_ms, 0.5)},
                                {"p99", Percentile(latency_ms, 0.99)},
                                {"max", Percentile(latency_ms, 1.0)},
                                {"count", latency_ms.size()}};
    }
    result_r.reset();
    // Reliable samples still unacknowledged when a writer goes are lost to late readers: give
    // the last trial's closing events time to arrive before the process ends.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (!out.empty()) {
      std::ofstream f(out);
      f << j.dump(2) << "\n";
    }
    std::printf("eval_feed: %s\n", j.dump().c_str());
    return 0;
  });
}
