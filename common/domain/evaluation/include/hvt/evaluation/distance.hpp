#pragma once
/// Distances between trainer and student (thesis §5.1): normalised per-feature
/// distances D̄_i (5.8), weights (5.9) from first trials or Table 5.2, the weighted distance
/// D_ts (5.10) and its absolute form (5.11), the model-parameter distance per state (5.12), and
/// the symmetrised HMM distance (5.1–5.2) through hvt::identification's SS-Imp code.

#include <vector>

#include "hvt/evaluation/features.hpp"
#include "hvt/identification/model.hpp"
#include "hvt/identification/regression.hpp"
#include "hvt/identification/ssimp.hpp"

namespace hvt::evaluation {

/// Table 5.2 weights for p of (5.13).
inline constexpr FeatureVector kTable52Weights = {0.0801, 0.0774, 0.1669, 0.1670,
                                                  0.1140, 0.2845, 0.1099};

/// |p_t| below this counts as zero: the feature cannot be normalised (5.8) and is left out.
inline constexpr double kMinReference = 1e-12;

/// (5.8) D̄_i = |p_t,i − p_s,i| / |p_t,i|. Entries whose reference is ~0 or where either value
/// is non-finite are NaN.
FeatureVector NormalisedDistances(const FeatureVector& p_t, const FeatureVector& p_s);

/// (5.9) w_i = D̄_i / Σ D̄ with D̄_i averaged over `first_trials` (the students' first trials,
/// thesis Ch. 5: from first trials, averaged over students); NaN entries are skipped in the mean
/// and a feature with no finite D̄ gets weight 0. Throws core::InputError if `first_trials` is
/// empty or every D̄ is zero/NaN (no weight can be formed).
FeatureVector WeightsFromFirstTrials(const FeatureVector& p_t,
                                     const std::vector<FeatureVector>& first_trials);

/// (5.10) D_ts = sqrt(Σ w_i ((p_t,i − p_s,i)/p_t,i)²). Features whose D̄ is NaN (zero reference,
/// non-finite value) are left out and the remaining weights renormalised to sum 1; NaN if none
/// remains.
double WeightedDistance(const FeatureVector& p_t, const FeatureVector& p_s, const FeatureVector& w);
/// (5.11) D_ts = Σ w_i |(p_t,i − p_s,i)/p_t,i|, same exclusion rule as WeightedDistance.
double WeightedAbsDistance(const FeatureVector& p_t, const FeatureVector& p_s,
                           const FeatureVector& w);

/// (5.12) per state j: sqrt((m_t − m_s)² + (d_t − d_s)² + (k_t − k_s)²) over the regressors
/// "xdd" (m), "xd" (d) and "x" (k) the models have (f0 is not part of it). Throws
/// core::InputError if the models differ in number of states or regressors (the thesis needs
/// the same states and order).
std::vector<double> ModelParameterDistance(const identification::Model& trainer,
                                           const identification::Model& student);

/// HMM parameters of an identified model: θ and σ² per state, and A, π from the model (SS-Imp)
/// or, for models without them (WKM, K-means), a left-to-right chain whose a_ii = 1 − 1/(mean
/// dwell of state i in samples). Throws core::InputError for a model without states.
identification::HmmParams ToHmm(const identification::Model& model);

/// (5.1) D(λ_a, λ_b) = [log P(O_b|λ_a) − log P(O_b|λ_b)] / N_b, with O_b the observations
/// (regression) of model b; ≤ 0 in expectation, 0 for identical models. Throws
/// core::InputError if the regression's columns differ from the models' regressors.
double HmmDistance(const identification::Model& a, const identification::Model& b,
                   const identification::Regression& observations_b);

/// (5.2) D̄ = (D(λ_t, λ_s) + D(λ_s, λ_t)) / 2.
double SymmetricHmmDistance(const identification::Model& trainer,
                            const identification::Regression& observations_t,
                            const identification::Model& student,
                            const identification::Regression& observations_s);

/// The regression problem of one trial for identification (y = thrust, x = depth, t), from
/// the samples inside [from_s, to_s] with finite values. Throws as
/// identification::BuildRegression (e.g. too few samples, time not increasing).
identification::Regression TrialRegression(const std::vector<Sample>& samples, double from_s,
                                           double to_s,
                                           const identification::RegressionConfig& config);

}  // namespace hvt::evaluation
