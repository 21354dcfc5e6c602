#pragma once
/// Trials straight from a haptic_node trial record (`haptic_node --record FILE.csv`, columns
/// documented in common/loop/haptics/README.md): one task axis is picked and its position, velocity
/// and force become the identification columns t, x, xd, f, with the time in seconds from the
/// trial start. The user never converts columns by hand.

#include <string>

#include "hvt/identification/csv.hpp"

namespace hvt::identification {

/// Which columns of a record make the trial.
struct RecordOptions {
  /// "x", "y", "z", or "auto": the record's `task_axis` column (0, 1, 2) if it has one,
  /// else z (the drilling, push-button and wall axis of the default scenes).
  std::string axis = "auto";
  /// "measured": the force sensor f<axis> (the person's force on the device; admittance scenes
  /// such as drilling render a velocity, so this is their force). "rendered": the scene's
  /// force fd<axis> (impedance scenes: wall, buttons, box, saw); refused for admittance rows.
  std::string force = "measured";
  /// "clock": the record's time column (t_ns: the loop's monotonic clock at each tick).
  /// "ticks": (seq − seq₀) × the median clock period rounded to 1 µs — the time a simulated
  /// display integrates its physics with (it advances one period per tick, whatever the
  /// clock's jitter; without --rt a tick can be late by milliseconds).
  std::string time = "clock";
  /// Which trial of a record with trial columns (haptic_node records have `trial` and
  /// `trial_running`): only the rows while that trial ran. 0 = the first trial that ran; a
  /// record in which no trial ran (the node was never started by a session) is read whole.
  int trial = 0;
  /// "task_end": the rows up to the first that raised the end of the task (`events` bit 4 end
  /// point T_simstop, 8 overshoot, 16 time limit); what follows is the person holding or
  /// withdrawing until the trial is stopped, not the skill — and a still hand makes identical
  /// rows that no local model can be fitted to. "stop": every row until the trial stopped.
  std::string until = "task_end";
};

/// The trial read from a record, and what was chosen.
struct RecordTrial {
  CsvTable table;           ///< columns t [s from the first row], x [m], xd [m/s], f [N]
  std::string axis;         ///< "x", "y" or "z"
  std::string time_column;  ///< the record's time column that was converted
  std::string position_column, velocity_column, force_column;  ///< record columns used
  int trial = 0;  ///< the trial read (0: the whole record, no trial ran)
  /// With until "task_end": the 1-based row (of the trial) that ended the task, 0 if none did,
  /// and how many rows after it were left out.
  std::size_t task_end_row = 0, rows_after_task_end = 0;
};

/// True if the table has the record's time and sequence columns (t_ns, seq).
[[nodiscard]] bool LooksLikeRecord(const CsvTable& table);

/// Converts a record. Time: `t_ns` [ns] (the recorder's monotonic clock) or `t_s` / `t` [s];
/// either is shifted to start at 0 (or the tick time, see RecordOptions::time). Throws
/// core::InputError naming table.source and the column (or row) for: an unknown axis, force or time
/// option, a missing column, a record without a time column, an invalid `task_axis` value, a
/// non-increasing time (1-based row), and with force "rendered" a row whose causality is admittance
/// (1).
[[nodiscard]] RecordTrial TrialFromRecord(const CsvTable& record, const RecordOptions& options);

/// Throws core::InputError naming `source`, `column` and the fix if a time column meant to be
/// in seconds looks like nanoseconds (or another unit): its name ends in _ns, _us or _ms, or
/// its median step exceeds 100 s. Tables with fewer than 2 rows pass.
void CheckTimeInSeconds(const std::vector<double>& t, const std::string& source,
                        const std::string& column);

}  // namespace hvt::identification
