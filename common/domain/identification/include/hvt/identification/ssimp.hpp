#pragma once
/// Stochastically switching impedances (SS-Imp, thesis §3.3.4): an HMM
/// λ = (A, θ, σ², π) whose states are impedance models with Gaussian equation-error emissions
/// (3.28). Scaled forward–backward (3.37–3.42, with a per-sample log offset so that no emission
/// underflows), log P(O|λ) = −Σ log c(k) (3.44), Baum–Welch re-estimation of π, A (3.31–3.32),
/// θ_i by weighted LS (3.33) and σ_i² (3.34), log-Viterbi (3.46–3.52), and the minimum-model-
/// error switching (3.53–3.55) with intensity filtering. Each iteration is O(n·s² + n·s·p²) and
/// allocation free (workspace preallocated).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hvt/identification/model.hpp"
#include "hvt/identification/regression.hpp"

namespace hvt::identification {

enum class Topology {
  kLeftRight,  ///< a_ij = 0 unless j ∈ {i, i+1}; π = e_0 (Fig. 3.3, default for tasks)
  kErgodic,    ///< every transition allowed
};
enum class Switching {
  kViterbi,       ///< best path by log-Viterbi on the final model
  kMinimumError,  ///< S_k = argmin_i |y − ŷ_i| (3.54), then intensity filter (3.24)
};

struct SsImpConfig {
  Topology topology = Topology::kLeftRight;
  Switching switching = Switching::kViterbi;
  int max_iterations = 100;
  double tolerance = 1e-9;           ///< stop when |ΔlogL| ≤ tolerance·|logL| (0: never)
  bool stop_on_model_error = false;  ///< stop once err_k ≤ epsilon for all k (3.55)
  double epsilon = 3.0;              ///< ε [N] (3 push-button, 4 BD-MTS)
  int intensity_window = 0;          ///< h for kMinimumError; 0: auto (n/140)
  int restarts = 10;                 ///< random initialisations; the highest logL wins
  uint64_t seed = 1;
  double sigma2_floor_relative = 1e-4;  ///< σ_i² ≥ this · var(y) (avoids collapsing states)
};

/// HMM parameters. theta: s × p (rows = states).
struct HmmParams {
  Eigen::MatrixXd transition;
  Eigen::VectorXd initial;
  Eigen::MatrixXd theta;
  Eigen::VectorXd sigma2;
  int states() const { return static_cast<int>(initial.size()); }
};

/// Preallocated buffers for one regression size and state count.
class SsImpWorkspace {
 public:
  SsImpWorkspace(const Regression& reg, int s);
  /// Scaled forward–backward under `params`; returns log P(O|λ) (3.44) and leaves the
  /// posteriors γ (n × s) in gamma(). Real-time safe in the sense of no allocation.
  [[nodiscard]] double ForwardBackward(const HmmParams& params) noexcept;
  /// One Baum–Welch re-estimation (3.31–3.34) from the last ForwardBackward. States whose
  /// weighted LS is singular keep their θ. No allocation.
  void Reestimate(HmmParams* params, double sigma2_floor) noexcept;
  /// max_k min_i |y_k − ŷ_i(k)| (3.53–3.55) under `params`.
  [[nodiscard]] double MaxMinimumError(const HmmParams& params) noexcept;
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMat& gamma() const { return gamma_; }

 private:
  void Emissions(const HmmParams& hp) noexcept;   // resid_, emis_ (scaled), offset_
  double Forward(const HmmParams& hp) noexcept;   // alpha_, scale_; returns log P
  void Backward(const HmmParams& hp) noexcept;    // beta_
  void Posteriors(const HmmParams& hp) noexcept;  // gamma_, xi_sum_
  const Regression* reg_;
  int n_, s_, p_, width_;
  RowMat moments_;                              // n × width: packed x xᵀ, x y, y²
  RowMat resid_, emis_, alpha_, beta_, gamma_;  // n × s
  RowMat xi_sum_, stats_;                       // s × s, s × width
  Eigen::VectorXd offset_, scale_;              // n
};

/// Log-Viterbi best state sequence (3.46–3.52).
[[nodiscard]] std::vector<int> Viterbi(const Regression& reg, const HmmParams& params);
/// S_k = argmin_i |y_k − ŷ_i(k)| (3.54).
[[nodiscard]] std::vector<int> MinimumErrorStates(const Regression& reg, const HmmParams& params);

/// Result of the best restart.
struct SsImpFit {
  HmmParams params;
  double loglik = 0.0;
  int iterations = 0;
  int best_restart = 0;
  bool met_epsilon = false;  ///< (3.55) satisfied at the end
  std::vector<double> restart_logliks;
};

/// Baum–Welch from random initialisations (random contiguous segments fitted by LS), best by
/// log-likelihood (restarts meeting (3.55) first when stop_on_model_error). Deterministic for a
/// fixed seed. Throws core::InputError if s < 1, n < p·s or restarts < 1.
[[nodiscard]] SsImpFit FitSsImp(const Regression& reg, int s, const SsImpConfig& config,
                                const ProgressFn& progress = {});

/// FitSsImp plus switching and the model. Throws as FitSsImp.
[[nodiscard]] Model IdentifySsImp(const Regression& reg, const RegressionConfig& rc, int s,
                                  const SsImpConfig& config, const ProgressFn& progress = {});

}  // namespace hvt::identification
