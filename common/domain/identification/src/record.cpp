#include "hvt/identification/record.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::identification {

using core::InputError;

namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

bool LooksLikeRecord(const CsvTable& table) {
  return table.Find("t_ns") >= 0 && table.Find("seq") >= 0;
}

void CheckTimeInSeconds(const std::vector<double>& t, const std::string& source,
                        const std::string& column) {
  for (const char* unit : {"_ns", "_us", "_ms"}) {
    if (EndsWith(column, unit)) {
      throw InputError(source + ": time column '" + column + "' is in " + std::string(unit + 1) +
                       ", not seconds (a haptic_node record: read it with --record FILE "
                       "[--axis x|y|z]; otherwise give a column in seconds)");
    }
  }
  if (t.size() < 2) return;
  std::vector<double> steps(t.size() - 1);
  for (std::size_t k = 1; k < t.size(); ++k) steps[k - 1] = t[k] - t[k - 1];
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  if (*mid > 100.0) {
    throw InputError(source + ": time column '" + column + "' has a median step of " + Num(*mid) +
                     " s: it looks like nanoseconds (or ms/µs), not seconds (a haptic_node "
                     "record: read it with --record FILE [--axis x|y|z]; otherwise convert the "
                     "column to seconds)");
  }
}

namespace {

// The rows of one trial (while it ran) of a record with trial columns.
CsvTable SelectTrial(const CsvTable& record, int wanted, int* chosen) {
  *chosen = 0;
  const int it = record.Find("trial"), ir = record.Find("trial_running");
  if (it < 0 || ir < 0) {
    if (wanted > 0) {
      throw InputError(record.source + ": --trial " + std::to_string(wanted) +
                       ": the record has no 'trial' and 'trial_running' columns");
    }
    return record;
  }
  const auto& trial = record.columns[static_cast<std::size_t>(it)];
  const auto& running = record.columns[static_cast<std::size_t>(ir)];
  int pick = wanted;
  if (pick == 0) {
    for (std::size_t r = 0; r < trial.size(); ++r) {
      if (running[r] == 1.0) {
        if (!(trial[r] >= 0.0 && trial[r] <= 2147483647.0) || trial[r] != std::floor(trial[r])) {
          throw InputError(record.source + ": row " + std::to_string(r + 1) + ", column 'trial': " +
                           Num(trial[r]) + " is not a trial number (a whole number 0..2147483647)");
        }
        pick = static_cast<int>(trial[r]);
        break;
      }
    }
    if (pick == 0) return record;  // never started by a session: the whole record
  }
  CsvTable out;
  out.source = record.source;
  out.header = record.header;
  out.columns.resize(record.columns.size());
  for (std::size_t r = 0; r < trial.size(); ++r) {
    if (running[r] != 1.0 || trial[r] != pick) continue;
    for (std::size_t c = 0; c < record.columns.size(); ++c) {
      out.columns[c].push_back(record.columns[c][r]);
    }
  }
  if (out.rows() < 2) {
    throw InputError(record.source + ": trial " + std::to_string(pick) +
                     " has no rows while it ran (columns 'trial', 'trial_running')");
  }
  *chosen = pick;
  return out;
}

}  // namespace

namespace {

// The rows up to the first end of the task (end point, overshoot or time limit in 'events').
void CutAtTaskEnd(CsvTable* record, RecordTrial* out) {
  const int ie = record->Find("events");
  if (ie < 0) return;
  constexpr uint32_t kTaskEnd = 4u | 8u | 16u;  // end point, overshoot, time limit
  const auto& ev = record->columns[static_cast<std::size_t>(ie)];
  for (std::size_t r = 0; r < ev.size(); ++r) {
    if (std::isnan(ev[r])) continue;  // no events in this row
    if (!(ev[r] >= 0.0 && ev[r] <= 4294967295.0) || ev[r] != std::floor(ev[r])) {
      throw InputError(record->source + ": row " + std::to_string(r + 1) +
                       " of the trial, column 'events': " + Num(ev[r]) +
                       " is not an event bit mask (a whole number 0..4294967295)");
    }
    if ((static_cast<uint32_t>(ev[r]) & kTaskEnd) != 0) {
      out->task_end_row = r + 1;
      out->rows_after_task_end = ev.size() - (r + 1);
      for (auto& c : record->columns) c.resize(r + 1);
      break;
    }
  }
}

// x, y or z: as given, or (auto) the record's task_axis column, else z.
std::string ChooseAxis(const CsvTable& record, const std::string& given) {
  if (given != "auto") {
    if (given != "x" && given != "y" && given != "z") {
      throw InputError("--axis: '" + given + "' is not an axis (accepted: x, y, z, auto)");
    }
    return given;
  }
  const int ia = record.Find("task_axis");
  if (ia < 0 || record.rows() == 0) return "z";
  const double v = record.columns[static_cast<std::size_t>(ia)][0];
  if (v != 0.0 && v != 1.0 && v != 2.0) {
    throw InputError(record.source + ": row 1, column 'task_axis': " + Num(v) +
                     " is not an axis (accepted: 0 = x, 1 = y, 2 = z)");
  }
  return v == 0.0 ? "x" : v == 1.0 ? "y" : "z";
}

// Time in seconds from the trial start, from t_ns, t_s or t (named in *column).
std::vector<double> TimeFromTrialStart(const CsvTable& record, std::string* column) {
  const std::string& src = record.source;
  double scale = 1.0;
  for (const char* name : {"t_ns", "t_s", "t"}) {
    if (record.Find(name) >= 0) {
      *column = name;
      scale = *column == "t_ns" ? 1e-9 : 1.0;
      break;
    }
  }
  if (column->empty()) {
    throw InputError(src + ": a haptic_node record needs a time column 't_ns' [ns] or 't_s' [s]");
  }
  const std::vector<double>& t_raw = record.Column(*column);
  if (*column != "t_ns") CheckTimeInSeconds(t_raw, src, *column);
  std::vector<double> t(t_raw.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    // Subtract first (t_ns ~ 1e13 is exact in a double; its difference keeps every ns).
    t[k] = (t_raw[k] - t_raw[0]) * scale;
    if (k > 0 && !(t[k] > t[k - 1])) {
      throw InputError(src + ": row " + std::to_string(k + 1) + ", column '" + *column +
                       "': time does not increase");
    }
  }
  return t;
}

// --time ticks: the tick number x the median period (rounded to 1 µs) instead of the clock.
void TimeFromTicks(const CsvTable& record, std::vector<double>* t) {
  const std::vector<double>& seq = record.Column("seq");
  std::vector<double> steps(t->size() - 1);
  for (std::size_t k = 1; k < t->size(); ++k) steps[k - 1] = (*t)[k] - (*t)[k - 1];
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  const double period = std::max(1e-6, std::round(*mid * 1e6) * 1e-6);
  for (std::size_t k = 0; k < t->size(); ++k) {
    (*t)[k] = (seq[k] - seq[0]) * period;
    if (k > 0 && !((*t)[k] > (*t)[k - 1])) {
      throw InputError(record.source + ": row " + std::to_string(k + 1) +
                       ", column 'seq': tick number does not increase");
    }
  }
}

// A rendered force exists only where the scene rendered a force (causality 0), not a velocity.
void CheckForceRendered(const CsvTable& record, const std::string& axis) {
  const int ic = record.Find("causality");
  if (ic < 0) return;
  const auto& c = record.columns[static_cast<std::size_t>(ic)];
  const auto it = std::find_if(c.begin(), c.end(), [](double e) { return e != 0.0; });
  if (it != c.end()) {
    throw InputError(record.source + ": row " + std::to_string(it - c.begin() + 1) +
                     ", column 'causality' = " + Num(*it) + ": the scene rendered a velocity (vd" +
                     axis +
                     "), not a force, there; "
                     "identify the measured force (--force measured)");
  }
}

}  // namespace

RecordTrial TrialFromRecord(const CsvTable& whole, const RecordOptions& options) {
  const std::string& src = whole.source;
  RecordTrial out;
  if (options.until != "task_end" && options.until != "stop") {
    throw InputError("--until: '" + options.until + "' (accepted: task_end, stop)");
  }
  CsvTable record = SelectTrial(whole, options.trial, &out.trial);
  if (options.until == "task_end") CutAtTaskEnd(&record, &out);
  const std::string axis = ChooseAxis(record, options.axis);
  if (options.force != "measured" && options.force != "rendered") {
    throw InputError("--force: '" + options.force + "' (accepted: measured, rendered)");
  }
  if (options.time != "clock" && options.time != "ticks") {
    throw InputError("--time: '" + options.time + "' (accepted: clock, ticks)");
  }
  out.axis = axis;
  out.position_column = axis;
  out.velocity_column = "v" + axis;
  out.force_column = (options.force == "rendered" ? "fd" : "f") + axis;

  std::vector<double> t = TimeFromTrialStart(record, &out.time_column);
  if (options.time == "ticks" && t.size() >= 2) {
    TimeFromTicks(record, &t);
    out.time_column = "seq";
  }
  const std::vector<double>& x = record.Column(out.position_column);
  if (!x.empty() && std::all_of(x.begin(), x.end(), [&](double e) { return e == x.front(); })) {
    throw InputError(src + ": column '" + out.position_column + "' is constant: the tool did not " +
                     "move along " + axis + " (choose the task axis with --axis x|y|z)");
  }
  const std::vector<double>& v = record.Column(out.velocity_column);
  const std::vector<double>& f = record.Column(out.force_column);
  if (options.force == "rendered") CheckForceRendered(record, axis);
  out.table.source = src;
  out.table.header = {"t", "x", "xd", "f"};
  out.table.columns = {t, x, v, f};
  return out;
}

}  // namespace hvt::identification
