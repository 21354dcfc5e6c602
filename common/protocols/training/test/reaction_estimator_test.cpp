// ReactionEstimator: K_p from recovery times (eq. 4.4, Fig. 4.16–4.17) and the eq. 4.8 fit.
#include "hvt/training/reaction_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hvt::training {
namespace {

/// A simulated student reacting to a correction by eq. 4.8: the error e(t) = e0 until the dead
/// time τ, then decays by a first-order lag with time constant T_s towards (1 − K)·e0.
/// Returns the true recovery time (noise-free |e| < tol).
double Episode(ReactionEstimator& est, double e0, double ts, double tau, double k, double noise_N,
               std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_N);
  const double dt = 1e-3;
  double t = 0.0, rec = -1.0;
  for (int i = 0; i < 20000; ++i, t += dt) {
    const double s = t < tau ? 0.0 : 1.0 - std::exp(-(t - tau) / ts);
    const double e = e0 * (1.0 - k * s) + n(rng);
    est.Update(dt, e);
    if (rec < 0.0 && std::abs(e0 * (1.0 - k * s)) < est.config().tolerance_N) rec = t;
    if (rec >= 0.0 && t > rec + 0.5) break;
  }
  for (int i = 0; i < 300; ++i) est.Update(dt, 0.0);  // back inside
  return rec;
}

TEST(ReactionEstimator, NoEstimateBeforeAnyCorrection) {
  ReactionEstimator est;
  for (int i = 0; i < 1000; ++i) est.Update(1e-3, 1.0);
  EXPECT_DOUBLE_EQ(est.kp(), 0.0);
  EXPECT_EQ(est.episodes(), 0);
}

TEST(ReactionEstimator, KpIsInverseToRecoveryTimeLikeStudentsAandB) {
  std::mt19937 rng(3);
  ReactionEstimator a, b;
  ReactionEstimatorConfig c;  // tolerance 3 N, K_p,ref = 1 at 1 s
  a.Configure(c);
  b.Configure(c);
  // Δf ≈ −12 N (Fig. 4.16(a)); A recovers fast, B slowly.
  double ra = 0, rb = 0;
  for (int ep = 0; ep < 3; ++ep) {
    ra = Episode(a, -12.0, 0.2, 0.15, 1.0, 0.3, rng);
    rb = Episode(b, -12.0, 1.0, 0.3, 1.0, 0.3, rng);
  }
  EXPECT_EQ(a.episodes(), 3);
  // Sensor noise at the tolerance edge delays the measured return a little (more so for the
  // slow approach of B): within 15 %.
  EXPECT_NEAR(a.recovery_mean_s(), ra, 0.15 * ra);
  EXPECT_NEAR(b.recovery_mean_s(), rb, 0.15 * rb);
  EXPECT_NEAR(a.kp(), c.recovery_ref_s / ra, 0.15 / ra);
  EXPECT_NEAR(a.kp() / b.kp(), rb / ra, 0.2 * rb / ra);
  EXPECT_GT(a.kp(), 3.0 * b.kp());
}

TEST(ReactionEstimator, WithoutNoiseTheRecoveryTimeIsExact) {
  std::mt19937 rng(2);
  ReactionEstimator est;
  const double rec = Episode(est, -12.0, 0.4, 0.1, 1.0, 0.0, rng);
  EXPECT_NEAR(est.last_recovery_s(), rec, 2e-3);
  EXPECT_NEAR(est.kp(), 1.0 / rec, 1e-2);
}

TEST(ReactionEstimator, FitsTheLagAndDeadTimeOfEq48) {
  std::mt19937 rng(5);
  ReactionEstimator est;
  for (int ep = 0; ep < 4; ++ep) Episode(est, 10.0, 0.5, 0.2, 0.9, 0.2, rng);
  EXPECT_NEAR(est.lag_Ts_s(), 0.5, 0.1);
  EXPECT_NEAR(est.dead_time_s(), 0.2, 0.06);
  EXPECT_NEAR(est.lag_gain(), 0.9, 0.05);
}

TEST(ReactionEstimator, ASlowRecoveryLowersKpWhileItRuns) {
  ReactionEstimator est;
  for (int i = 0; i < 3000; ++i) est.Update(1e-3, 5.0);
  EXPECT_TRUE(est.in_episode());
  EXPECT_NEAR(est.kp(), 1.0 / 3.0, 1e-3);
}

TEST(ReactionEstimator, NoiseSpikesAreNotEpisodes) {
  ReactionEstimator est;
  for (int i = 0; i < 1000; ++i) est.Update(1e-3, i % 100 == 0 ? 4.0 : 0.5);
  EXPECT_EQ(est.episodes(), 0);
  EXPECT_DOUBLE_EQ(est.kp(), 0.0);
}

TEST(ReactionEstimator, ResetKeepsEstimatesForgetDropsThem) {
  std::mt19937 rng(1);
  ReactionEstimator est;
  Episode(est, 8.0, 0.3, 0.1, 1.0, 0.1, rng);
  const double kp = est.kp();
  ASSERT_GT(kp, 0.0);
  est.Reset();
  EXPECT_DOUBLE_EQ(est.kp(), kp);
  est.Forget();
  EXPECT_DOUBLE_EQ(est.kp(), 0.0);
}

}  // namespace
}  // namespace hvt::training
