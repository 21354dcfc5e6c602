#pragma once
/// Error analysis (3.22–3.23) to choose the number of states and intensity analysis (3.24–3.25)
/// to filter switchings (thesis §3.3.3).

#include <Eigen/Core>
#include <vector>

namespace hvt::identification {

/// Window length h for `n` samples when the configuration says 0 ("auto"): n/140 (the thesis'
/// 140 windows for n = 14 000, h = 100), at least 1.
[[nodiscard]] int AutoIntensityWindow(int n);

/// (3.24) I_dw,i = h_dw,i / h for windows of h consecutive samples (the last window may be
/// shorter and is normalised by its length). Rows: windows, columns: clusters.
[[nodiscard]] Eigen::MatrixXd Intensities(const std::vector<int>& labels, int s, int h);

/// Every sample of a window gets the window's most intense cluster (ties: the previous window's
/// winner if it is among them, else the lowest index). h ≤ 1 returns the labels unchanged.
[[nodiscard]] std::vector<int> IntensityFilter(const std::vector<int>& labels, int s, int h);

/// True if every cluster 0..s−1 wins at least `min_windows` consecutive windows in the filtered
/// sequence (the thesis' "all represented by an interval of dw").
[[nodiscard]] bool AllClustersFormRuns(const std::vector<int>& filtered, int s, int h,
                                       int min_windows);

/// Rule for choosing s from candidates 1..s_max (project defaults in brackets).
struct StateSelectionConfig {
  int max_states = 6;                  ///< s_max [6]
  double epsilon_err = 3.5;            ///< ε_ERR [3.5 N, BD-MTS] (3.23)
  double min_relative_decrease = 0.1;  ///< ē "no longer falls" if it drops by less [10 %]
  int min_run_windows = 2;             ///< intensity run length [2 windows]
};

/// One evaluated candidate.
struct StateCandidate {
  int s = 0;
  double mean_abs_error = 0.0;  ///< ē_s (3.22)
  bool forms_runs = false;      ///< AllClustersFormRuns on its intensity-filtered labels
};

/// Chooses s (3.22–3.25): s_err = the first s with ē_s < ε_ERR whose successor no longer lowers ē
/// by min_relative_decrease (or, if none meets ε_ERR, the s of least ē); then the largest
/// s ≤ s_err with ē_s < ε_ERR whose clusters all form runs; s_err if none does.
[[nodiscard]] int SelectNumberOfStates(const std::vector<StateCandidate>& candidates,
                                       const StateSelectionConfig& config);

}  // namespace hvt::identification
