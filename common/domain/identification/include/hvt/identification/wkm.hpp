#pragma once
/// Weighted K-means clustering in parameter space (WKM, thesis §3.2.2 after Ferrari-Trecate)
/// followed by least squares per cluster (3.21).
///
/// Step 1, local models: for every sample j a local dataset C_j of c samples (j and its c−1
/// nearest neighbours in regressor space, Euclidean on the non-constant regressors scaled to
/// unit variance; or, as an option, the c samples of a time window centred on j). Its sufficient
/// statistics XᵀX, Xᵀy, yᵀy, Σx give θ̂_j (3.21), x̄_j (3.6), σ̂_j² = eᵀe/(c − n_m + 1) (3.12)
/// with n_m = number of regressors, V_j = σ̂_j²(XᵀX)⁻¹ (3.9), Q_j = scatter of the non-constant
/// regressors (3.10), R_j = blkdiag(V_j, Q_j) (3.11), ξ_j = [θ̂_j; x̄_j] (3.7). Neighbour lists are
/// never stored: memory is O(n·p²).
/// Step 2: K-means on ξ with the cost Σ‖ξ_j − μ_i‖²_{R_j⁻¹} (3.8) and weighted centres (3.14),
/// w_j = the peak 1/√((2π)^d det R_j) of the Gaussian N(ξ_j, R_j). Many seeded restarts (k-means++
/// seeding under the same cost); the least cost wins and the number of restarts that reached it
/// is reported.
/// Step 3: each sample takes its feature's cluster; LS per cluster gives θ_i.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hvt/identification/model.hpp"
#include "hvt/identification/regression.hpp"

namespace hvt::identification {

enum class Neighborhood {
  kRegressorSpace,  ///< c nearest neighbours in (standardised) regressor space (Ferrari-Trecate)
  kTimeWindow,      ///< c consecutive samples centred on j (prefix sums)
};

struct WkmConfig {
  int neighbors =
      10;  ///< c (thesis: 10 ARX, 250 push-button, 1000 BD-MTS); Identify(): ≤ 0 = from the data
  Neighborhood neighborhood = Neighborhood::kRegressorSpace;
  int restarts = 50;         ///< random restarts of the clustering
  int max_iterations = 100;  ///< per restart
  uint64_t seed = 1;
  int intensity_window = 0;      ///< h of (3.24) for the segments; 0: auto (n/140); 1: none
  double cost_tolerance = 1e-6;  ///< relative: a restart "reached the minimum" within it
  double rcond = 1e-10;          ///< singularity threshold of a local dataset (scaled pivots)
  /// A near-singular local dataset (a hand held still: its position collinear with the
  /// constant within the neighbourhood) is fitted with a ridge term of this size on its
  /// Jacobi-scaled normal equations, as long as at most `max_ridged_fraction` of the samples
  /// need one; more, and the data are singular (SingularDataError, as without it).
  double ridge = 1e-6;
  double max_ridged_fraction = 0.05;
  /// After the intensity filter, refine segment boundaries and refit (RefineBoundaries); false
  /// gives the thesis' plain Step 3 (θ_i by LS on the clusters of the features).
  bool refine_boundaries = true;
  int refine_rounds = 20;
  /// Refinement dissolves segments shorter than this [samples]; 0: auto = MinSegment() (2.5 ms
  /// of samples, at least 2).
  int min_segment = 0;
};

/// Step 1 output: features and precomputed Mahalanobis terms for every sample.
struct LocalModels {
  int n = 0, p = 0, q = 0, d = 0;  ///< samples, regressors, non-constant regressors, d = p + q
  /// ξ_j, globally centred, in internally scaled units (rows).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> xi;
  /// Per row [R_j⁻¹ξ_j ; packed upper R_j⁻¹ (V block, then Q block)] so that
  /// ‖ξ_j − μ‖²_{R_j⁻¹} = a_j + z_j·g(μ).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> z;
  Eigen::VectorXd a;       ///< ξ_jᵀR_j⁻¹ξ_j
  Eigen::VectorXd weight;  ///< w_j of (3.14), scaled so that max w = 1
  Eigen::VectorXd sigma2;  ///< σ̂_j² (scaled units)
  /// θ̂_j in the units of the regression (unscaled), rows.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> theta;
  int ridged = 0;  ///< local datasets fitted with WkmConfig::ridge (near-singular)
};

/// Step 1. Throws core::InputError if c is outside p+1..n (naming --neighbors), or
/// SingularDataError naming the first sample (1-based row) whose local dataset is singular and
/// the regressor that does not vary or is collinear: a local dataset that stays singular with
/// the ridge term, or more than max_ridged_fraction of them needing it.
[[nodiscard]] LocalModels BuildLocalModels(const Regression& reg, const WkmConfig& config);

/// Step 2 result.
struct WkmClustering {
  std::vector<int> labels;      ///< cluster of each sample's feature
  double cost = 0.0;            ///< (3.8) of the best restart
  int restarts_at_minimum = 0;  ///< restarts within cost_tolerance of the best
  int best_restart = 0;
  int iterations = 0;  ///< of the best restart
  std::vector<double> restart_costs;
};

/// Step 2. Deterministic for a fixed seed (also with OpenMP). Throws core::InputError if s is
/// outside 1..n or restarts < 1.
[[nodiscard]] WkmClustering ClusterLocalModels(const LocalModels& local, int s,
                                               const WkmConfig& config,
                                               const ProgressFn& progress = {});

/// Steps 1–3 and the model (segments from the intensity-filtered labels, refined if configured).
/// Throws as above and as FitStates.
[[nodiscard]] Model IdentifyWkm(const Regression& reg, const RegressionConfig& rc, int s,
                                const WkmConfig& config, const ProgressFn& progress = {});

}  // namespace hvt::identification
