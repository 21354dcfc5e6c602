#pragma once
// The eval_logger's SQLite database (schema: README.md "Database schema"). WAL journal,
// synchronous=NORMAL (a killed process loses no committed transaction), prepared statements,
// one transaction per batch. Not thread safe: one thread (the writer thread) owns a Store.
#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/evaluation/features.hpp"

namespace hvt::eval_logger {

/// PRAGMA user_version of the schema this build writes and reads. Version 1 (without
/// haptic_state.vendor and .strategy) is read as it is and migrated when opened for writing.
inline constexpr int kSchemaVersion = 2;
/// meta.value of key 'schema'.
inline constexpr const char* kSchemaName = "hvt.eval_logger";

/// Row flags (column `flags`).
enum RowFlags : uint32_t {
  kFlagNonFinite = 1,   ///< a value was NaN/inf: stored as received (NaN reads back as NULL)
  kFlagOutOfOrder = 2,  ///< sequence number not above the last one of this user/incarnation
};

/// Trial flags (trial.flags).
enum TrialFlags : uint32_t {
  kTrialNoSimStop = 1,          ///< closed without T_simstop (time limit, stop, logger limit)
  kTrialMissingStart = 2,       ///< no EV_TRIAL_START seen: opened by a later event
  kTrialDuplicateEvent = 4,     ///< an event kind arrived twice (the first counts)
  kTrialOutOfOrder = 8,         ///< events arrived out of order (sequence or trial time)
  kTrialNonFinite = 16,         ///< samples with non-finite values were skipped
  kTrialSuperseded = 32,        ///< a newer trial of the user started before this one closed
  kTrialNoContact = 64,         ///< never touched the bone
  kTrialSequenceGaps = 128,     ///< samples of this user were lost during the trial
  kTrialLoggerTimeLimit = 256,  ///< closed by the logger's watchdog (no event at all)
  kTrialStartedInContact = core::kTrialFlagStartedInContact,    ///< 512: not a valid trial
  kTrialSamplesIncomplete = core::kTrialFlagSamplesIncomplete,  ///< 1024: evaluated after the wait
  kTrialTrainer = core::kTrialFlagTrainer,  ///< 2048: a trainer's / model's trial (not judged)
};

/// A trial judged as a trainee's (skillful yes/no, TrialResult.success): neither started in
/// contact nor a trainer's / trainer model's own trial.
inline bool Judged(uint32_t trial_flags) {
  return (trial_flags & (kTrialStartedInContact | kTrialTrainer)) == 0;
}

/// A trial that started in contact: its evaluated start (EV_SIM_START, else the first sample
/// out of free space) is before `within_s`, or a sample in [0, within_s) is not in free space
/// (scene_state ≠ 0). `samples` as Store::TrialSamples gives them.
bool StartedInContact(const std::vector<evaluation::Sample>& samples,
                      const evaluation::TrialMarks& marks, double within_s);

/// Thrown for a database that is not ours (another schema version, not SQLite, corrupt); the
/// file is never modified. Derives from InputError: exit code 2.
class DatabaseError : public core::InputError {
 public:
  using core::InputError::InputError;
};

template <class T>
struct Stamped {
  T msg;
  int64_t arrival_ns = 0;
};

/// One closed trial as stored in table `trial`.
struct TrialRow {
  std::string user_name;
  uint32_t role = 0;
  uint32_t trial = 0;
  int64_t start_ns = 0;
  int64_t stop_ns = 0;
  std::string closed_by;
  uint32_t flags = 0;
  uint64_t missing_samples = 0;
  evaluation::TrialMetrics metrics;
  evaluation::FeatureVector p{};
  double distance = 0.0;
  double distance_abs = 0.0;
  int64_t sim_stop_send_ns = 0;  ///< EV_SIM_STOP's send time (0 = none)
  int64_t result_send_ns = 0;
};

class Store {
 public:
  enum class Mode { kWrite, kRead };
  /// Opens or creates `path`. Checks, before anything is written: an existing non-empty file
  /// must be an SQLite database that passes quick_check and carries schema kSchemaName version
  /// kSchemaVersion (or be an empty SQLite database); version 1 is read as it is and, for
  /// kWrite, migrated in one transaction by adding columns (migrated_from() says so; nothing
  /// recorded changes). Throws DatabaseError (file untouched) for
  /// another schema/version, a non-SQLite or corrupt file; core::InputError when the path
  /// cannot be created or written (kWrite) or does not exist (kRead).
  Store(const std::string& path, Mode mode);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  void Begin();
  void Commit();

  void Insert(const Stamped<core::HapticStateMsg>& s, uint32_t flags);
  void Insert(const Stamped<core::ContactMsg>& s, uint32_t flags);
  void Insert(const Stamped<core::SceneStateMsg>& s);
  void Insert(const Stamped<core::TrainingCommandMsg>& s);
  void Insert(const Stamped<core::CueMsg>& s);
  void Insert(const Stamped<core::TrialEventMsg>& s, uint32_t flags);
  void Insert(const Stamped<core::TrialResultMsg>& s);
  /// One sequence gap: `missing` samples after `after_seq`; `send_ns` of the sample after it.
  void InsertGap(const std::string& user, uint64_t incarnation, uint32_t trial, uint64_t after_seq,
                 uint64_t missing, int64_t send_ns, int64_t arrival_ns);
  /// Samples lost (sequence gaps) of `user` whose next received sample was sent in
  /// [from_ns, to_ns].
  uint64_t MissingSamples(const std::string& user, int64_t from_ns, int64_t to_ns);
  void InsertTrial(const TrialRow& t);
  /// Removes the evaluated trial (before it is evaluated again).
  void DeleteTrial(const std::string& user, uint32_t trial, int64_t start_ns);

  /// Samples of `user` with send_ns in [from_ns, to_ns], projected on `axis`, t relative to
  /// `from_ns`. NULL (stored NaN) reads back as NaN. `lost_before` is set on the samples a
  /// sequence_gap row names (the sample after the gap).
  std::vector<evaluation::Sample> TrialSamples(const std::string& user, int64_t from_ns,
                                               int64_t to_ns, const core::Vec3& axis);
  /// What a restarted logger needs of a file it wrote before (see README "Restart").
  struct LastSample {
    std::string user_name;
    uint32_t user_id = 0;
    uint32_t role = 0;
    uint64_t incarnation = 0;
    uint64_t seq = 0;  ///< of the last stored sample not flagged out of order
    int64_t send_ns = 0;
  };
  /// Per user name, its last stored in-order sample (found through the (user_name, send_ns)
  /// index: no scan of the table).
  std::vector<LastSample> LastSamples();
  /// Every stored TrialEvent in the order it was stored, with its row flags.
  struct StoredEvent {
    Stamped<core::TrialEventMsg> event;
    uint32_t flags = 0;
  };
  std::vector<StoredEvent> Events();

  /// p vectors (5.13) of stored trials: of users with `role`, finished (T_simstop) and without
  /// overshoot when `finished_only`; at most the first `first_n` trials per user (0 = all).
  std::vector<evaluation::FeatureVector> TrialVectors(uint32_t role, bool finished_only,
                                                      int first_n);

  void SetMeta(const std::string& key, const std::string& value);
  std::optional<std::string> Meta(const std::string& key);

  sqlite3* db() { return db_; }
  const std::string& path() const { return path_; }
  /// Rows inserted since construction.
  uint64_t rows_inserted() const { return rows_; }
  /// The schema version this file had when opened, if this Store migrated it; 0 otherwise.
  int migrated_from() const { return migrated_from_; }

 private:
  sqlite3_stmt* Prepare(const char* sql);
  sqlite3_stmt* PrepareInsert(const char* table);
  void Exec(const char* sql);
  void Step(sqlite3_stmt* st, const char* what);
  void CreateSchema();

  void MigrateFrom(int version);

  std::string path_;
  int migrated_from_ = 0;
  sqlite3* db_ = nullptr;
  std::vector<sqlite3_stmt*> statements_;
  sqlite3_stmt *ins_state_ = nullptr, *ins_contact_ = nullptr, *ins_scene_ = nullptr,
               *ins_command_ = nullptr, *ins_cue_ = nullptr, *ins_event_ = nullptr,
               *ins_result_ = nullptr, *ins_gap_ = nullptr, *ins_trial_ = nullptr,
               *sel_samples_ = nullptr;
  uint64_t rows_ = 0;
};

/// Opens `path` read-only with the checks of Store (for export, report and tests).
/// Runs `sql` and returns the column names and rows as text (NULL as "").
struct QueryResult {
  std::vector<std::string> columns;
  std::vector<int> types;  ///< SQLITE_INTEGER / FLOAT / TEXT / NULL of the first non-NULL row
  std::vector<std::vector<std::string>> rows;
};
QueryResult Query(sqlite3* db, const std::string& sql);
/// `s` as an SQL string literal.
std::string SqlQuote(const std::string& s);

}  // namespace hvt::eval_logger
