#pragma once
/// Plain K-means (thesis §3.2.1, eq. 3.1–3.2) as the baseline: k-means++ seeding, Lloyd
/// iterations, restarts keeping the least cost. Identification clusters the data rows
/// [non-constant regressors, y] (Euclidean, unscaled, as in the thesis), then LS per cluster.

#include <Eigen/Core>
#include <vector>

#include "hvt/identification/model.hpp"
#include "hvt/identification/regression.hpp"

namespace hvt::identification {

struct KMeansConfig {
  int restarts = 20;         ///< independent k-means++ starts
  int max_iterations = 300;  ///< Lloyd iterations per start
  uint64_t seed = 1;
  bool standardize = false;        ///< scale each feature to unit variance (not in the thesis)
  int intensity_window = 1;        ///< h for the segments (1: none, 0: auto n/140)
  bool refine_boundaries = false;  ///< RefineBoundaries after clustering (off: the baseline)
  int refine_rounds = 20;
  /// Refinement dissolves segments shorter than this [samples]; 0: auto = MinSegment() (2.5 ms
  /// of samples, at least 2).
  int min_segment = 0;
};

/// Result of clustering rows of `features` (n × d).
struct KMeansResult {
  std::vector<int> labels;
  Eigen::MatrixXd centres;  ///< s × d
  double cost = 0.0;        ///< (3.1) J_C of the best start
  int restarts_at_minimum = 0;
  int iterations = 0;  ///< of the best start
};

/// Clusters the rows into s clusters. Deterministic for a fixed seed. Throws core::InputError if
/// s < 1 or s > n.
[[nodiscard]] KMeansResult KMeans(const Eigen::MatrixXd& features, int s,
                                  const KMeansConfig& config);

/// K-means + LS identification with s states. Throws core::InputError as KMeans and FitStates.
[[nodiscard]] Model IdentifyKMeans(const Regression& reg, const RegressionConfig& rc, int s,
                                   const KMeansConfig& config, const ProgressFn& progress = {});

}  // namespace hvt::identification
