#include "hvt/identification/regression.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hvt::identification {
namespace {

CsvTable Table(int n, bool with_xd) {
  CsvTable t;
  t.source = "trial.csv";
  t.header = {"t", "x", "f"};
  if (with_xd) t.header.push_back("xd");
  t.columns.assign(t.header.size(), {});
  for (int k = 0; k < n; ++k) {
    const double tt = k * 1e-3;
    const double x = 0.01 * std::sin(3.0 * tt);
    const double v = 0.03 * std::cos(3.0 * tt);
    t.columns[0].push_back(tt);
    t.columns[1].push_back(x);
    t.columns[2].push_back(500.0 * x + 50.0 * v - 2.0);
    if (with_xd) t.columns[3].push_back(v);
  }
  return t;
}

TEST(IdentRegression, DerivesMissingVelocityAndAccelerationFromPosition) {
  RegressionConfig rc;
  rc.regressors = {"xdd", "xd", "x", "1"};
  const Regression r = BuildRegression(Table(2000, false), rc);
  ASSERT_EQ(r.cols(), 4);
  EXPECT_TRUE(r.derived[0]);
  EXPECT_TRUE(r.derived[1]);
  EXPECT_FALSE(r.derived[2]);
  for (int k = 100; k < 1900; k += 100) {
    const double tt = k * 1e-3;
    // Bias of the quadratic fit: about x'''·w²/10 (w = 20 ms).
    EXPECT_NEAR(r.X(k, 1), 0.03 * std::cos(3.0 * tt), 3e-5);
    EXPECT_NEAR(r.X(k, 0), -0.09 * std::sin(3.0 * tt), 1e-4);
    EXPECT_EQ(r.X(k, 3), 1.0);
  }
}

TEST(IdentRegression, UsesRecordedColumnsWhenPresent) {
  RegressionConfig rc;
  rc.regressors = {"xd", "x", "1"};
  const Regression r = BuildRegression(Table(50, true), rc);
  EXPECT_FALSE(r.derived[0]);
  EXPECT_DOUBLE_EQ(r.X(7, 0), 0.03 * std::cos(3.0 * 7e-3));
}

TEST(IdentRegression, LeastSquaresRecoversImpedanceExactly) {
  RegressionConfig rc;
  rc.regressors = {"xd", "x", "1"};
  const Regression r = BuildRegression(Table(500, true), rc);
  const Eigen::VectorXd th = SolveLeastSquares(r.X, r.y, r.names, "trial");
  EXPECT_NEAR(th[0], 50.0, 1e-6);
  EXPECT_NEAR(th[1], 500.0, 1e-6);
  EXPECT_NEAR(th[2], -2.0, 1e-8);
  NormalEquations ne(3);
  for (Eigen::Index k = 0; k < r.rows(); ++k) {
    const Eigen::RowVector3d row = r.X.row(k);
    ne.Add(row.data(), r.y[k]);
  }
  const LsSolution s = SolveNormalEquations(ne);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.theta[1], 500.0, 1e-4);
  EXPECT_NEAR(s.sse, 0.0, 1e-6);
}

TEST(IdentRegression, SingularDataNamesTheCollinearRegressor) {
  Eigen::MatrixXd X(10, 2);
  X.col(0).setConstant(3.0);  // 'x' constant: collinear with '1'
  X.col(1).setOnes();
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(10, 0, 1);
  try {
    [[maybe_unused]] const auto unexpected = SolveLeastSquares(X, y, {"x", "1"}, "cluster 0");
    FAIL();
  } catch (const SingularDataError& e) {
    EXPECT_NE(std::string(e.what()).find("cluster 0: regressor '"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos);
  }
  NormalEquations ne(2);
  for (int k = 0; k < 10; ++k) {
    const Eigen::RowVector2d row = X.row(k);
    ne.Add(row.data(), y[k]);
  }
  EXPECT_FALSE(SolveNormalEquations(ne).ok);
}

TEST(IdentRegression, ReportsMissingColumnsAndBadRegressorLists) {
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  rc.output_column = "force";
  EXPECT_THROW(BuildRegression(Table(10, false), rc), core::InputError);
  rc.output_column = "f";
  rc.regressors = {"x", "x"};
  EXPECT_THROW(BuildRegression(Table(10, false), rc), core::InputError);
  rc.regressors = {"xdd", "xd", "x", "1", "z"};
  EXPECT_THROW(BuildRegression(Table(10, false), rc), core::InputError);
  rc.regressors = {"z", "1"};
  try {
    [[maybe_unused]] const auto unexpected = BuildRegression(Table(10, false), rc);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing column 'z'"), std::string::npos);
  }
  // Derivation needs t.
  CsvTable t = Table(10, false);
  t.header[0] = "time";
  rc.regressors = {"xd", "x", "1"};
  try {
    [[maybe_unused]] const auto unexpected = BuildRegression(t, rc);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing column 't' (needed to derive 'xd'"),
              std::string::npos)
        << e.what();
  }
}

TEST(IdentRegression, RejectsNonIncreasingTimeNamingRowAndColumn) {
  CsvTable t = Table(10, false);
  t.columns[0][5] = t.columns[0][4];
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  try {
    [[maybe_unused]] const auto unexpected = BuildRegression(t, rc);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial.csv: row 6, column 't'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hvt::identification
