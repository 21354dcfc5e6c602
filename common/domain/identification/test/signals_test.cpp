#include "hvt/identification/signals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hvt/core/error.hpp"

namespace hvt::identification {
namespace {

TEST(IdentDerivatives, ExactForAQuadraticOnNonUniformTime) {
  const int n = 200;
  Eigen::VectorXd t(n), x(n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(0.5e-3, 1.5e-3);
  t[0] = 0.0;
  for (int k = 1; k < n; ++k) t[k] = t[k - 1] + jitter(rng);
  for (int k = 0; k < n; ++k) x[k] = 0.1 + 0.02 * t[k] - 3.0 * t[k] * t[k];
  const Derivatives d = DifferentiateLocalQuadratic(t, x, {10});
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(d.velocity[k], 0.02 - 6.0 * t[k], 1e-8);
    EXPECT_NEAR(d.acceleration[k], -6.0, 1e-5);
  }
}

TEST(IdentDerivatives, LowPassReducesNoiseAsDocumented) {
  const int n = 4000;
  const double T = 1e-3, sigma = 1e-5;
  const int w = 20;
  Eigen::VectorXd t(n), x(n);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int k = 0; k < n; ++k) {
    t[k] = k * T;
    x[k] = 0.02 * t[k] + noise(rng);
  }
  const Derivatives d = DifferentiateLocalQuadratic(t, x, {w});
  const Eigen::ArrayXd e = d.velocity.segment(w, n - 2 * w).array() - 0.02;
  const double sd = std::sqrt(e.square().mean());
  // Linear-fit bound σ√12/(T(2w+1)^{3/2}); the quadratic fit's is about 1.5× larger at the
  // centre.
  const double linear = sigma * std::sqrt(12.0) / (T * std::pow(2.0 * w + 1.0, 1.5));
  EXPECT_GT(sd, 0.8 * linear);
  EXPECT_LT(sd, 2.0 * linear);
}

TEST(IdentDerivatives, RejectsNonIncreasingTimeNamingTheRow) {
  Eigen::VectorXd t(4), x = Eigen::VectorXd::Zero(4);
  t << 0.0, 1.0, 1.0, 2.0;
  try {
    [[maybe_unused]] const auto unexpected = DifferentiateLocalQuadratic(t, x, {1}, "trial.csv");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial.csv: row 3, column 't'"), std::string::npos)
        << e.what();
  }
}

TEST(IdentDerivatives, RejectsTooFewSamplesAndBadWindow) {
  Eigen::VectorXd t(2), x(2);
  t << 0, 1;
  x << 0, 1;
  EXPECT_THROW(DifferentiateLocalQuadratic(t, x, {1}), core::InputError);
  Eigen::VectorXd t3(3), x3(3);
  t3 << 0, 1, 2;
  x3 << 0, 1, 2;
  EXPECT_THROW(DifferentiateLocalQuadratic(t3, x3, {0}), core::InputError);
}

}  // namespace
}  // namespace hvt::identification
