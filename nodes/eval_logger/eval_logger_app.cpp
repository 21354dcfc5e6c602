#include "eval_logger_app.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hvt/core/clock.hpp"

namespace hvt::eval_logger {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Kind = core::TrialEventKind;

bool Finite(const core::Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
bool Finite(const core::HapticStateMsg& m) {
  return Finite(m.position) && Finite(m.linear_velocity) && Finite(m.angular_velocity) &&
         Finite(m.measured_force) && Finite(m.measured_torque) && Finite(m.commanded_force) &&
         std::isfinite(m.orientation[0]) && std::isfinite(m.orientation[1]) &&
         std::isfinite(m.orientation[2]) && std::isfinite(m.orientation[3]) &&
         std::isfinite(m.progress) && std::isfinite(m.passivity_energy) &&
         std::isfinite(m.indicator_force) && std::isfinite(m.indicator_velocity) &&
         std::isfinite(m.indicator_acceleration);
}
bool Finite(const core::ContactMsg& m) {
  return Finite(m.entry_point) && Finite(m.normal) && Finite(m.axis) && std::isfinite(m.depth);
}
bool Finite(const core::TrialEventMsg& m) {
  return std::isfinite(m.trial_time) && Finite(m.position) && std::isfinite(m.force);
}
/// The row flag a message starts with: kFlagNonFinite if any value is NaN/inf.
template <typename Msg>
uint32_t NonFiniteFlag(const Msg& m) {
  return Finite(m) ? 0u : static_cast<uint32_t>(kFlagNonFinite);
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

template <class T>
std::unique_ptr<transport::RawReader> Subscribe(transport::Participant& p,
                                                const transport::TopicSpec& topic,
                                                BoundedQueue<T>& q,
                                                const transport::EndpointOptions& o = {}) {
  transport::CheckTopicType<T>(topic);
  return p.CreateReader(
      topic,
      [&q](const void* s, int64_t arrival_ns) { q.Push(*static_cast<const T*>(s), arrival_ns); },
      o);
}

}  // namespace

void Validate(const LoggerConfig& c) {
  evaluation::Validate(c.evaluation);
  if (!(c.batch_period_ms >= 1.0 && c.batch_period_ms <= 100.0)) {
    throw core::InputError("batch period " + core::FormatNumber(c.batch_period_ms) +
                           " ms; accepted: [1, 100] ms");
  }
  if (c.weights != "table52" && c.weights != "first-trials") {
    throw core::InputError("weights '" + c.weights + "'; accepted: table52 | first-trials");
  }
  if (c.first_trials < 1) throw core::InputError("first trials must be >= 1");
  if (!(c.completion_wait_ms >= 0.0 && c.completion_wait_ms <= 10000.0)) {
    throw core::InputError("completion wait " + core::FormatNumber(c.completion_wait_ms) +
                           " ms; accepted: [0, 10000] ms");
  }
  if (!(c.start_in_contact_s >= 0.0 && c.start_in_contact_s <= 10.0)) {
    throw core::InputError("start-in-contact window " + core::FormatNumber(c.start_in_contact_s) +
                           " s; accepted: [0, 10] s");
  }
  const double n = std::sqrt(c.drill_axis[0] * c.drill_axis[0] + c.drill_axis[1] * c.drill_axis[1] +
                             c.drill_axis[2] * c.drill_axis[2]);
  if (!(std::abs(n - 1.0) < 1e-6)) throw core::InputError("drill axis must be a unit vector");
}

Logger::Logger(const LoggerConfig& config, std::unique_ptr<Store> store,
               transport::Participant& participant)
    : config_(config),
      store_(std::move(store)),
      q_state_(config.state_queue_capacity),
      q_contact_(config.state_queue_capacity),
      q_scene_(std::min<std::size_t>(config.other_queue_capacity, 1024)),  // ≈ 3 kB each
      q_command_(config.other_queue_capacity),
      q_cue_(config.other_queue_capacity),
      q_event_(config.other_queue_capacity),
      q_result_(config.other_queue_capacity) {
  Validate(config_);
  // Checkpoints are the checkpoint thread's job (Start): no fsync inside a batch commit.
  Query(store_->db(), "PRAGMA wal_autocheckpoint=0");
  // 64 MiB page cache: a trial's rows (≈ 1 MB/s for two users and their contacts) are still
  // in it when the trial is evaluated, whatever the OS does with its page cache.
  Query(store_->db(), "PRAGMA cache_size=-65536");
  // Trials already in the database (a restarted logger gets transient-local events again).
  for (const auto& row : Query(store_->db(), "SELECT user_name, trial, start_ns FROM trial").rows) {
    closed_.insert({row[0], static_cast<uint32_t>(std::stoul(row[1])), std::stoll(row[2])});
  }
  result_writer_ = std::make_unique<transport::Writer<core::TrialResultMsg>>(
      participant, transport::kTrialResultTopic);
  transport::EndpointOptions all;
  all.partitions = {transport::kAllStatePartitions};
  readers_.push_back(Subscribe(participant, transport::kHapticStateTopic, q_state_, all));
  readers_.push_back(Subscribe(participant, transport::kContactTopic, q_contact_));
  readers_.push_back(Subscribe(participant, transport::kSceneStateTopic, q_scene_));
  readers_.push_back(Subscribe(participant, transport::kTrainingCommandTopic, q_command_));
  readers_.push_back(Subscribe(participant, transport::kCueTopic, q_cue_));
  // Events that close a trial wake the writer thread at once (TrialResult latency); the others
  // wait for the next batch like every sample.
  transport::CheckTopicType<core::TrialEventMsg>(transport::kTrialEventTopic);
  readers_.push_back(participant.CreateReader(
      transport::kTrialEventTopic, [this](const void* s, int64_t arrival_ns) {
        const auto& e = *static_cast<const core::TrialEventMsg*>(s);
        q_event_.Push(e, arrival_ns);
        if (e.kind == Kind::kSimStop || e.kind == Kind::kTimeLimit || e.kind == Kind::kTrialStop ||
            e.kind == Kind::kOvershoot) {
          std::lock_guard<std::mutex> lock(run_mu_);  // held only around the flag
          wake_ = true;
          run_cv_.notify_all();
        }
      }));
  readers_.push_back(Subscribe(participant, transport::kTrialResultTopic, q_result_));
}

Logger::~Logger() {
  Stop();
  readers_.clear();  // no callback after this
}

void Logger::Start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { Run(); });
  // WAL checkpoints (which fsync) run on their own connection and thread, so that a slow disk
  // never holds up a batch commit.
  checkpoint_thread_ = std::thread([this] {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(store_->path().c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      sqlite3_close(db);
      return;
    }
    sqlite3_busy_timeout(db, 100);
    // A connection sees WAL mode only once it has read the database.
    sqlite3_exec(db, "PRAGMA schema_version", nullptr, nullptr, nullptr);
    std::unique_lock<std::mutex> lock(run_mu_);
    while (!stop_) {
      run_cv_.wait_for(lock, std::chrono::milliseconds(1000), [this] { return stop_; });
      lock.unlock();
      const auto t0 = std::chrono::steady_clock::now();
      sqlite3_wal_checkpoint_v2(db, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
      checkpoint_max_ms_ = std::max(
          checkpoint_max_ms_.load(),
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      lock.lock();
    }
    lock.unlock();
    sqlite3_close(db);
  });
}

void Logger::Stop() {
  {
    std::lock_guard<std::mutex> lock(run_mu_);
    stop_ = true;
  }
  run_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (checkpoint_thread_.joinable()) checkpoint_thread_.join();
}

void Logger::Restore() {
  for (const Store::LastSample& l : store_->LastSamples()) {
    seq_[l.user_id] = {l.incarnation, l.seq, true};
    stored_role_[l.user_name] = l.role;
    arrived_[l.user_name] = {l.incarnation, l.seq, l.send_ns};
    ++restored_users_;
  }
  const std::vector<Store::StoredEvent> events = store_->Events();
  const uint64_t late = late_events_, duplicate = duplicate_events_,
                 out_of_order = out_of_order_events_;
  for (const Store::StoredEvent& e : events) {
    const core::TrialEventMsg& m = e.event.msg;
    const std::string user(core::NameView(m.user_name));
    stored_events_.insert({user, m.sequence_number, m.send_time_ns, static_cast<uint32_t>(m.kind)});
    if (!(e.flags & kFlagOutOfOrder)) last_event_seq_[user] = m.sequence_number;
    // Applied as the writer thread applied it: trials already evaluated ignore it (closed_),
    // an open trial gets its marks and flags back. A trial whose closing event was committed
    // but not yet evaluated when the process died is evaluated now.
    HandleEvent(m);
    ++restored_events_;
  }
  // What the first run counted is in its own --stats-json; this run counts what it receives.
  late_events_ = late;
  duplicate_events_ = duplicate;
  out_of_order_events_ = out_of_order;
  restored_open_trials_ = open_.size();
}

bool Logger::Replayed(const core::TrialEventMsg& ev) const {
  return !stored_events_.empty() &&
         stored_events_.count({std::string(core::NameView(ev.user_name)), ev.sequence_number,
                               ev.send_time_ns, static_cast<uint32_t>(ev.kind)}) > 0;
}

void Logger::Run() {
  const auto period = std::chrono::duration<double, std::milli>(config_.batch_period_ms);
  auto next = std::chrono::steady_clock::now();
  try {
    Restore();
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    for (;;) {
      bool stop;
      {
        std::unique_lock<std::mutex> lock(run_mu_);
        run_cv_.wait_until(lock, next, [this] { return stop_ || wake_; });
        stop = stop_;
        wake_ = false;
      }
      // A wake-up before `next` (a closing event) runs an extra batch; the schedule stays.
      const auto now = std::chrono::steady_clock::now();
      if (now >= next) {
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        if (next < now) next = now;  // fell behind: no burst of catch-up batches
      }
      Tick(stop);
      if (stop) break;
    }
  } catch (const std::exception& e) {
    error_ = e.what();
    failed_.store(true);
    std::fprintf(stderr, "eval_logger: error: %s\n", e.what());
  }
}

void Logger::Tick(bool final) {
  q_state_.SwapOut(b_state_);
  q_contact_.SwapOut(b_contact_);
  q_scene_.SwapOut(b_scene_);
  q_command_.SwapOut(b_command_);
  q_cue_.SwapOut(b_cue_);
  q_event_.SwapOut(b_event_);
  q_result_.SwapOut(b_result_);
  const auto t0 = std::chrono::steady_clock::now();
  store_->Begin();
  for (const auto& s : b_state_) {
    const auto& m = s.msg;
    uint32_t flags = 0;
    const std::string user(core::NameView(m.user_name));
    UserStats& us = users_[user];
    us.role = static_cast<uint32_t>(m.role);
    ++us.samples;
    if (!Finite(m)) {
      flags |= kFlagNonFinite;
      ++us.non_finite;
      ++non_finite_samples_;
    }
    Arrived& a = arrived_[user];
    if (a.incarnation != m.incarnation) a = {m.incarnation, 0, INT64_MIN};
    a.max_seq = std::max<uint64_t>(a.max_seq, m.sequence_number);
    a.max_send_ns = std::max<int64_t>(a.max_send_ns, m.send_time_ns);
    for (Pending& p : pending_) {
      if (p.trial.user == user && m.send_time_ns < p.to_ns) ++p.late_samples;
    }
    UserSeq& q = seq_[m.user_id];
    if (!q.any || q.incarnation != m.incarnation) {
      q = {m.incarnation, m.sequence_number, true};  // a restarted node counts afresh
    } else if (m.sequence_number <= q.last) {
      flags |= kFlagOutOfOrder;
      ++us.out_of_order;
    } else {
      if (m.sequence_number > q.last + 1) {
        const uint64_t missing = m.sequence_number - q.last - 1;
        us.missing += missing;
        ++us.gaps;
        auto it = open_.find(user);
        const uint32_t trial = it != open_.end() ? it->second.trial : 0;  // information only
        store_->InsertGap(user, m.incarnation, trial, q.last, missing, m.send_time_ns,
                          s.arrival_ns);
      }
      q.last = m.sequence_number;
    }
    store_->Insert(s, flags);
  }
  for (const auto& s : b_contact_) store_->Insert(s, NonFiniteFlag(s.msg));
  for (const auto& s : b_scene_) store_->Insert(s);
  for (const auto& s : b_command_) store_->Insert(s);
  for (const auto& s : b_cue_) store_->Insert(s);
  for (const auto& s : b_event_) {
    uint32_t flags = NonFiniteFlag(s.msg);
    const std::string user(core::NameView(s.msg.user_name));
    auto it = last_event_seq_.find(user);
    if (it != last_event_seq_.end() && s.msg.sequence_number <= it->second) {
      flags |= kFlagOutOfOrder;
    } else {
      last_event_seq_[user] = s.msg.sequence_number;
    }
    store_->Insert(s, flags);
  }
  for (const auto& s : b_result_) store_->Insert(s);
  store_->Commit();
  ++batches_;
  commit_ms_.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  if (commit_ms_.size() > 100000) commit_ms_.erase(commit_ms_.begin(), commit_ms_.begin() + 50000);

  // Trial logic on committed data. Events of one batch are applied in trial-time order per
  // user and trial, so a batch that carries SIM_STOP before SIM_START still evaluates right.
  std::stable_sort(b_event_.begin(), b_event_.end(), [](const auto& a, const auto& b) {
    const auto ua = core::NameView(a.msg.user_name), ub = core::NameView(b.msg.user_name);
    if (ua != ub) return ua < ub;
    if (a.msg.trial != b.msg.trial) return a.msg.trial < b.msg.trial;
    return a.msg.trial_time < b.msg.trial_time;
  });
  for (const auto& s : b_event_) {
    if (s.msg.kind == Kind::kSimStop) {
      event_wait_ms_.push_back((core::MonotonicNs() - s.arrival_ns) * 1e-6);  // queue + batch
      event_transit_ms_.push_back((s.arrival_ns - s.msg.send_time_ns) * 1e-6);
    }
    if (Replayed(s.msg)) {
      ++replayed_events_;  // stored again (flag 2), applied already by Restore
      continue;
    }
    HandleEvent(s.msg);
  }
  // Watchdog: a trial with no closing event is closed by the time limit.
  const int64_t now = core::MonotonicNs();
  std::vector<std::string> expired;
  for (const auto& [user, t] : open_) {
    if (now - t.start_ns > Ns(config_.evaluation.time_limit_s + config_.time_limit_grace_s)) {
      expired.push_back(user);
    }
  }
  for (const auto& user : expired) {
    open_[user].marks.closed_s = config_.evaluation.time_limit_s;
    Close(user, "logger_time_limit", kTrialLoggerTimeLimit);
  }
  if (final) {
    std::vector<std::string> users;
    for (const auto& [user, t] : open_) users.push_back(user);
    for (const auto& user : users) {
      OpenTrial& t = open_[user];
      t.marks.closed_s = std::min(config_.evaluation.time_limit_s, (now - t.start_ns) * 1e-9);
      Close(user, "logger_stop", 0);
    }
  }
  EvaluatePending(final);
}

int64_t Logger::WindowEnd(const OpenTrial& t) const {
  const double end_s = t.marks.sim_stop_s ? *t.marks.sim_stop_s
                       : t.marks.closed_s ? *t.marks.closed_s
                                          : config_.evaluation.time_limit_s;
  return t.start_ns + Ns(std::min(end_s, config_.evaluation.time_limit_s)) + 1;
}

bool Logger::Complete(const Pending& p) const {
  if (p.no_wait) return true;
  auto it = arrived_.find(p.trial.user);
  if (it == arrived_.end()) return false;
  // Every sample sent in the window (send_ns < to_ns), and every sample up to the tick that
  // raised the closing event: a user's samples arrive in the order they were sent (a lost
  // one is a sequence gap, flag 128, not a wait).
  return it->second.max_send_ns >= p.to_ns - 1 && it->second.max_seq >= p.trial.stop_sample_seq;
}

void Logger::EvaluatePending(bool all) {
  const auto now = std::chrono::steady_clock::now();
  const auto wait = std::chrono::duration<double, std::milli>(config_.completion_wait_ms);
  for (std::size_t i = 0; i < pending_.size();) {
    const bool complete = Complete(pending_[i]);
    if (!complete && !all && now - pending_[i].since < wait) {
      ++i;
      continue;
    }
    Pending p = std::move(pending_[i]);
    pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(i));
    completion_wait_ms_.push_back(std::chrono::duration<double, std::milli>(now - p.since).count());
    late_samples_ += p.late_samples;
    late_samples_max_ = std::max(late_samples_max_, p.late_samples);
    if (!complete) ++incomplete_trials_;
    last_closed_[p.trial.user] = {p.trial, p.closed_by};
    Evaluate(std::move(p.trial), p.closed_by, complete ? 0u : kTrialSamplesIncomplete);
  }
  if (completion_wait_ms_.size() > 100000) {
    completion_wait_ms_.erase(completion_wait_ms_.begin(), completion_wait_ms_.begin() + 50000);
  }
}

bool Logger::IsClosed(const std::string& user, const core::TrialEventMsg& ev) const {
  // The same (user, trial) is the same trial only if the event's trial start (send time −
  // trial time) matches: a node restarted later may count its trials from the same number.
  const double tt = std::isfinite(ev.trial_time) ? ev.trial_time : 0.0;
  const int64_t start = ev.send_time_ns - Ns(tt);
  for (auto it = closed_.lower_bound({user, ev.trial, INT64_MIN});
       it != closed_.end() && it->user == user && it->trial == ev.trial; ++it) {
    if (std::llabs(it->start_ns - start) < Ns(kSameTrialTolerance_s)) return true;
  }
  return false;
}

void Logger::Open(const core::TrialEventMsg& ev, uint32_t flags) {
  OpenTrial t;
  t.user = std::string(core::NameView(ev.user_name));
  t.trial = ev.trial;
  const double tt = std::isfinite(ev.trial_time) ? ev.trial_time : 0.0;
  t.start_ns = ev.send_time_ns - Ns(tt);
  t.flags = flags;
  open_[t.user] = std::move(t);
}

void Logger::HandleEvent(const core::TrialEventMsg& ev) {
  const std::string user(core::NameView(ev.user_name));
  if (IsClosed(user, ev)) {
    // Drilling past the end point after T_simstop fails the trial (5.3): the result already
    // published is corrected once. Any other event of a closed trial is late (or a replay of
    // transient-local history after a restart): stored, not applied.
    for (Pending& p : pending_) {
      if (p.trial.user == user && p.trial.trial == ev.trial && ev.kind == Kind::kOvershoot) {
        p.trial.marks.overshoot = true;  // not evaluated yet: evaluated once, with it
        return;
      }
    }
    auto last = last_closed_.find(user);
    if (ev.kind == Kind::kOvershoot && last != last_closed_.end() &&
        last->second.trial.trial == ev.trial && !last->second.trial.marks.overshoot) {
      last->second.trial.marks.overshoot = true;
      ++corrected_results_;
      store_->Begin();
      store_->DeleteTrial(user, ev.trial, last->second.trial.start_ns);
      store_->Commit();
      const OpenTrial t = last->second.trial;
      Evaluate(t, last->second.closed_by + "+overshoot");
      return;
    }
    ++late_events_;
    return;
  }
  auto it = open_.find(user);
  if (ev.kind == Kind::kTrialStart) {
    if (it != open_.end()) {
      if (it->second.trial == ev.trial) {
        ++duplicate_events_;
        it->second.flags |= kTrialDuplicateEvent;
        return;
      }
      it->second.marks.closed_s = (ev.send_time_ns - it->second.start_ns) * 1e-9;
      Close(user, "superseded", kTrialSuperseded);
    }
    Open(ev, 0);
    open_[user].seen.insert(static_cast<uint32_t>(ev.kind));
    return;
  }
  const bool closing =
      ev.kind == Kind::kSimStop || ev.kind == Kind::kTimeLimit || ev.kind == Kind::kTrialStop;
  const bool marking = closing || ev.kind == Kind::kSimStart || ev.kind == Kind::kDrillStart ||
                       ev.kind == Kind::kOvershoot;
  if (it != open_.end() && it->second.trial != ev.trial) {
    if (ev.trial < it->second.trial) {
      ++late_events_;  // an older trial's event after a newer trial started
      return;
    }
    if (!marking) return;
    it->second.marks.closed_s = (ev.send_time_ns - it->second.start_ns) * 1e-9;
    Close(user, "superseded", kTrialSuperseded);
    it = open_.end();
  }
  if (it == open_.end()) {
    if (!marking) return;  // informational events (pause/play, peer lost) outside a trial
    Open(ev, kTrialMissingStart);
    it = open_.find(user);
  }
  OpenTrial& t = it->second;
  const uint32_t kind = static_cast<uint32_t>(ev.kind);
  if (!t.seen.insert(kind).second && marking) {
    ++duplicate_events_;
    t.flags |= kTrialDuplicateEvent;
    return;  // the first one counts
  }
  const double tt =
      std::isfinite(ev.trial_time) ? ev.trial_time : (ev.send_time_ns - t.start_ns) * 1e-9;
  if (tt < t.last_trial_time) {
    ++out_of_order_events_;
    t.flags |= kTrialOutOfOrder;
  }
  t.last_trial_time = std::max(t.last_trial_time, tt);
  if (closing) t.stop_sample_seq = ev.sample_sequence;
  switch (ev.kind) {
    case Kind::kSimStart:
      t.marks.sim_start_s = tt;
      break;
    case Kind::kDrillStart:
      t.marks.drill_start_s = tt;
      break;
    case Kind::kOvershoot:
      t.marks.overshoot = true;
      break;
    case Kind::kSimStop:
      t.marks.sim_stop_s = tt;
      t.sim_stop_send_ns = ev.send_time_ns;
      Close(user, "sim_stop", 0);
      break;
    case Kind::kTimeLimit:
      t.marks.closed_s = tt;
      Close(user, "time_limit", 0);
      break;
    case Kind::kTrialStop:
      t.marks.closed_s = tt;
      Close(user, "trial_stop", 0);
      break;
    default:
      break;
  }
}

void Logger::Close(const std::string& user, const std::string& closed_by, uint32_t extra_flags) {
  auto it = open_.find(user);
  if (it == open_.end()) return;
  OpenTrial t = std::move(it->second);
  open_.erase(it);
  t.flags |= extra_flags;
  closed_.insert({t.user, t.trial, t.start_ns});
  // Evaluated once its samples are in (EvaluatePending, at the end of this batch or a later
  // one): a sample sent before the closing event may arrive after it.
  Pending p;
  p.to_ns = WindowEnd(t);
  p.trial = std::move(t);
  p.closed_by = closed_by;
  p.no_wait = closed_by == "logger_stop";  // its window ends at the logger's own clock
  p.since = std::chrono::steady_clock::now();
  pending_.push_back(std::move(p));
  closed_count_.fetch_add(1);
}

evaluation::FeatureVector Logger::Weights() {
  if (config_.weights != "first-trials") return evaluation::kTable52Weights;
  const auto trainer =
      store_->TrialVectors(static_cast<uint32_t>(core::WireRole::kTrainer), true, 0);
  const auto firsts = store_->TrialVectors(static_cast<uint32_t>(core::WireRole::kStudent), false,
                                           config_.first_trials);
  if (firsts.empty() || (!config_.reference && trainer.empty())) {
    return evaluation::kTable52Weights;
  }
  evaluation::FeatureVector p_t{};
  if (config_.reference) {
    p_t = *config_.reference;
  } else {
    for (const auto& p : trainer)
      for (int i = 0; i < 7; ++i) p_t[i] += p[i] / trainer.size();
  }
  try {
    return evaluation::WeightsFromFirstTrials(p_t, firsts);
  } catch (const core::InputError&) {
    return evaluation::kTable52Weights;  // no usable first-trial distance yet
  }
}

void Logger::Evaluate(OpenTrial t, const std::string& closed_by, uint32_t extra_flags) {
  const auto t_eval = std::chrono::steady_clock::now();
  const int64_t to_ns = WindowEnd(t);
  std::vector<evaluation::Sample> samples =
      store_->TrialSamples(t.user, t.start_ns, to_ns, config_.drill_axis);
  const bool in_contact = StartedInContact(samples, t.marks, config_.start_in_contact_s);
  TrialRow row;
  row.user_name = t.user;
  row.role = users_.count(t.user)         ? users_[t.user].role
             : stored_role_.count(t.user) ? stored_role_[t.user]
                                          : 0;
  row.trial = t.trial;
  row.start_ns = t.start_ns;
  row.stop_ns = to_ns;
  row.closed_by = closed_by;
  // Gaps are attributed to the trial by the send time of the sample after them.
  row.missing_samples = store_->MissingSamples(t.user, t.start_ns, to_ns);
  row.sim_stop_send_ns = t.sim_stop_send_ns;
  row.metrics = evaluation::EvaluateTrial(std::move(samples), t.marks, config_.evaluation);
  row.flags = t.flags | extra_flags;
  if (in_contact) row.flags |= kTrialStartedInContact;
  if (row.role != static_cast<uint32_t>(core::WireRole::kStudent)) row.flags |= kTrialTrainer;
  if (!row.metrics.finished) row.flags |= kTrialNoSimStop;
  if (row.missing_samples > 0) row.flags |= kTrialSequenceGaps;
  if (row.metrics.features.non_finite > 0) row.flags |= kTrialNonFinite;
  if (row.metrics.no_contact) row.flags |= kTrialNoContact;
  row.p = evaluation::ToVector(row.metrics.features, config_.evaluation.whole_meaning);

  // Reference p_t: --reference, else the mean of the finished trainer trials stored so far.
  std::optional<evaluation::FeatureVector> p_t = config_.reference;
  if (!p_t) {
    const auto trainer =
        store_->TrialVectors(static_cast<uint32_t>(core::WireRole::kTrainer), true, 0);
    if (!trainer.empty()) {
      evaluation::FeatureVector mean{};
      for (const auto& p : trainer)
        for (int i = 0; i < 7; ++i) mean[i] += p[i] / trainer.size();
      p_t = mean;
    }
  }
  const evaluation::FeatureVector w = Weights();
  row.distance = p_t ? evaluation::WeightedDistance(*p_t, row.p, w) : kNaN;
  row.distance_abs = p_t ? evaluation::WeightedAbsDistance(*p_t, row.p, w) : kNaN;

  core::TrialResultMsg r;
  r.sequence_number = ++result_seq_;
  r.user_name = core::MakeName(t.user);
  r.trial = t.trial;
  r.success = Judged(row.flags) && row.metrics.skillful;
  r.skill_level = row.metrics.skill_level_percent;
  r.features = row.p;
  r.distance = row.distance;
  r.t_sim_start = row.metrics.features.T_simstart;
  r.t_drill_start = row.metrics.features.T_drillstart;
  r.t_sim_stop = row.metrics.features.T_simstop;
  r.flags = row.flags;
  r.send_time_ns = core::MonotonicNs();
  if (!result_writer_->Write(r)) {
    std::fprintf(stderr, "eval_logger: the DDS writer refused the TrialResult of %s trial %u\n",
                 t.user.c_str(), t.trial);
  }
  evaluate_ms_.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_eval).count());
  row.result_send_ns = r.send_time_ns;
  ++results_published_;
  ++trials_closed_;
  if (t.sim_stop_send_ns != 0) {
    result_latency_ms_.push_back((r.send_time_ns - t.sim_stop_send_ns) * 1e-6);
  }
  store_->Begin();
  store_->InsertTrial(row);
  store_->Commit();
}

nlohmann::json Logger::StatsJson() const {
  nlohmann::json j;
  j["rows_inserted"] = store_->rows_inserted();
  j["batches"] = batches_;
  j["commit_ms"] = {
      {"p50", Percentile(commit_ms_, 0.5)},
      {"p99", Percentile(commit_ms_, 0.99)},
      {"max", commit_ms_.empty() ? kNaN : *std::max_element(commit_ms_.begin(), commit_ms_.end())}};
  j["queue_dropped"] = {{"haptic_state", q_state_.dropped()},
                        {"contact", q_contact_.dropped()},
                        {"scene_state", q_scene_.dropped()},
                        {"training_command", q_command_.dropped()},
                        {"cue", q_cue_.dropped()},
                        {"trial_event", q_event_.dropped()},
                        {"trial_result", q_result_.dropped()}};
  uint64_t missing = 0;
  nlohmann::json users = nlohmann::json::object();
  for (const auto& [name, u] : users_) {
    users[name] = {
        {"samples", u.samples},           {"missing_samples", u.missing}, {"gaps", u.gaps},
        {"out_of_order", u.out_of_order}, {"non_finite", u.non_finite},   {"role", u.role}};
    missing += u.missing;
  }
  j["users"] = users;
  j["lost_samples"] = missing + q_state_.dropped() + q_contact_.dropped();
  j["trials_closed"] = trials_closed_;
  j["results_published"] = results_published_;
  j["late_events"] = late_events_;
  j["restored"] = {{"users", restored_users_},
                   {"events", restored_events_},
                   {"open_trials", restored_open_trials_},
                   {"replayed_events", replayed_events_}};
  j["corrected_results"] = corrected_results_;
  // Samples of a closed trial's window stored after its closing event was handled, and how
  // long the trials waited for them (LoggerConfig::completion_wait_ms).
  j["completion"] = {{"late_samples", late_samples_},
                     {"late_samples_max_per_trial", late_samples_max_},
                     {"incomplete_trials", incomplete_trials_},
                     {"wait_ms",
                      {{"p50", Percentile(completion_wait_ms_, 0.5)},
                       {"p99", Percentile(completion_wait_ms_, 0.99)},
                       {"max", Percentile(completion_wait_ms_, 1.0)},
                       {"count", completion_wait_ms_.size()}}}};
  j["duplicate_events"] = duplicate_events_;
  j["out_of_order_events"] = out_of_order_events_;
  j["non_finite_samples"] = non_finite_samples_;
  j["result_latency_ms"] = {{"p50", Percentile(result_latency_ms_, 0.5)},
                            {"p99", Percentile(result_latency_ms_, 0.99)},
                            {"count", result_latency_ms_.size()}};
  auto pct = [](const std::vector<double>& v) {
    return nlohmann::json{
        {"p50", Percentile(v, 0.5)}, {"p99", Percentile(v, 0.99)}, {"max", Percentile(v, 1.0)}};
  };
  // Where the TrialResult latency goes: DDS transit of EV_SIM_STOP, its wait in the queue and
  // batch until the writer thread handles it, the evaluation (queries + metrics + write).
  j["sim_stop_transit_ms"] = pct(event_transit_ms_);
  j["sim_stop_wait_ms"] = pct(event_wait_ms_);
  j["evaluate_ms"] = pct(evaluate_ms_);
  j["checkpoint_max_ms"] = checkpoint_max_ms_.load();
  j["error"] = error_;
  return j;
}

}  // namespace hvt::eval_logger
