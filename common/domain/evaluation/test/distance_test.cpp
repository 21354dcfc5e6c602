#include "hvt/evaluation/distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "hvt/core/error.hpp"

namespace hvt::evaluation {
namespace {

const FeatureVector kTrainer = {40.0, 41.0, 0.010, 0.011, 12.0, 11.0, 10.0};

TEST(EvaluationDistance, NormalisedDistanceEq58) {
  const FeatureVector s = {20.0, 41.0, 0.015, 0.011, 24.0, 5.5, 0.0};
  const FeatureVector d = NormalisedDistances(kTrainer, s);
  EXPECT_DOUBLE_EQ(d[0], 0.5);
  EXPECT_DOUBLE_EQ(d[1], 0.0);
  EXPECT_NEAR(d[2], 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(d[4], 1.0);
  EXPECT_DOUBLE_EQ(d[5], 0.5);
  EXPECT_DOUBLE_EQ(d[6], 1.0);
}

TEST(EvaluationDistance, ZeroReferenceOrNaNIsLeftOut) {
  FeatureVector t = kTrainer;
  t[3] = 0.0;
  FeatureVector s = kTrainer;
  s[0] = std::nan("");
  const FeatureVector d = NormalisedDistances(t, s);
  EXPECT_TRUE(std::isnan(d[0]));
  EXPECT_TRUE(std::isnan(d[3]));
  EXPECT_DOUBLE_EQ(WeightedDistance(t, s, kTable52Weights), 0.0);
}

TEST(EvaluationDistance, WeightsEq59FromFirstTrialsAveraged) {
  FeatureVector a = kTrainer, b = kTrainer;
  a[0] = 20.0;  // D̄ = 0.5
  b[0] = 40.0;  // D̄ = 0
  a[4] = 24.0;  // D̄ = 1
  b[4] = 24.0;  // D̄ = 1
  const FeatureVector w = WeightsFromFirstTrials(kTrainer, {a, b});
  // Mean D̄: F_w 0.25, T_w 1 ⇒ weights 0.2 and 0.8.
  EXPECT_NEAR(w[0], 0.2, 1e-12);
  EXPECT_NEAR(w[4], 0.8, 1e-12);
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-12);
  EXPECT_THROW(WeightsFromFirstTrials(kTrainer, {}), core::InputError);
  EXPECT_THROW(WeightsFromFirstTrials(kTrainer, {kTrainer}), core::InputError);
}

TEST(EvaluationDistance, Table52WeightsSumToOne) {
  EXPECT_NEAR(std::accumulate(kTable52Weights.begin(), kTable52Weights.end(), 0.0), 1.0, 1e-3);
}

TEST(EvaluationDistance, WeightedDistanceEq510AndAbsoluteFormEq511) {
  FeatureVector s = kTrainer;
  s[0] = 20.0;  // D̄ = 0.5
  s[5] = 0.0;   // D̄ = 1
  const FeatureVector w = {0.5, 0, 0, 0, 0, 0.5, 0};
  EXPECT_NEAR(WeightedDistance(kTrainer, s, w), std::sqrt(0.5 * 0.25 + 0.5 * 1.0), 1e-12);
  EXPECT_NEAR(WeightedAbsDistance(kTrainer, s, w), 0.5 * 0.5 + 0.5 * 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(WeightedDistance(kTrainer, kTrainer, kTable52Weights), 0.0);
  // With Table 5.2: only T_cor off by 100 % ⇒ sqrt(0.2845 / Σw).
  FeatureVector t_cor = kTrainer;
  t_cor[5] = 22.0;
  const double wsum = std::accumulate(kTable52Weights.begin(), kTable52Weights.end(), 0.0);
  EXPECT_NEAR(WeightedDistance(kTrainer, t_cor, kTable52Weights), std::sqrt(0.2845 / wsum), 1e-12);
}

identification::Model TwoStateModel(double k1, double k2) {
  identification::Model m;
  m.method = "wkm";
  m.regressors = {"xdd", "xd", "x", "1"};
  m.states.resize(2);
  m.states[0].theta = Eigen::Vector4d(1.0, 10.0, k1, 0.0);
  m.states[1].theta = Eigen::Vector4d(2.0, 20.0, k2, 5.0);
  m.states[0].sigma2 = m.states[1].sigma2 = 0.25;
  m.segments = {{0, 99, 0}, {100, 199, 1}};
  return m;
}

TEST(EvaluationDistance, ModelParameterDistanceEq512PerState) {
  identification::Model t = TwoStateModel(100.0, 200.0), s = TwoStateModel(103.0, 200.0);
  s.states[1].theta[0] = 6.0;   // Δm = 4
  s.states[1].theta[1] = 23.0;  // Δd = 3
  s.states[1].theta[3] = 99.0;  // f0 is not part of (5.12)
  const std::vector<double> d = ModelParameterDistance(t, s);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0], 3.0);
  EXPECT_DOUBLE_EQ(d[1], 5.0);
  identification::Model three = s;
  three.states.push_back(three.states[0]);
  EXPECT_THROW(ModelParameterDistance(t, three), core::InputError);
}

// Observations of a two-state switching model y = θ_i x + noise.
identification::Regression Observations(const identification::Model& m, uint64_t seed) {
  identification::Regression r;
  r.source = "constructed";
  r.names = m.regressors;
  const int n = 200;
  r.X.resize(n, 4);
  r.y.resize(n);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const int s = k < 100 ? 0 : 1;
    r.X.row(k) << u(rng), u(rng), 0.01 * k, 1.0;
    r.y[k] = r.X.row(k).dot(m.states[s].theta.transpose()) + noise(rng);
  }
  return r;
}

TEST(EvaluationDistance, HmmDistanceIsZeroForTheSameModelAndNegativeOtherwise) {
  const identification::Model t = TwoStateModel(100.0, 200.0);
  const identification::Model s = TwoStateModel(140.0, 150.0);
  const auto ot = Observations(t, 1), os = Observations(s, 2);
  EXPECT_NEAR(HmmDistance(t, t, ot), 0.0, 1e-12);
  const double d_ts = HmmDistance(t, s, os), d_st = HmmDistance(s, t, ot);
  EXPECT_LT(d_ts, 0.0);
  EXPECT_LT(d_st, 0.0);
  EXPECT_NEAR(SymmetricHmmDistance(t, ot, s, os), 0.5 * (d_ts + d_st), 1e-12);
  EXPECT_DOUBLE_EQ(SymmetricHmmDistance(t, ot, s, os), SymmetricHmmDistance(s, os, t, ot));
  // Closer student, smaller |D̄|.
  const identification::Model near = TwoStateModel(105.0, 195.0);
  EXPECT_LT(std::abs(SymmetricHmmDistance(t, ot, near, Observations(near, 3))),
            std::abs(SymmetricHmmDistance(t, ot, s, os)));
}

TEST(EvaluationDistance, LeftToRightChainFromDwellTimes) {
  const identification::HmmParams h = ToHmm(TwoStateModel(1, 2));
  EXPECT_NEAR(h.transition(0, 0), 0.99, 1e-12);
  EXPECT_NEAR(h.transition(0, 1), 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(h.transition(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(h.initial[0], 1.0);
}

TEST(EvaluationDistance, HmmDistanceRejectsObservationsWithOtherRegressors) {
  const identification::Model t = TwoStateModel(100.0, 200.0);
  identification::Regression r = Observations(t, 1);
  r.names = {"xd", "x", "1", "xdd"};
  EXPECT_THROW(HmmDistance(t, t, r), core::InputError);
}

TEST(EvaluationDistance, TrialRegressionFromSamplesInTheWindow) {
  std::vector<Sample> v(500);
  for (int k = 0; k < 500; ++k) {
    v[k].t_s = k / 1000.0;
    v[k].depth_m = 0.01 * v[k].t_s;
    v[k].thrust_N = 40.0;
  }
  v[10].thrust_N = std::nan("");
  identification::RegressionConfig rc;
  const auto r = TrialRegression(v, 0.1, 0.4, rc);
  EXPECT_EQ(r.rows(), 301 - 0);  // samples 100…400, none of them NaN
  EXPECT_NEAR(r.X(150, r.Find("xd")), 0.01, 1e-9);
}

}  // namespace
}  // namespace hvt::evaluation
