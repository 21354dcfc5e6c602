#pragma once
/// Derived signals: velocity and acceleration from sampled position (thesis Ch. 3: velocity and
/// acceleration derived from the position and low-pass filtered).
///
/// The differentiator is a local quadratic least-squares fit (a Savitzky–Golay filter that also
/// works on non-uniform time stamps): at sample k the samples k−w … k+w (shifted inwards at the
/// ends so that the window keeps 2w+1 samples) are fitted by x(τ) ≈ a + b(τ−t_k) + c(τ−t_k)²;
/// then ẋ(k) = b and ẍ(k) = 2c. It is exact for polynomials up to degree 2, and a low-pass
/// differentiator: at uniform sampling period T its velocity gain follows jω up to roughly
/// f ≈ 0.6/((2w+1)T) and falls off above, so white position noise of std σ becomes velocity
/// noise of std ≈ σ·√12 / (T·(2w+1)^{3/2}). w = 0 is rejected.

#include <Eigen/Core>
#include <string>

namespace hvt::identification {

/// Configuration of the differentiator. Defaults: w = 20 samples (±20 ms at 1 kHz).
struct DerivativeConfig {
  int half_window = 20;  ///< w: samples on each side of the evaluation point, ≥ 1
};

/// Velocity and acceleration of `x` sampled at strictly increasing times `t` [s].
struct Derivatives {
  Eigen::VectorXd velocity;      ///< [unit of x / s]
  Eigen::VectorXd acceleration;  ///< [unit of x / s²]
};

/// Computes ẋ and ẍ by the local quadratic fit above. Throws core::InputError if the sizes
/// differ, there are fewer than 3 samples, half_window < 1, or t is not strictly increasing
/// (the message names the 1-based row; `what` names the source in messages).
[[nodiscard]] Derivatives DifferentiateLocalQuadratic(const Eigen::VectorXd& t,
                                                      const Eigen::VectorXd& x,
                                                      const DerivativeConfig& config,
                                                      const std::string& what = "signal");

/// Throws core::InputError naming `source`, the 1-based row and `column` unless t is strictly
/// increasing and finite.
void CheckStrictlyIncreasing(const Eigen::VectorXd& t, const std::string& source,
                             const std::string& column);

}  // namespace hvt::identification
