#include "store.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

namespace hvt::eval_logger {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Schema version 1. Every table keeps the sample's send time (send_ns, the publisher's
// CLOCK_MONOTONIC) and its arrival time (arrival_ns, the logger's hand-over time).
constexpr const char* kSchemaSql = R"SQL(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE haptic_state(
  id INTEGER PRIMARY KEY, user_id INTEGER NOT NULL, user_name TEXT NOT NULL,
  role INTEGER, device_mode INTEGER, incarnation INTEGER, seq INTEGER NOT NULL,
  send_ns INTEGER NOT NULL, arrival_ns INTEGER NOT NULL,
  px REAL, py REAL, pz REAL, qw REAL, qx REAL, qy REAL, qz REAL,
  vx REAL, vy REAL, vz REAL, wx REAL, wy REAL, wz REAL,
  fx REAL, fy REAL, fz REAL, tx REAL, ty REAL, tz REAL, cfx REAL, cfy REAL, cfz REAL,
  passivity_energy REAL, scene_state INTEGER, peer_seq INTEGER, progress REAL,
  indicator_force REAL, indicator_velocity REAL, indicator_acceleration REAL,
  force_indicator INTEGER, acoustic_cue INTEGER, end_warning INTEGER, scene_events INTEGER,
  coupling_in REAL, coupling_out REAL, flags INTEGER NOT NULL, vendor INTEGER, strategy INTEGER);
CREATE INDEX haptic_state_user_time ON haptic_state(user_name, send_ns);
CREATE TABLE contact(
  id INTEGER PRIMARY KEY, user_id INTEGER NOT NULL, send_ns INTEGER NOT NULL,
  arrival_ns INTEGER NOT NULL, in_contact INTEGER, object_id INTEGER,
  ex REAL, ey REAL, ez REAL, nx REAL, ny REAL, nz REAL, ax REAL, ay REAL, az REAL,
  depth REAL, pose_seq INTEGER, pose_send_ns INTEGER, flags INTEGER NOT NULL);
CREATE TABLE scene_state(
  id INTEGER PRIMARY KEY, seq INTEGER, send_ns INTEGER NOT NULL, arrival_ns INTEGER NOT NULL,
  scene_name TEXT, scene_state INTEGER, object_count INTEGER, user_count INTEGER);
CREATE TABLE training_command(
  id INTEGER PRIMARY KEY, seq INTEGER, send_ns INTEGER NOT NULL, arrival_ns INTEGER NOT NULL,
  kind INTEGER, target_user TEXT, scenario TEXT, strategy TEXT, parameter TEXT, value REAL,
  trial INTEGER, text TEXT);
CREATE TABLE cue(
  id INTEGER PRIMARY KEY, seq INTEGER, send_ns INTEGER NOT NULL, arrival_ns INTEGER NOT NULL,
  target_user TEXT, kind INTEGER, code INTEGER, intensity REAL, text TEXT);
CREATE TABLE trial_event(
  id INTEGER PRIMARY KEY, seq INTEGER, send_ns INTEGER NOT NULL, arrival_ns INTEGER NOT NULL,
  user_name TEXT, trial INTEGER, kind INTEGER, trial_time REAL, px REAL, py REAL, pz REAL,
  force REAL, flags INTEGER NOT NULL);
CREATE TABLE trial_result(
  id INTEGER PRIMARY KEY, seq INTEGER, send_ns INTEGER NOT NULL, arrival_ns INTEGER NOT NULL,
  user_name TEXT, trial INTEGER, success INTEGER, skill_level REAL,
  p0 REAL, p1 REAL, p2 REAL, p3 REAL, p4 REAL, p5 REAL, p6 REAL, distance REAL,
  t_sim_start REAL, t_drill_start REAL, t_sim_stop REAL);
CREATE TABLE sequence_gap(
  id INTEGER PRIMARY KEY, user_name TEXT, incarnation INTEGER, trial INTEGER,
  after_seq INTEGER, missing INTEGER, send_ns INTEGER, arrival_ns INTEGER);
CREATE INDEX sequence_gap_user_time ON sequence_gap(user_name, send_ns);
CREATE TABLE trial(
  id INTEGER PRIMARY KEY, user_name TEXT NOT NULL, role INTEGER, trial INTEGER NOT NULL,
  start_ns INTEGER, stop_ns INTEGER, closed_by TEXT, flags INTEGER NOT NULL,
  samples INTEGER, non_finite INTEGER, missing_samples INTEGER,
  skill_level REAL, skillful INTEGER, overshoot INTEGER, finished INTEGER,
  distance REAL, distance_abs REAL,
  F_w REAL, F_cor REAL, F_dr REAL, v_w REAL, v_cor REAL, v_dr REAL,
  T_w REAL, T_cor REAL, T_dr REAL, T_simstart REAL, T_drillstart REAL, T_simstop REAL,
  F_wrong REAL, v_wrong REAL, T_wrong REAL,
  p0 REAL, p1 REAL, p2 REAL, p3 REAL, p4 REAL, p5 REAL, p6 REAL,
  sim_stop_send_ns INTEGER, result_send_ns INTEGER);
CREATE INDEX trial_user ON trial(user_name, trial);
)SQL";

bool FileNonEmpty(const std::string& path, bool* exists) {
  struct stat st;
  *exists = ::stat(path.c_str(), &st) == 0;
  return *exists && st.st_size > 0;
}

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

class Binder {
 public:
  /// `with_id`: the first parameter is the INTEGER PRIMARY KEY, bound NULL (= next rowid).
  explicit Binder(sqlite3_stmt* st, bool with_id = true) : st_(st) {
    sqlite3_reset(st_);
    if (with_id) {
      sqlite3_bind_null(st_, 1);
      i_ = 1;
    }
  }
  Binder& I(int64_t v) {
    sqlite3_bind_int64(st_, ++i_, v);
    return *this;
  }
  Binder& U(uint64_t v) { return I(static_cast<int64_t>(v)); }
  Binder& D(double v) {
    sqlite3_bind_double(st_, ++i_, v);  // NaN is stored as NULL by SQLite
    return *this;
  }
  Binder& V(const core::Vec3& v) { return D(v[0]).D(v[1]).D(v[2]); }
  Binder& T(std::string_view s) {
    sqlite3_bind_text(st_, ++i_, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    return *this;
  }

 private:
  sqlite3_stmt* st_;
  int i_ = 0;
};

double Col(sqlite3_stmt* st, int c) {
  return sqlite3_column_type(st, c) == SQLITE_NULL ? kNaN : sqlite3_column_double(st, c);
}

std::string Placeholders(int n) {
  std::string s = "(";
  for (int i = 0; i < n; ++i) s += i ? ",?" : "?";
  return s + ")";
}

}  // namespace

Store::Store(const std::string& path, Mode mode) : path_(path) {
  bool exists = false;
  const bool nonempty = FileNonEmpty(path, &exists);
  if (mode == Mode::kRead && !exists) {
    throw core::InputError("--db: '" + path + "' does not exist");
  }
  if (nonempty) {
    // Never modify a file that is not ours: look at it read-only first. SQLite creates the
    // -wal/-shm files of a WAL-mode file even for a read-only look; a refusal removes those
    // this look created, so the folder is as it was.
    struct SideFiles {
      std::string path;
      bool had_wal, had_shm, keep = false;
      ~SideFiles() {
        if (keep) return;
        if (!had_wal) std::remove((path + "-wal").c_str());
        if (!had_shm) std::remove((path + "-shm").c_str());
      }
    } side{path, FileExists(path + "-wal"), FileExists(path + "-shm")};
    char header[16] = {};
    std::ifstream f(path, std::ios::binary);
    f.read(header, sizeof header);
    if (!f || std::memcmp(header, "SQLite format 3", 16) != 0) {
      throw DatabaseError("--db: '" + path +
                          "' is not an SQLite database (or its header is corrupt); left untouched");
    }
    sqlite3* ro = nullptr;
    if (sqlite3_open_v2(path.c_str(), &ro, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string msg = ro ? sqlite3_errmsg(ro) : "out of memory";
      sqlite3_close(ro);
      throw DatabaseError("--db: cannot open '" + path + "': " + msg + "; left untouched");
    }
    QueryResult check, version, tables;
    try {
      check = Query(ro, "PRAGMA quick_check");
      version = Query(ro, "PRAGMA user_version");
      tables = Query(ro, "SELECT name FROM sqlite_master WHERE type='table'");
    } catch (const std::exception& e) {
      sqlite3_close(ro);
      throw DatabaseError("--db: '" + path + "' is corrupt (" + e.what() + "); left untouched");
    }
    const bool ok = !check.rows.empty() && check.rows[0][0] == "ok";
    const int v = version.rows.empty() ? 0 : std::stoi(version.rows[0][0]);
    std::string schema;
    if (ok && !tables.rows.empty()) {
      try {
        const QueryResult m = Query(ro, "SELECT value FROM meta WHERE key='schema'");
        if (!m.rows.empty()) schema = m.rows[0][0];
      } catch (const std::exception&) {
      }
    }
    sqlite3_close(ro);
    if (!ok) {
      // quick_check lists every problem, one per line: name the first one only.
      std::string first = check.rows.empty() ? "no answer" : check.rows[0][0];
      for (char& c : first) c = c == '\n' ? ';' : c;
      if (first.size() > 120) first = first.substr(0, 120) + "...";
      throw DatabaseError("--db: '" + path + "' is corrupt (quick_check: " + first +
                          "); left untouched");
    }
    // Version 1 lacks only haptic_state.vendor and .strategy: read as it is, migrated below.
    if (!tables.rows.empty() && ((v != kSchemaVersion && v != 1) || schema != kSchemaName)) {
      throw DatabaseError("--db: '" + path + "' has schema '" +
                          (schema.empty() ? "unknown" : schema) + "' version " + std::to_string(v) +
                          "; this build reads '" + kSchemaName + "' version " +
                          std::to_string(kSchemaVersion) + "; left untouched");
    }
    // Our name and version, but a table missing (a file cut short, edited by hand): refused
    // here, not as an SQL error at the first insert.
    if (!tables.rows.empty()) {
      for (const char* t : {"meta", "haptic_state", "contact", "scene_state", "training_command",
                            "cue", "trial_event", "trial_result", "sequence_gap", "trial"}) {
        bool found = false;
        for (const auto& row : tables.rows) found = found || row.at(0) == t;
        if (!found) {
          throw DatabaseError("--db: '" + path + "' has schema '" + schema + "' version " +
                              std::to_string(v) + " but no table '" + t + "'; left untouched");
        }
      }
    }
    side.keep = true;  // ours: opened for real below
  }
  const int flags =
      mode == Mode::kRead ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw core::InputError("--db: cannot " + std::string(mode == Mode::kRead ? "read" : "write") +
                           " '" + path + "': " + msg);
  }
  sqlite3_busy_timeout(db_, 2000);
  if (mode == Mode::kRead) return;
  try {
    const QueryResult jm = Query(db_, "PRAGMA journal_mode=WAL");
    if (jm.rows.empty() || jm.rows[0][0] != "wal") {
      throw core::InputError("cannot switch to WAL");
    }
    Exec("PRAGMA synchronous=NORMAL");
    const QueryResult tables = Query(db_, "SELECT name FROM sqlite_master WHERE type='table'");
    if (tables.rows.empty()) {
      CreateSchema();
    } else {
      const int v = std::stoi(Query(db_, "PRAGMA user_version").rows.at(0).at(0));
      if (v < kSchemaVersion) MigrateFrom(v);
    }
  } catch (const std::exception& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw core::InputError("--db: cannot write '" + path + "': " + e.what());
  }
  ins_state_ = PrepareInsert("haptic_state");
  ins_contact_ = PrepareInsert("contact");
  ins_scene_ = PrepareInsert("scene_state");
  ins_command_ = PrepareInsert("training_command");
  ins_cue_ = PrepareInsert("cue");
  ins_event_ = PrepareInsert("trial_event");
  ins_result_ = PrepareInsert("trial_result");
  ins_gap_ = PrepareInsert("sequence_gap");
  ins_trial_ = PrepareInsert("trial");
}

Store::~Store() {
  for (sqlite3_stmt* s : statements_) sqlite3_finalize(s);
  if (db_) sqlite3_close(db_);
}

void Store::CreateSchema() {
  Exec("BEGIN IMMEDIATE");
  Exec(kSchemaSql);
  Exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  Exec(("INSERT INTO meta VALUES('schema','" + std::string(kSchemaName) + "')").c_str());
  Exec("COMMIT");
}

void Store::MigrateFrom(int version) {
  // 1 → 2: the publisher's DDS vendor and active strategy of every HapticState (NULL in the
  // rows recorded before). Only columns are added; one transaction, so a crash leaves v1.
  Exec("BEGIN IMMEDIATE");
  if (version == 1) {
    Exec("ALTER TABLE haptic_state ADD COLUMN vendor INTEGER");
    Exec("ALTER TABLE haptic_state ADD COLUMN strategy INTEGER");
  }
  Exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  Exec("COMMIT");
  migrated_from_ = version;
}

sqlite3_stmt* Store::PrepareInsert(const char* table) {
  // One placeholder per column of the schema (the binders fill them in schema order).
  const QueryResult cols = Query(db_, std::string("PRAGMA table_info(") + table + ")");
  return Prepare(("INSERT INTO " + std::string(table) + " VALUES " +
                  Placeholders(static_cast<int>(cols.rows.size())))
                     .c_str());
}

sqlite3_stmt* Store::Prepare(const char* sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK) {
    throw std::runtime_error(std::string("sqlite prepare: ") + sqlite3_errmsg(db_));
  }
  statements_.push_back(st);
  return st;
}

void Store::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw std::runtime_error("sqlite: " + msg);
  }
}

void Store::Step(sqlite3_stmt* st, const char* what) {
  if (sqlite3_step(st) != SQLITE_DONE) {
    throw std::runtime_error(std::string("sqlite insert into ") + what + ": " +
                             sqlite3_errmsg(db_));
  }
  ++rows_;
}

void Store::Begin() { Exec("BEGIN"); }
void Store::Commit() { Exec("COMMIT"); }

void Store::Insert(const Stamped<core::HapticStateMsg>& s, uint32_t flags) {
  const auto& m = s.msg;
  Binder b(ins_state_);
  b.U(m.user_id)
      .T(core::NameView(m.user_name))
      .U(static_cast<uint32_t>(m.role))
      .U(static_cast<uint32_t>(m.device_mode))
      .U(m.incarnation)
      .U(m.sequence_number)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .V(m.position)
      .D(m.orientation[0])
      .D(m.orientation[1])
      .D(m.orientation[2])
      .D(m.orientation[3])
      .V(m.linear_velocity)
      .V(m.angular_velocity)
      .V(m.measured_force)
      .V(m.measured_torque)
      .V(m.commanded_force)
      .D(m.passivity_energy)
      .U(m.scene_state)
      .U(m.peer_sequence)
      .D(m.progress)
      .D(m.indicator_force)
      .D(m.indicator_velocity)
      .D(m.indicator_acceleration)
      .U(m.force_indicator)
      .U(m.acoustic_cue)
      .U(m.end_position_warning ? 1 : 0)
      .U(m.scene_events)
      .D(m.coupling_energy_in)
      .D(m.coupling_energy_out)
      .U(flags)
      .U(m.vendor)
      .U(m.strategy);
  Step(ins_state_, "haptic_state");
}

void Store::Insert(const Stamped<core::ContactMsg>& s, uint32_t flags) {
  const auto& m = s.msg;
  Binder b(ins_contact_);
  b.U(m.user_id)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .U(m.in_contact ? 1 : 0)
      .U(m.object_id)
      .V(m.entry_point)
      .V(m.normal)
      .V(m.axis)
      .D(m.depth)
      .U(m.pose_sequence)
      .I(m.pose_send_time_ns)
      .U(flags);
  Step(ins_contact_, "contact");
}

void Store::Insert(const Stamped<core::SceneStateMsg>& s) {
  const auto& m = s.msg;
  Binder b(ins_scene_);
  b.U(m.sequence_number)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .T(core::NameView(m.scene_name))
      .U(m.scene_state)
      .U(m.object_count)
      .U(m.user_count);
  Step(ins_scene_, "scene_state");
}

void Store::Insert(const Stamped<core::TrainingCommandMsg>& s) {
  const auto& m = s.msg;
  Binder b(ins_command_);
  b.U(m.sequence_number)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .U(static_cast<uint32_t>(m.kind))
      .T(core::NameView(m.target_user))
      .T(core::NameView(m.scenario))
      .T(core::NameView(m.strategy))
      .T(core::TextView(m.parameter))
      .D(m.value)
      .U(m.trial)
      .T(core::TextView(m.text));
  Step(ins_command_, "training_command");
}

void Store::Insert(const Stamped<core::CueMsg>& s) {
  const auto& m = s.msg;
  Binder b(ins_cue_);
  b.U(m.sequence_number)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .T(core::NameView(m.target_user))
      .U(static_cast<uint32_t>(m.kind))
      .U(m.code)
      .D(m.intensity)
      .T(core::TextView(m.text));
  Step(ins_cue_, "cue");
}

void Store::Insert(const Stamped<core::TrialEventMsg>& s, uint32_t flags) {
  const auto& m = s.msg;
  Binder b(ins_event_);
  b.U(m.sequence_number)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .T(core::NameView(m.user_name))
      .U(m.trial)
      .U(static_cast<uint32_t>(m.kind))
      .D(m.trial_time)
      .V(m.position)
      .D(m.force)
      .U(flags);
  Step(ins_event_, "trial_event");
}

void Store::Insert(const Stamped<core::TrialResultMsg>& s) {
  const auto& m = s.msg;
  Binder b(ins_result_);
  b.U(m.sequence_number)
      .I(m.send_time_ns)
      .I(s.arrival_ns)
      .T(core::NameView(m.user_name))
      .U(m.trial)
      .U(m.success ? 1 : 0)
      .D(m.skill_level);
  for (double f : m.features) b.D(f);
  b.D(m.distance).D(m.t_sim_start).D(m.t_drill_start).D(m.t_sim_stop);
  Step(ins_result_, "trial_result");
}

void Store::InsertGap(const std::string& user, uint64_t incarnation, uint32_t trial,
                      uint64_t after_seq, uint64_t missing, int64_t send_ns, int64_t arrival_ns) {
  Binder b(ins_gap_);
  b.T(user).U(incarnation).U(trial).U(after_seq).U(missing).I(send_ns).I(arrival_ns);
  Step(ins_gap_, "sequence_gap");
}

void Store::InsertTrial(const TrialRow& t) {
  const evaluation::Features& f = t.metrics.features;
  Binder b(ins_trial_);
  b.T(t.user_name)
      .U(t.role)
      .U(t.trial)
      .I(t.start_ns)
      .I(t.stop_ns)
      .T(t.closed_by)
      .U(t.flags)
      .I(f.samples)
      .I(f.non_finite)
      .U(t.missing_samples)
      .D(t.metrics.skill_level_percent)
      .D(Judged(t.flags) ? (t.metrics.skillful ? 1.0 : 0.0) : kNaN)  // NULL: not judged
      .U(t.metrics.overshoot ? 1 : 0)
      .U(t.metrics.finished ? 1 : 0)
      .D(t.distance)
      .D(t.distance_abs);
  for (const auto& [name, v] : evaluation::Table51(f)) b.D(v);
  b.D(f.F_wrong).D(f.v_wrong).D(f.T_wrong);
  for (double v : t.p) b.D(v);
  b.I(t.sim_stop_send_ns).I(t.result_send_ns);
  Step(ins_trial_, "trial");
}

void Store::DeleteTrial(const std::string& user, uint32_t trial, int64_t start_ns) {
  Exec(("DELETE FROM trial WHERE user_name=" + SqlQuote(user) +
        " AND trial=" + std::to_string(trial) + " AND start_ns=" + std::to_string(start_ns))
           .c_str());
}

std::vector<evaluation::Sample> Store::TrialSamples(const std::string& user, int64_t from_ns,
                                                    int64_t to_ns, const core::Vec3& axis) {
  if (!sel_samples_) {
    sel_samples_ = Prepare(
        "SELECT h.send_ns, fx, fy, fz, vx, vy, vz, progress, scene_state, EXISTS(SELECT 1 FROM "
        "sequence_gap g WHERE g.user_name=h.user_name AND g.send_ns=h.send_ns) FROM "
        "haptic_state h WHERE h.user_name=? AND h.send_ns BETWEEN ? AND ? ORDER BY h.send_ns");
  }
  Binder b(sel_samples_, false);
  b.T(user).I(from_ns).I(to_ns);
  std::vector<evaluation::Sample> out;
  while (sqlite3_step(sel_samples_) == SQLITE_ROW) {
    evaluation::Sample s;
    s.t_s = (sqlite3_column_int64(sel_samples_, 0) - from_ns) * 1e-9;
    s.thrust_N = Col(sel_samples_, 1) * axis[0] + Col(sel_samples_, 2) * axis[1] +
                 Col(sel_samples_, 3) * axis[2];
    s.feed_velocity_mps = Col(sel_samples_, 4) * axis[0] + Col(sel_samples_, 5) * axis[1] +
                          Col(sel_samples_, 6) * axis[2];
    s.depth_m = Col(sel_samples_, 7);
    s.scene_state = static_cast<uint32_t>(sqlite3_column_int64(sel_samples_, 8));
    s.lost_before = sqlite3_column_int64(sel_samples_, 9) != 0;
    out.push_back(s);
  }
  sqlite3_reset(sel_samples_);
  return out;
}

uint64_t Store::MissingSamples(const std::string& user, int64_t from_ns, int64_t to_ns) {
  const QueryResult r = Query(db_,
                              "SELECT COALESCE(SUM(missing), 0) FROM sequence_gap WHERE "
                              "user_name=" +
                                  SqlQuote(user) + " AND send_ns BETWEEN " +
                                  std::to_string(from_ns) + " AND " + std::to_string(to_ns));
  return std::stoull(r.rows.at(0).at(0));
}

std::vector<Store::LastSample> Store::LastSamples() {
  std::vector<LastSample> out;
  sqlite3_stmt* next =
      Prepare("SELECT user_name FROM haptic_state WHERE user_name > ? ORDER BY user_name LIMIT 1");
  sqlite3_stmt* last = Prepare(
      "SELECT user_id, role, incarnation, seq, send_ns FROM haptic_state WHERE user_name=? AND "
      "(flags & 2)=0 ORDER BY send_ns DESC, id DESC LIMIT 1");
  std::string user;  // '' sorts before every name
  for (;;) {
    Binder(next, false).T(user);
    if (sqlite3_step(next) != SQLITE_ROW) break;
    const unsigned char* t = sqlite3_column_text(next, 0);
    user = t ? reinterpret_cast<const char*>(t) : "";
    sqlite3_reset(next);
    Binder(last, false).T(user);
    if (sqlite3_step(last) == SQLITE_ROW) {
      LastSample l;
      l.user_name = user;
      l.user_id = static_cast<uint32_t>(sqlite3_column_int64(last, 0));
      l.role = static_cast<uint32_t>(sqlite3_column_int64(last, 1));
      l.incarnation = static_cast<uint64_t>(sqlite3_column_int64(last, 2));
      l.seq = static_cast<uint64_t>(sqlite3_column_int64(last, 3));
      l.send_ns = sqlite3_column_int64(last, 4);
      out.push_back(l);
    }
    sqlite3_reset(last);
  }
  sqlite3_reset(next);
  return out;
}

std::vector<Store::StoredEvent> Store::Events() {
  sqlite3_stmt* st = Prepare(
      "SELECT seq, send_ns, arrival_ns, user_name, trial, kind, trial_time, px, py, pz, force, "
      "flags FROM trial_event ORDER BY id");
  Binder(st, false);
  std::vector<StoredEvent> out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    StoredEvent e;
    core::TrialEventMsg& m = e.event.msg;
    m.sequence_number = static_cast<uint64_t>(sqlite3_column_int64(st, 0));
    m.send_time_ns = sqlite3_column_int64(st, 1);
    e.event.arrival_ns = sqlite3_column_int64(st, 2);
    const unsigned char* t = sqlite3_column_text(st, 3);
    m.user_name = core::MakeName(t ? reinterpret_cast<const char*>(t) : "");
    m.trial = static_cast<uint32_t>(sqlite3_column_int64(st, 4));
    m.kind = static_cast<core::TrialEventKind>(sqlite3_column_int64(st, 5));
    m.trial_time = Col(st, 6);
    m.position = {Col(st, 7), Col(st, 8), Col(st, 9)};
    m.force = Col(st, 10);
    e.flags = static_cast<uint32_t>(sqlite3_column_int64(st, 11));
    out.push_back(e);
  }
  sqlite3_reset(st);
  return out;
}

std::vector<evaluation::FeatureVector> Store::TrialVectors(uint32_t role, bool finished_only,
                                                           int first_n) {
  std::string sql =
      "SELECT p0,p1,p2,p3,p4,p5,p6 FROM (SELECT *, ROW_NUMBER() OVER (PARTITION BY user_name "
      "ORDER BY trial, id) AS n FROM trial WHERE role=" +
      std::to_string(role) + (finished_only ? " AND finished=1 AND overshoot=0" : "") + ")";
  if (first_n > 0) sql += " WHERE n<=" + std::to_string(first_n);
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    throw std::runtime_error(std::string("sqlite: ") + sqlite3_errmsg(db_));
  }
  std::vector<evaluation::FeatureVector> out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    evaluation::FeatureVector p;
    for (int i = 0; i < 7; ++i) p[i] = Col(st, i);
    out.push_back(p);
  }
  sqlite3_finalize(st);
  return out;
}

void Store::SetMeta(const std::string& key, const std::string& value) {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db_, "INSERT OR REPLACE INTO meta VALUES(?,?)", -1, &st, nullptr);
  Binder(st, false).T(key).T(value);
  sqlite3_step(st);
  sqlite3_finalize(st);
}

std::optional<std::string> Store::Meta(const std::string& key) {
  const QueryResult r = Query(db_, "SELECT value FROM meta WHERE key='" + key + "'");
  if (r.rows.empty()) return std::nullopt;
  return r.rows[0][0];
}

std::string SqlQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

QueryResult Query(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    throw std::runtime_error(sqlite3_errmsg(db));
  }
  QueryResult r;
  const int n = sqlite3_column_count(st);
  for (int c = 0; c < n; ++c) r.columns.push_back(sqlite3_column_name(st, c));
  r.types.assign(n, SQLITE_NULL);
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    std::vector<std::string> row(n);
    for (int c = 0; c < n; ++c) {
      const int t = sqlite3_column_type(st, c);
      if (t != SQLITE_NULL && r.types[c] == SQLITE_NULL) r.types[c] = t;
      if (t == SQLITE_FLOAT && r.types[c] == SQLITE_INTEGER) r.types[c] = SQLITE_FLOAT;
      const unsigned char* txt = sqlite3_column_text(st, c);
      row[c] = txt ? reinterpret_cast<const char*>(txt) : "";
    }
    r.rows.push_back(std::move(row));
  }
  const std::string err = rc == SQLITE_DONE ? "" : sqlite3_errmsg(db);
  sqlite3_finalize(st);
  if (!err.empty()) throw std::runtime_error(err);
  return r;
}

bool StartedInContact(const std::vector<evaluation::Sample>& samples,
                      const evaluation::TrialMarks& marks, double within_s) {
  if (marks.sim_start_s && *marks.sim_start_s < within_s) return true;
  for (const evaluation::Sample& s : samples) {
    if (s.t_s >= 0.0 && s.t_s < within_s && s.scene_state != 0) return true;
  }
  if (!marks.sim_start_s) {
    for (const evaluation::Sample& s : samples) {
      if (s.scene_state != 0) return s.t_s < within_s;
    }
  }
  return false;
}

}  // namespace hvt::eval_logger
