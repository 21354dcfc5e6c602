#pragma once
// `eval_logger recompute`: every stored trial evaluated again from the stored rows (its
// haptic_state samples in the stored window, its stored TrialEvents) with hvt::evaluation, and
// compared with what the logger stored and published (L, the Table 5.1 features, p, D_ts).
#include <optional>
#include <string>
#include <vector>

#include "hvt/core/messages.hpp"
#include "hvt/evaluation/features.hpp"

namespace hvt::eval_logger {

struct RecomputeOptions {
  std::string db_path;
  /// The run's settings (eval_logger run flags): the band, the time limit, --whole.
  evaluation::EvaluationConfig evaluation;
  /// --reference of the run; empty: the mean p of the finished, non-overshoot trainer trials
  /// stored before each trial (what the logger used). Weights: Table 5.2.
  std::optional<evaluation::FeatureVector> reference;
  core::Vec3 drill_axis{0.0, 0.0, 1.0};
  double start_in_contact_s = 0.05;
  /// Allowed difference: |stored − recomputed| ≤ tolerance · max(1, |stored|); NaN = NaN.
  double tolerance = 1e-9;
};

struct RecomputedTrial {
  std::string user;
  uint32_t trial = 0;
  uint32_t flags = 0;  ///< stored trial.flags
  double L_stored = 0, L = 0;
  double distance_stored = 0, distance = 0;
  std::vector<std::string> differences;  ///< "name stored→recomputed" of every mismatch
};

/// Every row of `trial` in stored order. Throws DatabaseError / core::InputError as Store.
std::vector<RecomputedTrial> Recompute(const RecomputeOptions& options);

}  // namespace hvt::eval_logger
