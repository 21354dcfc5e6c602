#include "hvt/identification/ssimp.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "arx_common.hpp"

namespace hvt::identification {
namespace {

using testing::kArxTruth;

Model SsArx(const Regression& r, Topology topo = Topology::kLeftRight) {
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  SsImpConfig c;
  c.topology = topo;
  return IdentifySsImp(r, rc, 3, c);
}

TEST(IdentSsImp, RecoversSwitchingArxModesOverSeeds) {  // Table 3.3 (SS-ARX)
  const auto med = testing::MedianOverSeeds([](const Regression& r) { return SsArx(r); });
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(med.value[i][0], kArxTruth[i][0], 0.25) << "slope of mode " << i + 1;
    EXPECT_NEAR(med.value[i][1], kArxTruth[i][1], 0.25) << "offset of mode " << i + 1;
  }
}

// A tiny HMM for brute-force checks.
struct Tiny {
  Regression reg;
  HmmParams hp;
};

Tiny MakeTiny() {
  Tiny t;
  t.reg.names = {"x", "1"};
  const int n = 7;
  t.reg.X.resize(n, 2);
  t.reg.y.resize(n);
  for (int k = 0; k < n; ++k) {
    t.reg.X(k, 0) = 0.3 * k - 1.0;
    t.reg.X(k, 1) = 1.0;
    t.reg.y[k] = k < 4 ? 2.0 * t.reg.X(k, 0) + 0.1 * (k % 2) : -t.reg.X(k, 0) + 0.5;
  }
  t.hp.transition.resize(2, 2);
  t.hp.transition << 0.8, 0.2, 0.3, 0.7;
  t.hp.initial.resize(2);
  t.hp.initial << 0.6, 0.4;
  t.hp.theta.resize(2, 2);
  t.hp.theta << 2.0, 0.0, -1.0, 0.5;
  t.hp.sigma2.resize(2);
  t.hp.sigma2 << 0.04, 0.09;
  return t;
}

double LogEmission(const Tiny& t, int i, int k) {
  const double e = t.reg.y[k] - t.reg.X.row(k).dot(t.hp.theta.row(i));
  return -0.5 * std::log(2 * M_PI * t.hp.sigma2[i]) - 0.5 * e * e / t.hp.sigma2[i];
}

TEST(IdentSsImp, ScaledForwardBackwardMatchesBruteForceLikelihood) {
  const Tiny t = MakeTiny();
  const int n = static_cast<int>(t.reg.rows());
  double total = 0.0;
  for (int path = 0; path < (1 << n); ++path) {
    double lp = 0.0;
    for (int k = 0; k < n; ++k) {
      const int s = (path >> k) & 1;
      lp +=
          k == 0 ? std::log(t.hp.initial[s]) : std::log(t.hp.transition((path >> (k - 1)) & 1, s));
      lp += LogEmission(t, s, k);
    }
    total += std::exp(lp);
  }
  SsImpWorkspace ws(t.reg, 2);
  EXPECT_NEAR(ws.ForwardBackward(t.hp), std::log(total), 1e-10);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(ws.gamma().row(k).sum(), 1.0, 1e-12);
}

TEST(IdentSsImp, LogViterbiMatchesBruteForceBestPath) {
  const Tiny t = MakeTiny();
  const int n = static_cast<int>(t.reg.rows());
  double best = -1e300;
  int best_path = 0;
  for (int path = 0; path < (1 << n); ++path) {
    double lp = 0.0;
    for (int k = 0; k < n; ++k) {
      const int s = (path >> k) & 1;
      lp +=
          k == 0 ? std::log(t.hp.initial[s]) : std::log(t.hp.transition((path >> (k - 1)) & 1, s));
      lp += LogEmission(t, s, k);
    }
    if (lp > best) {
      best = lp;
      best_path = path;
    }
  }
  const std::vector<int> v = Viterbi(t.reg, t.hp);
  for (int k = 0; k < n; ++k) EXPECT_EQ(v[static_cast<std::size_t>(k)], (best_path >> k) & 1);
}

TEST(IdentSsImp, BaumWelchNeverLowersTheLikelihood) {
  const Regression r = testing::ArxRegression(testing::MakeArx(2));
  SsImpConfig c;
  c.restarts = 1;
  c.max_iterations = 1;
  double prev = -1e300;
  for (int it = 1; it <= 15; ++it) {
    c.max_iterations = it;
    c.tolerance = 0.0;
    const SsImpFit f = FitSsImp(r, 3, c);
    EXPECT_GE(f.loglik, prev - 1e-7 * std::abs(prev)) << "iteration " << it;
    prev = f.loglik;
  }
}

TEST(IdentSsImp, LeftRightTopologyKeepsItsStructuralZeros) {
  const Regression r = testing::ArxRegression(testing::MakeArx(6));
  SsImpConfig c;
  const SsImpFit f = FitSsImp(r, 3, c);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (j != i && j != i + 1) {
        EXPECT_EQ(f.params.transition(i, j), 0.0);
      }
    }
    EXPECT_NEAR(f.params.transition.row(i).sum(), 1.0, 1e-12);
  }
  EXPECT_NEAR(f.params.initial[0], 1.0, 1e-12);
}

TEST(IdentSsImp, ErgodicTopologyFitsAndReportsTheMatrix) {
  const Regression r = testing::ArxRegression(testing::MakeArx(7));
  const Model m = SsArx(r, Topology::kErgodic);
  ASSERT_EQ(m.transition.rows(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.transition.row(i).sum(), 1.0, 1e-9);
  EXPECT_NEAR(m.initial_distribution.sum(), 1.0, 1e-9);
  EXPECT_TRUE(std::isfinite(m.loglik));
  EXPECT_LT(m.mean_abs_error, 1.0);
}

TEST(IdentSsImp, MinimumModelErrorSwitchingMeetsEpsilon) {  // (3.53)–(3.55)
  const Regression r = testing::ArxRegression(testing::MakeArx(8));
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  SsImpConfig c;
  c.stop_on_model_error = true;
  c.epsilon = 2.0;
  c.switching = Switching::kMinimumError;
  c.intensity_window = 1;
  const Model m = IdentifySsImp(r, rc, 3, c);
  EXPECT_TRUE(m.details["met_epsilon"].get<bool>());
  // With min-error switching and no filtering every sample's state error is within ε.
  const std::vector<int> labels = FromSegments(m.segments, static_cast<int>(r.rows()));
  for (Eigen::Index k = 0; k < r.rows(); ++k) {
    const Eigen::RowVector2d x = r.X.row(k);
    EXPECT_LE(std::abs(r.y[k] - m.Predict(labels[static_cast<std::size_t>(k)], x.data())), 2.0);
  }
}

TEST(IdentSsImp, RejectsTooFewSamplesForTheStates) {
  const Regression r = testing::ArxRegression(testing::MakeArx(9, 5));
  SsImpConfig c;
  try {
    [[maybe_unused]] const auto unexpected = FitSsImp(r, 3, c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than 2 regressors x 3 states"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hvt::identification
