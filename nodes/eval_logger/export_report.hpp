#pragma once
// Offline subcommands of eval_logger: export (CSV or MATLAB .mat) and report (one HTML page
// with the session's table and its SVG pictures). Both open the database read-only with the checks
// of Store.
#include <cstdint>
#include <optional>
#include <string>

#include "hvt/core/messages.hpp"

namespace hvt::eval_logger {

struct ExportOptions {
  std::string db_path;
  std::optional<uint32_t> trial;  ///< only this trial's window (every user, or `user`)
  std::string user;               ///< "" = every user
  std::string format = "csv";     ///< csv | mat
  std::string out;                ///< csv: folder (created); mat: file
};

/// Writes haptic_state, contact, trial_event and trial (csv: one file each in `out`; mat: one
/// struct per table, one field per column: numbers as double vectors, text as cell arrays).
/// Returns the number of haptic_state rows written. Throws core::InputError for an unknown
/// format, a trial that is not in the database, or an unwritable output; DatabaseError as Store.
std::size_t Export(const ExportOptions& options);

struct ReportOptions {
  std::string db_path;
  std::string out;  ///< folder (created)
  double f_min_N = 37.0, f_max_N = 44.0, skillful_percent = 90.0;
  /// > 0: identify every trial as SS-Imp with this many states (thesis §3.3.4, regression
  /// [ẍ ẋ x 1] on depth and thrust over [T_simstart, T_simstop]) and write model_distance.csv:
  /// the model-parameter distance per state (5.12) and the symmetrised HMM distance (5.1–5.2)
  /// of each trial to the reference trial (the last finished trial of a trainer). 0 = off.
  int model_states = 0;
  core::Vec3 drill_axis{0.0, 0.0, 1.0};
};

/// Writes into `out`: report.html (one page: the row counts, the trial table and every picture
/// below, linked beside it), report.md (the trial table and the recording's figures), trials.csv,
/// skill_level.svg (L per trial and user, Fig. 5.4 bar chart), distance.svg (D_ts per trial),
/// force_last_trials.svg and depth_last_trials.svg (thrust and drill depth of a student's
/// previous and last trial, Fig. 5.4). Returns the number of trials. Throws as Export.
std::size_t Report(const ReportOptions& options);

}  // namespace hvt::eval_logger
