#pragma once
// eval_logger (thesis Ch. 5; nodes/eval_logger/README.md): records every topic into one SQLite
// database and evaluates every trial from what it stored, publishing a TrialResult.
//
// Threads: the DDS receive threads only copy each sample into a bounded queue (a mutex held
// for one copy; a full queue drops the sample and counts it, never blocks). One writer thread
// swaps the queues out every batch period (≤ 100 ms), inserts the batch in one transaction
// with prepared statements, commits, then runs the trial logic on the committed data.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "hvt/evaluation/distance.hpp"
#include "hvt/evaluation/features.hpp"
#include "hvt/transport/typed.hpp"
#include "store.hpp"

namespace hvt::eval_logger {

struct LoggerConfig {
  double batch_period_ms = 50.0;  ///< commit period; ≤ 100 ms (kill -9 loses at most one batch)
  std::size_t state_queue_capacity = 1 << 16;  ///< HapticState and Contact samples per queue
  std::size_t other_queue_capacity = 4096;     ///< per queue of the other topics
  evaluation::EvaluationConfig evaluation;
  core::Vec3 drill_axis{0.0, 0.0, 1.0};  ///< thrust = measured force · axis (thesis §2.4)
  /// A trial still open this long after its time limit is closed by the logger [s].
  double time_limit_grace_s = 2.0;
  /// Weights of D_ts: "table52" (thesis Table 5.2) or "first-trials" (eq. 5.9 from the first
  /// `first_trials` trials of every student in the database; Table 5.2 until there is one).
  std::string weights = "table52";
  int first_trials = 1;
  /// Trainer reference p_t (5.13); empty = mean of the finished trainer trials in the database.
  std::optional<evaluation::FeatureVector> reference;
  /// A closed trial is evaluated once the user's samples up to the closing event's tick
  /// (TrialEvent.sample_sequence) and up to the end of the window (send time) are stored;
  /// after this long without them it is evaluated with what is stored, flag 1024 [ms].
  double completion_wait_ms = 200.0;
  /// A trial whose evaluated start (T_simstart) is earlier than this, or whose samples in
  /// [0, this) are not in free space (scene_state ≠ 0), started in contact: flag 512 [s].
  double start_in_contact_s = 0.05;
};

/// Throws core::InputError naming the field for a bad configuration.
void Validate(const LoggerConfig& config);

/// Bounded queue between a DDS receive thread (Push) and the writer thread (SwapOut). Push
/// copies into preallocated storage (no allocation once both buffers reached capacity) and
/// never waits for the writer: SwapOut exchanges the buffers under the same short lock.
template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) { items_.reserve(capacity); }
  bool Push(const T& msg, int64_t arrival_ns) {
    std::lock_guard<std::mutex> lock(mu_);
    if (items_.size() >= capacity_) {
      ++dropped_;
      return false;
    }
    items_.push_back({msg, arrival_ns});
    return true;
  }
  /// Moves every queued item into `out` (cleared first; its capacity is reused).
  void SwapOut(std::vector<Stamped<T>>& out) {
    out.clear();
    if (out.capacity() < capacity_) out.reserve(capacity_);
    std::lock_guard<std::mutex> lock(mu_);
    items_.swap(out);
  }
  uint64_t dropped() const {
    std::lock_guard<std::mutex> lock(mu_);
    return dropped_;
  }

 private:
  std::size_t capacity_;
  mutable std::mutex mu_;
  std::vector<Stamped<T>> items_;
  uint64_t dropped_ = 0;
};

class Logger {
 public:
  /// Subscribes to every topic and creates the TrialResult writer. The store must be open.
  Logger(const LoggerConfig& config, std::unique_ptr<Store> store,
         transport::Participant& participant);
  ~Logger();
  void Start();
  /// Stops the writer thread after a last batch; trials still open are closed
  /// ("logger_stop") and evaluated.
  void Stop();
  /// True once the writer thread has stopped on an error (e.g. the disk is full); the error
  /// was printed as one line and is in StatsJson()["error"].
  bool Failed() const { return failed_.load(); }
  /// Trials closed so far (evaluated, or waiting for their samples); any thread.
  uint64_t TrialsClosed() const { return closed_count_.load(); }
  /// Counters (call after Stop, or accept slightly stale numbers).
  nlohmann::json StatsJson() const;

 private:
  struct UserSeq {
    uint64_t incarnation = 0;
    uint64_t last = 0;
    bool any = false;
  };
  struct OpenTrial {
    std::string user;
    uint32_t trial = 0;
    int64_t start_ns = 0;
    evaluation::TrialMarks marks;
    uint32_t flags = 0;
    uint64_t missing = 0;
    int64_t sim_stop_send_ns = 0;
    double last_trial_time = 0.0;
    std::set<uint32_t> seen;
    uint64_t stop_sample_seq = 0;  ///< closing event's TrialEvent.sample_sequence (0: none)
  };
  /// What has been stored of a user's samples (current incarnation).
  struct Arrived {
    uint64_t incarnation = 0;
    uint64_t max_seq = 0;
    int64_t max_send_ns = INT64_MIN;
  };
  /// A closed trial waiting for its last samples (see LoggerConfig::completion_wait_ms).
  struct Pending {
    OpenTrial trial;
    std::string closed_by;
    int64_t to_ns = 0;                            ///< window end (send time)
    std::chrono::steady_clock::time_point since;  ///< when it was closed
    uint64_t late_samples = 0;                    ///< samples of its window stored after that
    bool no_wait = false;  ///< closed by the logger's stop: evaluated with what is stored
  };
  struct UserStats {
    uint64_t samples = 0, missing = 0, gaps = 0, out_of_order = 0, non_finite = 0;
    uint32_t role = 0;
  };

  void Run();
  /// On a file written before (a restarted logger): the last stored sequence number of every
  /// user and incarnation (so that the downtime becomes a sequence gap) and the stored events
  /// applied again (so that the trials still open come back with their marks and flags).
  void Restore();
  /// A TrialEvent already stored before this logger started (a transient-local replay).
  bool Replayed(const core::TrialEventMsg& ev) const;
  void Tick(bool final);
  void HandleEvent(const core::TrialEventMsg& ev);
  void Open(const core::TrialEventMsg& ev, uint32_t flags);
  bool IsClosed(const std::string& user, const core::TrialEventMsg& ev) const;
  void Close(const std::string& user, const std::string& closed_by, uint32_t extra_flags);
  /// Window end (send time, exclusive) of a closed trial.
  int64_t WindowEnd(const OpenTrial& t) const;
  bool Complete(const Pending& p) const;
  /// Evaluates the pending trials whose samples are in (or all of them when `all`).
  void EvaluatePending(bool all);
  void Evaluate(OpenTrial t, const std::string& closed_by, uint32_t extra_flags = 0);
  evaluation::FeatureVector Weights();

  LoggerConfig config_;
  std::unique_ptr<Store> store_;
  BoundedQueue<core::HapticStateMsg> q_state_;
  BoundedQueue<core::ContactMsg> q_contact_;
  BoundedQueue<core::SceneStateMsg> q_scene_;
  BoundedQueue<core::TrainingCommandMsg> q_command_;
  BoundedQueue<core::CueMsg> q_cue_;
  BoundedQueue<core::TrialEventMsg> q_event_;
  BoundedQueue<core::TrialResultMsg> q_result_;
  std::unique_ptr<transport::Writer<core::TrialResultMsg>> result_writer_;
  std::vector<std::unique_ptr<transport::RawReader>> readers_;

  // Writer-thread state.
  std::vector<Stamped<core::HapticStateMsg>> b_state_;
  std::vector<Stamped<core::ContactMsg>> b_contact_;
  std::vector<Stamped<core::SceneStateMsg>> b_scene_;
  std::vector<Stamped<core::TrainingCommandMsg>> b_command_;
  std::vector<Stamped<core::CueMsg>> b_cue_;
  std::vector<Stamped<core::TrialEventMsg>> b_event_;
  std::vector<Stamped<core::TrialResultMsg>> b_result_;
  std::map<uint32_t, UserSeq> seq_;         // by user_id
  std::map<std::string, UserStats> users_;  // by user name
  std::map<std::string, OpenTrial> open_;   // by user name
  // Evaluated trials: (user, trial, start) — see IsClosed.
  struct ClosedKey {
    std::string user;
    uint32_t trial;
    int64_t start_ns;
    bool operator<(const ClosedKey& o) const {
      return std::tie(user, trial, start_ns) < std::tie(o.user, o.trial, o.start_ns);
    }
  };
  static constexpr double kSameTrialTolerance_s = 1.0;
  std::set<ClosedKey> closed_;
  struct ClosedTrial {
    OpenTrial trial;
    std::string closed_by;
  };
  std::map<std::string, ClosedTrial> last_closed_;  // by user: for a late EV_OVERSHOOT
  std::map<std::string, Arrived> arrived_;          // by user name
  std::vector<Pending> pending_;
  std::vector<double> completion_wait_ms_;
  uint64_t late_samples_ = 0, late_samples_max_ = 0, incomplete_trials_ = 0;
  std::map<std::string, uint64_t> last_event_seq_;
  std::map<std::string, uint32_t> stored_role_;  // by user name: role in the stored samples
  // (user, seq, send time, kind) of every event stored before this logger started.
  std::set<std::tuple<std::string, uint64_t, int64_t, uint32_t>> stored_events_;
  uint64_t restored_users_ = 0, restored_events_ = 0, restored_open_trials_ = 0;
  uint64_t replayed_events_ = 0;
  std::vector<double> result_latency_ms_, commit_ms_, evaluate_ms_, event_wait_ms_,
      event_transit_ms_;
  std::atomic<double> checkpoint_max_ms_{0.0};
  std::thread checkpoint_thread_;
  uint64_t batches_ = 0, trials_closed_ = 0, results_published_ = 0;
  uint64_t corrected_results_ = 0;
  uint64_t late_events_ = 0, duplicate_events_ = 0, out_of_order_events_ = 0;
  uint64_t non_finite_samples_ = 0;
  uint64_t result_seq_ = 0;

  mutable std::mutex run_mu_;
  std::condition_variable run_cv_;
  bool stop_ = false;
  bool wake_ = false;  // a closing event arrived (guarded by run_mu_)
  std::thread thread_;
  std::atomic<bool> failed_{false};
  std::atomic<uint64_t> closed_count_{0};
  std::string error_;  // writer thread failure (e.g. disk full), reported by StatsJson
};

}  // namespace hvt::eval_logger
