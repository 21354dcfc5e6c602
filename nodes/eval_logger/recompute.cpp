#include "recompute.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "hvt/evaluation/distance.hpp"
#include "store.hpp"

namespace hvt::eval_logger {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Kind = core::TrialEventKind;

double Col(sqlite3_stmt* st, int c) {
  return sqlite3_column_type(st, c) == SQLITE_NULL ? kNaN : sqlite3_column_double(st, c);
}

sqlite3_stmt* Prepare(sqlite3* db, const char* sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK) {
    throw core::InputError(std::string("recompute: sqlite: ") + sqlite3_errmsg(db));
  }
  return st;
}

struct Stmt {
  sqlite3_stmt* st;
  ~Stmt() { sqlite3_finalize(st); }
};

std::string Text(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

std::vector<RecomputedTrial> Recompute(const RecomputeOptions& o) {
  evaluation::Validate(o.evaluation);
  Store store(o.db_path, Store::Mode::kRead);
  sqlite3* db = store.db();
  // The 12 Table 5.1 features, the wrong-force ones and p as stored, in Table51 order.
  static const char* kColumns[] = {
      "F_w",  "F_cor",      "F_dr",         "v_w",       "v_cor",   "v_dr",    "T_w",     "T_cor",
      "T_dr", "T_simstart", "T_drillstart", "T_simstop", "F_wrong", "v_wrong", "T_wrong", "p0",
      "p1",   "p2",         "p3",           "p4",        "p5",      "p6"};
  Stmt trials{Prepare(db,
                      "SELECT id, user_name, role, trial, start_ns, stop_ns, closed_by, flags, "
                      "skill_level, distance, overshoot, finished, F_w, F_cor, F_dr, v_w, v_cor, "
                      "v_dr, T_w, T_cor, T_dr, T_simstart, T_drillstart, T_simstop, F_wrong, "
                      "v_wrong, T_wrong, p0, p1, p2, p3, p4, p5, p6 FROM trial ORDER BY id")};
  // The events of one trial: same user and number, trial start (send − trial time) within 1 s
  // of the stored start (the logger's rule, README "Trials"), in stored order.
  Stmt events{Prepare(db,
                      "SELECT kind, trial_time FROM trial_event WHERE user_name=? AND trial=? AND "
                      "abs(send_ns - CAST(round(trial_time * 1e9) AS INTEGER) - ?) < 1000000000 "
                      "ORDER BY id")};
  std::vector<RecomputedTrial> out;
  std::vector<std::pair<int64_t, evaluation::FeatureVector>> trainer;  // (id, p) finished
  while (sqlite3_step(trials.st) == SQLITE_ROW) {
    sqlite3_stmt* t = trials.st;
    RecomputedTrial r;
    const int64_t id = sqlite3_column_int64(t, 0);
    r.user = reinterpret_cast<const char*>(sqlite3_column_text(t, 1));
    const uint32_t role = static_cast<uint32_t>(sqlite3_column_int64(t, 2));
    r.trial = static_cast<uint32_t>(sqlite3_column_int64(t, 3));
    const int64_t start_ns = sqlite3_column_int64(t, 4);
    const int64_t stop_ns = sqlite3_column_int64(t, 5);
    const std::string closed_by = reinterpret_cast<const char*>(sqlite3_column_text(t, 6));
    r.flags = static_cast<uint32_t>(sqlite3_column_int64(t, 7));
    r.L_stored = Col(t, 8);
    r.distance_stored = Col(t, 9);

    evaluation::TrialMarks marks;
    sqlite3_reset(events.st);
    sqlite3_bind_text(events.st, 1, r.user.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(events.st, 2, r.trial);
    sqlite3_bind_int64(events.st, 3, start_ns);
    bool closed = false;
    while (sqlite3_step(events.st) == SQLITE_ROW) {
      const auto kind = static_cast<Kind>(sqlite3_column_int64(events.st, 0));
      const double tt = Col(events.st, 1);
      if (kind == Kind::kOvershoot) marks.overshoot = marks.overshoot || !closed;
      if (closed) continue;  // later events are late: stored, not applied
      if (kind == Kind::kSimStart && !marks.sim_start_s) marks.sim_start_s = tt;
      if (kind == Kind::kDrillStart && !marks.drill_start_s) marks.drill_start_s = tt;
      if (kind == Kind::kSimStop) {
        marks.sim_stop_s = tt;
        closed = true;
      }
      if (kind == Kind::kTimeLimit || kind == Kind::kTrialStop) closed = true;
    }
    // A result corrected by an OVERSHOOT after SIM_STOP (README "Trials").
    if (closed_by.size() > 10 && closed_by.compare(closed_by.size() - 10, 10, "+overshoot") == 0) {
      marks.overshoot = true;
    }
    // Without T_simstop the window's end is the close (stop_ns = start + close + 1 ns).
    if (!marks.sim_stop_s) marks.closed_s = (stop_ns - 1 - start_ns) * 1e-9;

    const std::vector<evaluation::Sample> samples =
        store.TrialSamples(r.user, start_ns, stop_ns, o.drill_axis);
    const bool in_contact = StartedInContact(samples, marks, o.start_in_contact_s);
    const evaluation::TrialMetrics m = evaluation::EvaluateTrial(samples, marks, o.evaluation);
    const evaluation::FeatureVector p =
        evaluation::ToVector(m.features, o.evaluation.whole_meaning);
    r.L = m.skill_level_percent;

    std::optional<evaluation::FeatureVector> p_t = o.reference;
    if (!p_t && !trainer.empty()) {
      evaluation::FeatureVector mean{};
      for (const auto& [tid, tp] : trainer)
        for (int i = 0; i < 7; ++i) mean[i] += tp[i] / trainer.size();
      p_t = mean;
    }
    r.distance = p_t ? evaluation::WeightedDistance(*p_t, p, evaluation::kTable52Weights) : kNaN;

    std::vector<double> now;
    for (const auto& [name, v] : evaluation::Table51(m.features)) now.push_back(v);
    now.push_back(m.features.F_wrong);
    now.push_back(m.features.v_wrong);
    now.push_back(m.features.T_wrong);
    for (double v : p) now.push_back(v);
    auto compare = [&](const std::string& name, double stored, double value) {
      const bool same = (std::isnan(stored) && std::isnan(value)) ||
                        std::abs(stored - value) <= o.tolerance * std::max(1.0, std::abs(stored));
      if (!same) r.differences.push_back(name + " " + Text(stored) + "→" + Text(value));
    };
    compare("L", r.L_stored, r.L);
    compare("D_ts", r.distance_stored, r.distance);
    for (std::size_t i = 0; i < now.size(); ++i) compare(kColumns[i], Col(t, 12 + i), now[i]);
    if (static_cast<bool>(sqlite3_column_int64(t, 10)) != m.overshoot) {
      r.differences.push_back("overshoot");
    }
    if (static_cast<bool>(sqlite3_column_int64(t, 11)) != m.finished) {
      r.differences.push_back("finished");
    }
    if (static_cast<bool>(r.flags & kTrialStartedInContact) != in_contact) {
      r.differences.push_back(std::string("flag 512 (started in contact) ") +
                              ((r.flags & kTrialStartedInContact) ? "1→0" : "0→1"));
    }
    const bool is_trainer = role != static_cast<uint32_t>(core::WireRole::kStudent);
    if (static_cast<bool>(r.flags & kTrialTrainer) != is_trainer) {
      r.differences.push_back("flag 2048 (trainer) against role " + std::to_string(role));
    }
    // What the logger's default reference is made of (Store::TrialVectors: role trainer).
    if (role == static_cast<uint32_t>(core::WireRole::kTrainer) &&
        sqlite3_column_int64(t, 11) == 1 && sqlite3_column_int64(t, 10) == 0) {
      evaluation::FeatureVector tp;
      for (int i = 0; i < 7; ++i) tp[i] = Col(t, 27 + i);
      trainer.push_back({id, tp});
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace hvt::eval_logger
