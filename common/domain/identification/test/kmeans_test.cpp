#include "hvt/identification/kmeans.hpp"

#include <gtest/gtest.h>

#include "arx_common.hpp"

namespace hvt::identification {
namespace {

using testing::kArxTruth;

Model KMeansModel(const Regression& r) {
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  KMeansConfig c;
  return IdentifyKMeans(r, rc, 3, c);
}

Model WkmModel(const Regression& r) {
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  WkmConfig c;
  c.neighbors = 10;
  c.intensity_window = 1;
  return IdentifyWkm(r, rc, 3, c);
}

// Samples within 1.0 of a mode border whose state differs from the true mode.
int BorderMisassignments(const Model& m, const testing::ArxData& d) {
  const std::vector<int> labels = FromSegments(m.segments, static_cast<int>(d.mode.size()));
  int wrong = 0;
  for (std::size_t k = 0; k < d.mode.size(); ++k) {
    const double x = d.table.columns[1][k];
    const bool near = std::abs(x + 1.0) < 1.0 || std::abs(x - 2.0) < 1.0;
    if (near && labels[k] != d.mode[k]) ++wrong;
  }
  return wrong;
}

TEST(IdentKMeans, MisassignsPointsNearTheRegionBordersLikeTable31) {
  int seeds_with_errors = 0, kmeans_total = 0, wkm_total = 0;
  for (int seed = 1; seed <= testing::kArxSeeds; ++seed) {
    const testing::ArxData d = testing::MakeArx(static_cast<unsigned>(seed));
    const Regression r = testing::ArxRegression(d);
    const int km = BorderMisassignments(KMeansModel(r), d);
    seeds_with_errors += km > 0;
    kmeans_total += km;
    wkm_total += BorderMisassignments(WkmModel(r), d);
  }
  EXPECT_GE(seeds_with_errors, testing::kArxSeeds * 3 / 4);
  EXPECT_GT(kmeans_total, 3 * wkm_total);
}

TEST(IdentKMeans, SecondModeIsWrongAsInTable31) {
  const auto med = testing::MedianOverSeeds(KMeansModel);
  EXPECT_GT(std::abs(med.value[1][0] - kArxTruth[1][0]), 1.0) << "slope of mode 2";
  // The outer modes are still roughly right (Table 3.1: 4.90x+1.77, 1.01x+6.96).
  EXPECT_NEAR(med.value[0][0], kArxTruth[0][0], 0.5);
  EXPECT_NEAR(med.value[2][1], kArxTruth[2][1], 0.5);
}

TEST(IdentKMeans, ClustersSeparatedBlobsExactlyAndCountsMinimumRestarts) {
  Eigen::MatrixXd f(30, 2);
  for (int k = 0; k < 30; ++k) {
    f(k, 0) = (k / 10) * 10.0 + 0.01 * (k % 10);
    f(k, 1) = -(k / 10) * 5.0;
  }
  KMeansConfig c;
  c.restarts = 8;
  const KMeansResult r = KMeans(f, 3, c);
  for (int k = 0; k < 30; ++k)
    EXPECT_EQ(r.labels[static_cast<std::size_t>(k)],
              r.labels[static_cast<std::size_t>(k / 10 * 10)]);
  EXPECT_NE(r.labels[0], r.labels[10]);
  EXPECT_NE(r.labels[10], r.labels[20]);
  EXPECT_GE(r.restarts_at_minimum, 1);
  EXPECT_THROW(KMeans(f, 31, c), core::InputError);
}

}  // namespace
}  // namespace hvt::identification
