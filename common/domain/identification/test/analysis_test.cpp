#include "hvt/identification/analysis.hpp"

#include <gtest/gtest.h>

#include "arx_common.hpp"

namespace hvt::identification {
namespace {

TEST(IdentIntensity, RowsSumToOneAndCountClusterShares) {  // (3.24)–(3.25)
  const std::vector<int> labels = {0, 0, 1, 0, 1, 1, 1, 2, 2};
  const Eigen::MatrixXd I = Intensities(labels, 3, 4);
  ASSERT_EQ(I.rows(), 3);
  EXPECT_DOUBLE_EQ(I(0, 0), 0.75);
  EXPECT_DOUBLE_EQ(I(0, 1), 0.25);
  EXPECT_DOUBLE_EQ(I(1, 1), 0.75);
  EXPECT_DOUBLE_EQ(I(2, 2), 1.0);  // the short last window is normalised by its length
  for (Eigen::Index w = 0; w < I.rows(); ++w) EXPECT_DOUBLE_EQ(I.row(w).sum(), 1.0);
}

TEST(IdentIntensity, FilterGivesEveryWindowItsMostIntenseCluster) {
  const std::vector<int> labels = {0, 0, 1, 0, 1, 1, 0, 1, 2, 2, 2, 1};
  const std::vector<int> f = IntensityFilter(labels, 3, 4);
  const std::vector<int> expected = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
  EXPECT_EQ(f, expected);
  EXPECT_EQ(IntensityFilter(labels, 3, 1), labels);
}

TEST(IdentIntensity, TiesKeepThePreviousWindowsCluster) {
  const std::vector<int> labels = {1, 1, 0, 1, 0, 0};
  const std::vector<int> f = IntensityFilter(labels, 2, 2);
  EXPECT_EQ(f, (std::vector<int>{1, 1, 1, 1, 0, 0}));
}

TEST(IdentIntensity, RunsRequireEveryClusterToWinConsecutiveWindows) {
  const std::vector<int> runs = {0, 0, 0, 0, 1, 1, 1, 1};
  EXPECT_TRUE(AllClustersFormRuns(runs, 2, 2, 2));
  const std::vector<int> scattered = {0, 0, 1, 1, 0, 0, 1, 1};
  EXPECT_FALSE(AllClustersFormRuns(scattered, 2, 2, 2));
  EXPECT_FALSE(AllClustersFormRuns(runs, 3, 2, 2));  // cluster 2 never appears
}

TEST(IdentStateSelection, StopsWhereTheErrorNoLongerFallsAndPrefersRuns) {  // (3.22)–(3.23)
  StateSelectionConfig c;
  c.epsilon_err = 3.5;
  std::vector<StateCandidate> cands = {
      {1, 9.0, true}, {2, 3.0, true}, {3, 1.0, true}, {4, 0.98, true}, {5, 0.97, true}};
  EXPECT_EQ(SelectNumberOfStates(cands, c), 3);
  cands[2].forms_runs = false;  // s = 3 has a scattered cluster: fall back to s = 2
  EXPECT_EQ(SelectNumberOfStates(cands, c), 2);
  c.epsilon_err = 0.5;  // nobody meets ε: least error
  EXPECT_EQ(SelectNumberOfStates(cands, c), 5);
}

TEST(IdentStateSelection, AutoFindsThreeModesInTheArxExample) {
  const Regression r = testing::ArxRegression(testing::MakeArx(13));
  IdentifyConfig ic;
  ic.method = "wkm";
  ic.states = 0;
  ic.regression.regressors = {"x", "1"};
  ic.wkm.neighbors = 10;
  ic.wkm.intensity_window = 1;
  ic.selection.epsilon_err = 1.0;
  const Model m = Identify(r, ic);
  EXPECT_EQ(m.num_states(), 3);
  ASSERT_TRUE(m.details.contains("state_selection"));
  EXPECT_GE(m.details["state_selection"].size(), 3u);
}

TEST(IdentAutoWindow, MirrorsTheThesis140Windows) {
  EXPECT_EQ(AutoIntensityWindow(14000), 100);
  EXPECT_EQ(AutoIntensityWindow(50), 1);
}

}  // namespace
}  // namespace hvt::identification
