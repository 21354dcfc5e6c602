#include "hvt/identification/signals.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "hvt/core/error.hpp"

namespace hvt::identification {

void CheckStrictlyIncreasing(const Eigen::VectorXd& t, const std::string& source,
                             const std::string& column) {
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) {
      throw core::InputError(source + ": row " + std::to_string(k + 1) + ", column '" + column +
                             "': time is not finite");
    }
    if (k > 0 && !(t[k] > t[k - 1])) {
      throw core::InputError(source + ": row " + std::to_string(k + 1) + ", column '" + column +
                             "': time " + std::to_string(t[k]) +
                             " is not greater than the previous row's " + std::to_string(t[k - 1]) +
                             " (time must be strictly increasing)");
    }
  }
}

Derivatives DifferentiateLocalQuadratic(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                        const DerivativeConfig& config, const std::string& what) {
  if (t.size() != x.size()) {
    throw core::InputError(what + ": time and signal have different lengths");
  }
  const Eigen::Index n = t.size();
  if (n < 3) {
    throw core::InputError(what + ": at least 3 samples are needed to differentiate, got " +
                           std::to_string(n));
  }
  if (config.half_window < 1) {
    throw core::InputError(what + ": derivative half window must be >= 1, got " +
                           std::to_string(config.half_window));
  }
  CheckStrictlyIncreasing(t, what, "t");
  const Eigen::Index w = std::min<Eigen::Index>(config.half_window, (n - 1) / 2);
  const Eigen::Index len = 2 * w + 1;
  Derivatives d;
  d.velocity.resize(n);
  d.acceleration.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index lo = std::clamp<Eigen::Index>(k - w, 0, n - len);
    // Normalise τ by the window span so that the 3×3 normal equations stay well conditioned.
    const double span = std::max(t[lo + len - 1] - t[lo], 1e-300);
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (Eigen::Index i = lo; i < lo + len; ++i) {
      const double u = (t[i] - t[k]) / span;
      const double u2 = u * u;
      a(0, 0) += 1.0;
      a(0, 1) += u;
      a(0, 2) += u2;
      a(1, 2) += u2 * u;
      a(2, 2) += u2 * u2;
      b[0] += x[i];
      b[1] += x[i] * u;
      b[2] += x[i] * u2;
    }
    a(1, 0) = a(0, 1);
    a(1, 1) = a(0, 2);
    a(2, 0) = a(0, 2);
    a(2, 1) = a(1, 2);
    const Eigen::Vector3d c = a.ldlt().solve(b);
    d.velocity[k] = c[1] / span;
    d.acceleration[k] = 2.0 * c[2] / (span * span);
  }
  return d;
}

}  // namespace hvt::identification
