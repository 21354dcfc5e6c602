#include "hvt/identification/analysis.hpp"

#include <algorithm>

#include "hvt/core/error.hpp"

namespace hvt::identification {

int AutoIntensityWindow(int n) { return std::max(1, n / 140); }

Eigen::MatrixXd Intensities(const std::vector<int>& labels, int s, int h) {
  HVT_DEMAND(h >= 1 && s >= 1, "intensity window and cluster count must be positive");
  const int n = static_cast<int>(labels.size());
  const int windows = (n + h - 1) / h;
  Eigen::MatrixXd intensity = Eigen::MatrixXd::Zero(windows, s);
  for (int w = 0; w < windows; ++w) {
    const int lo = w * h;
    const int hi = std::min(n, lo + h);
    for (int k = lo; k < hi; ++k) intensity(w, labels[static_cast<std::size_t>(k)]) += 1.0;
    intensity.row(w) /= static_cast<double>(hi - lo);  // (3.25): each row sums to 1
  }
  return intensity;
}

std::vector<int> IntensityFilter(const std::vector<int>& labels, int s, int h) {
  if (h <= 1 || labels.empty()) return labels;
  const Eigen::MatrixXd intensity = Intensities(labels, s, h);
  std::vector<int> out(labels.size());
  int previous = -1;
  for (Eigen::Index w = 0; w < intensity.rows(); ++w) {
    const double best = intensity.row(w).maxCoeff();
    int winner = -1;
    if (previous >= 0 && intensity(w, previous) == best) {
      winner = previous;
    } else {
      for (int i = 0; i < s && winner < 0; ++i) {
        if (intensity(w, i) == best) winner = i;
      }
    }
    const std::size_t lo = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const std::size_t hi = std::min(labels.size(), lo + static_cast<std::size_t>(h));
    std::fill(out.begin() + static_cast<std::ptrdiff_t>(lo),
              out.begin() + static_cast<std::ptrdiff_t>(hi), winner);
    previous = winner;
  }
  return out;
}

bool AllClustersFormRuns(const std::vector<int>& filtered, int s, int h, int min_windows) {
  h = std::max(h, 1);
  std::vector<int> best_run(static_cast<std::size_t>(s), 0);
  int run = 0;
  int current = -1;
  for (std::size_t k = 0; k < filtered.size(); k += static_cast<std::size_t>(h)) {
    const int l = filtered[k];
    run = (l == current) ? run + 1 : 1;
    current = l;
    best_run[static_cast<std::size_t>(l)] = std::max(best_run[static_cast<std::size_t>(l)], run);
  }
  return std::all_of(best_run.begin(), best_run.end(), [&](int r) { return r >= min_windows; });
}

int SelectNumberOfStates(const std::vector<StateCandidate>& c, const StateSelectionConfig& config) {
  HVT_DEMAND(!c.empty(), "no state candidates");
  int s_err = -1;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!(c[i].mean_abs_error < config.epsilon_err)) continue;
    const bool last = i + 1 == c.size();
    if (last || c[i].mean_abs_error - c[i + 1].mean_abs_error <
                    config.min_relative_decrease * c[i].mean_abs_error) {
      s_err = static_cast<int>(i);
      break;
    }
  }
  if (s_err < 0) {
    s_err = static_cast<int>(std::min_element(c.begin(), c.end(),
                                              [](const auto& a, const auto& b) {
                                                return a.mean_abs_error < b.mean_abs_error;
                                              }) -
                             c.begin());
    return c[static_cast<std::size_t>(s_err)].s;
  }
  for (int i = s_err; i >= 0; --i) {
    const auto& e = c[static_cast<std::size_t>(i)];
    if (e.mean_abs_error < config.epsilon_err && e.forms_runs) return e.s;
  }
  return c[static_cast<std::size_t>(s_err)].s;
}

}  // namespace hvt::identification
