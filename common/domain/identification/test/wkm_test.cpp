#include "hvt/identification/wkm.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cstdlib>
#include <numeric>

#include "arx_common.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace hvt::identification {
namespace {

using testing::kArxTruth;

Model Wkm(const Regression& r, bool refine = true) {
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  WkmConfig c;
  c.neighbors = 10;
  c.intensity_window = 1;
  c.refine_boundaries = refine;
  return IdentifyWkm(r, rc, 3, c);
}

TEST(IdentWkm, RecoversSwitchingArxModesOverSeeds) {  // Table 3.2
  const auto med = testing::MedianOverSeeds([](const Regression& r) { return Wkm(r); });
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(med.value[i][0], kArxTruth[i][0], 0.25) << "slope of mode " << i + 1;
    EXPECT_NEAR(med.value[i][1], kArxTruth[i][1], 0.25) << "offset of mode " << i + 1;
  }
}

TEST(IdentWkm, LocalModelsEqualBruteForceNearestNeighbourFits) {
  const testing::ArxData d = testing::MakeArx(11, 60);
  const Regression r = testing::ArxRegression(d);
  WkmConfig c;
  c.neighbors = 12;
  const LocalModels lm = BuildLocalModels(r, c);
  ASSERT_EQ(lm.n, 60);
  ASSERT_EQ(lm.d, 3);  // θ (2) + x̄ (1)
  for (int j = 0; j < 60; ++j) {
    std::vector<int> idx(60);
    std::iota(idx.begin(), idx.end(), 0);
    const double xj = r.X(j, 0);
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
      const double da = std::abs(r.X(a, 0) - xj), db = std::abs(r.X(b, 0) - xj);
      return da < db || (da == db && a < b);
    });
    Eigen::MatrixXd X(12, 2);
    Eigen::VectorXd y(12);
    for (int k = 0; k < 12; ++k) {
      X.row(k) = r.X.row(idx[static_cast<std::size_t>(k)]);
      y[k] = r.y[idx[static_cast<std::size_t>(k)]];
    }
    const Eigen::VectorXd th = X.colPivHouseholderQr().solve(y);
    EXPECT_NEAR(lm.theta(j, 0), th[0], 1e-8 * (1 + std::abs(th[0]))) << "sample " << j;
    EXPECT_NEAR(lm.theta(j, 1), th[1], 1e-8 * (1 + std::abs(th[1]))) << "sample " << j;
  }
}

TEST(IdentWkm, TimeWindowLocalModelsEqualWindowFits) {
  const testing::ArxData d = testing::MakeArx(12, 40);
  const Regression r = testing::ArxRegression(d);
  WkmConfig c;
  c.neighbors = 9;
  c.neighborhood = Neighborhood::kTimeWindow;
  const LocalModels lm = BuildLocalModels(r, c);
  for (int j = 0; j < 40; ++j) {
    const int lo = std::clamp(j - 4, 0, 40 - 9);
    const Eigen::VectorXd th =
        r.X.middleRows(lo, 9).colPivHouseholderQr().solve(r.y.segment(lo, 9));
    EXPECT_NEAR(lm.theta(j, 0), th[0], 1e-8 * (1 + std::abs(th[0])));
    EXPECT_NEAR(lm.theta(j, 1), th[1], 1e-8 * (1 + std::abs(th[1])));
  }
}

TEST(IdentWkm, ReportsHowOftenTheMinimumCostWasReached) {
  const Regression r = testing::ArxRegression(testing::MakeArx(3));
  WkmConfig c;
  c.neighbors = 10;
  c.restarts = 40;
  const LocalModels lm = BuildLocalModels(r, c);
  const WkmClustering cl = ClusterLocalModels(lm, 3, c);
  ASSERT_EQ(cl.restart_costs.size(), 40u);
  EXPECT_EQ(*std::min_element(cl.restart_costs.begin(), cl.restart_costs.end()), cl.cost);
  EXPECT_GE(cl.restarts_at_minimum, 2) << "the minimum should be reached several times";
  EXPECT_LE(cl.restarts_at_minimum, 40);
}

TEST(IdentWkm, SameSeedGivesTheSameModel) {
  const Regression r = testing::ArxRegression(testing::MakeArx(4));
  const Model a = Wkm(r), b = Wkm(r);
  EXPECT_EQ(ToJson(a).dump(), ToJson(b).dump());
}

TEST(IdentWkm, ResultsDoNotDependOnTheThreadCount) {
#ifdef _OPENMP
  // A trial long enough for several neighbour-search chunks and parallel restarts.
  const testing::ArxData d = testing::MakeArx(21, 2000);
  const Regression r = testing::ArxRegression(d);
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  WkmConfig c;
  c.neighbors = 60;
  c.restarts = 8;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::string one = ToJson(IdentifyWkm(r, rc, 3, c)).dump();
  omp_set_num_threads(2);
  const std::string two = ToJson(IdentifyWkm(r, rc, 3, c)).dump();
  omp_set_num_threads(saved);
  EXPECT_EQ(one, two);
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

TEST(IdentWkm, SingularLocalDatasetNamesRowAndRegressor) {
  // x holds still for 30 samples: every local dataset there has a constant x (collinear with 1).
  CsvTable t;
  t.source = "still.csv";
  t.header = {"x", "f"};
  t.columns.assign(2, {});
  for (int k = 0; k < 60; ++k) {
    t.columns[0].push_back(k < 30 ? 0.05 : 0.05 + 0.001 * (k - 29));
    t.columns[1].push_back(1.0 + 0.01 * (k % 7));
  }
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  const Regression r = BuildRegression(t, rc);
  WkmConfig c;
  c.neighbors = 10;
  try {
    [[maybe_unused]] const auto unexpected = BuildLocalModels(r, c);
    FAIL();
  } catch (const SingularDataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("still.csv: row 1: the local dataset"), std::string::npos) << m;
    EXPECT_NE(m.find("regressor '"), std::string::npos) << m;
  }
}

TEST(IdentWkm, AShortPauseIsFittedWithARidgeAndCounted) {
  // x holds still for 12 of 400 samples (a hand resting for 12 ms): the local datasets there
  // are singular, as in the test above, but they are 3 % of the samples, within
  // max_ridged_fraction: fitted with the ridge term, counted, and every model stays finite.
  CsvTable t;
  t.source = "pause.csv";
  t.header = {"x", "f"};
  t.columns.assign(2, {});
  for (int k = 0; k < 400; ++k) {
    const double x = k < 200 ? 0.05 + 0.001 * k : (k < 212 ? 0.25 : 0.25 + 0.001 * (k - 211));
    t.columns[0].push_back(x);
    t.columns[1].push_back(1.0 + 2.0 * x + 0.01 * (k % 7));
  }
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  const Regression r = BuildRegression(t, rc);
  WkmConfig c;
  c.neighbors = 10;
  const LocalModels lm = BuildLocalModels(r, c);
  EXPECT_GE(lm.ridged, 1);
  EXPECT_LE(lm.ridged, 20);
  EXPECT_TRUE(lm.theta.allFinite());
  EXPECT_TRUE(lm.z.allFinite());
  // Without the ridge the same data are singular, naming a row of the pause.
  c.ridge = 0.0;
  try {
    [[maybe_unused]] const auto unexpected = BuildLocalModels(r, c);
    FAIL();
  } catch (const SingularDataError& e) {
    const std::string m = e.what();
    const int row = std::atoi(m.c_str() + m.find("row ") + 4);
    EXPECT_GE(row, 195) << m;
    EXPECT_LE(row, 218) << m;
  }
}

TEST(IdentWkm, RejectsNeighbourCountOutOfRange) {
  const Regression r = testing::ArxRegression(testing::MakeArx(5));
  WkmConfig c;
  c.neighbors = 2;  // must exceed the 2 regressors
  EXPECT_THROW(BuildLocalModels(r, c), core::InputError);
  c.neighbors = 51;
  try {
    [[maybe_unused]] const auto unexpected = BuildLocalModels(r, c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--neighbors 51 must be in 3..50"), std::string::npos)
        << e.what();
  }
}

TEST(IdentWkm, PlainStepThreeKeepsBorderPointsOfMixedLocalDatasets) {
  // Without boundary refinement (the thesis' Step 3) a mode whose local datasets all straddle a
  // border is fitted worse; refinement recovers it. Seed 1 has only 9 points in mode 3 (< c).
  const Regression r = testing::ArxRegression(testing::MakeArx(1));
  const Model plain = Wkm(r, false), refined = Wkm(r, true);
  EXPECT_GT(std::abs(plain.states[2].theta[0] - 1.0), 1.0);
  EXPECT_NEAR(refined.states[2].theta[0], 1.0, 0.5);
  EXPECT_LT(refined.mean_abs_error, plain.mean_abs_error);
}

}  // namespace
}  // namespace hvt::identification
