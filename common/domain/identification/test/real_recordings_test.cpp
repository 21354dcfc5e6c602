// Real recordings of human force and position made by others (testdata/real, see its
// README.md: a 1-DoF teleoperation lever on a rigid wall and on foam, kinesthetic rim-wiping
// demonstrations with labelled phases). Every file parses as a trial, and a model identified
// on it runs forward along its recorded velocity (as the haptic node runs it). The forward
// error itself is measured by identification_forward_bench (docs/measurements/
// identification-forward.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "hvt/identification/identify.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(HVT_IDENT_TESTDATA_DIR) / "real";

std::vector<fs::path> Recordings() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kDir)) {
    if (e.path().extension() == ".csv") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

double StdDev(const std::vector<double>& v) {
  double mean = 0.0, sq = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / static_cast<double>(v.size()));
}

TEST(IdentRealRecordings, AtLeastFourRecordingsOfTwoKinds) {
  std::set<std::string> kinds;
  const auto files = Recordings();
  for (const auto& f : files) {
    const std::string stem = f.stem().string();
    kinds.insert(stem.substr(0, stem.find('_')));
  }
  EXPECT_GE(files.size(), 4u);
  EXPECT_GE(kinds.size(), 2u);
}

TEST(IdentRealRecordings, EveryFileIsATrialInSiUnits) {
  for (const auto& path : Recordings()) {
    SCOPED_TRACE(path.filename().string());
    const CsvTable t = ReadCsvFile(path.string());  // throws on a non-finite or missing cell
    ASSERT_GE(t.rows(), 500u);
    ASSERT_LE(t.rows(), 20000u);
    const auto& time = t.Column("t");
    const auto& x = t.Column("x");
    const auto& xd = t.Column("xd");
    const auto& f = t.Column("f");
    for (std::size_t k = 1; k < time.size(); ++k) ASSERT_GT(time[k], time[k - 1]) << "row " << k;
    // Hand-held motion and hand forces: within a metre and 100 N, and the force varies.
    for (std::size_t k = 0; k < t.rows(); ++k) {
      ASSERT_LT(std::abs(x[k]), 1.0) << "row " << k;
      ASSERT_LT(std::abs(xd[k]), 5.0) << "row " << k;
      ASSERT_LT(std::abs(f[k]), 100.0) << "row " << k;
    }
    EXPECT_GT(StdDev(f), 0.1);
    // The recorded velocity is the derivative of the recorded position (the same axis, units
    // and time base): its integral follows the position within 10 % of the range throughout.
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    double integral = x.front(), worst = 0.0;
    for (std::size_t k = 1; k < t.rows(); ++k) {
      integral += 0.5 * (xd[k] + xd[k - 1]) * (time[k] - time[k - 1]);
      worst = std::max(worst, std::abs(integral - x[k]));
    }
    EXPECT_LT(worst, 0.1 * (*hi - *lo));
    if (t.Find("phase") >= 0) {
      // Labelled demonstrations: phases 1 reach, 2 wipe, 3 retract in this order, and the
      // wiping phase presses hardest.
      const auto& phase = t.Column("phase");
      double sum[4] = {0, 0, 0, 0}, n[4] = {0, 0, 0, 0};
      for (std::size_t k = 0; k < t.rows(); ++k) {
        ASSERT_TRUE(phase[k] == 1 || phase[k] == 2 || phase[k] == 3) << "row " << k;
        if (k > 0) {
          ASSERT_GE(phase[k], phase[k - 1]) << "row " << k;
        }
        const int p = static_cast<int>(phase[k]);
        sum[p] += std::abs(f[k]);
        n[p] += 1;
      }
      ASSERT_GT(n[1] * n[2] * n[3], 0.0);
      EXPECT_GT(sum[2] / n[2], sum[1] / n[1]);
      EXPECT_GT(sum[2] / n[2], sum[3] / n[3]);
    }
  }
}

// One cheap identification per file (K-means, 2 states, regressors xd, x, 1) and its forward
// run as the haptic node runs it: the velocity only, the position integrated from the first
// recorded x. Asserted: what holds for every method today (the identification explains the
// force better than its standard deviation, the forward run stays finite). The forward error
// relative to the identification error is the bench's figure.
TEST(IdentRealRecordings, IdentifiedModelRunsForward) {
  for (const auto& path : Recordings()) {
    SCOPED_TRACE(path.filename().string());
    const CsvTable t = ReadCsvFile(path.string());
    IdentifyConfig ic;
    ic.method = "kmeans";
    ic.states = 2;
    ic.regression.regressors = {"xd", "x", "1"};
    const Regression reg = BuildRegression(t, ic.regression);
    Model m = Identify(reg, ic);
    ASSERT_EQ(m.num_states(), 2);
    EXPECT_TRUE(std::isfinite(m.mean_abs_error));
    EXPECT_LT(m.mean_abs_error, StdDev(t.Column("f")));
    m.initial_position = reg.position[0];
    SimulationInput in;
    in.t = reg.t;
    in.velocity = reg.velocity;
    const SimulationResult r = Simulate(m, in);
    ASSERT_EQ(r.force.size(), reg.y.size());
    EXPECT_TRUE(r.force.allFinite());
    EXPECT_TRUE(r.position.allFinite());
    // The integrated position stays within the recording's range (±10 % of it): the recorded
    // velocity is the position's.
    const double lo = reg.position.minCoeff(), hi = reg.position.maxCoeff();
    EXPECT_GT(r.position.minCoeff(), lo - 0.1 * (hi - lo));
    EXPECT_LT(r.position.maxCoeff(), hi + 0.1 * (hi - lo));
    const double forward = (r.force - reg.y).array().abs().mean();
    EXPECT_TRUE(std::isfinite(forward));
  }
}

}  // namespace
}  // namespace hvt::identification

namespace hvt::identification {
namespace {

// The criterion on recordings we did not make: for every method at 2 and 3 states the
// model run forward as the haptic node runs it (the recorded velocity integrated from the first
// position) reproduces the recorded force within 3× the identification's own mean |e|
// (identification_forward_bench prints the figures; docs/measurements/identification-forward.md).
TEST(IdentRealRecordings, ForwardRunWithinThreeTimesTheIdentificationErrorForEveryMethod) {
  for (const auto& path : Recordings()) {
    const CsvTable t = ReadCsvFile(path.string());
    for (const char* method : {"kmeans", "wkm", "ssimp"}) {
      for (int states : {2, 3}) {
        SCOPED_TRACE(path.filename().string() + " " + method + " " + std::to_string(states));
        IdentifyConfig ic;
        ic.method = method;
        ic.states = states;
        ic.regression.regressors = {"xd", "x", "1"};
        ic.wkm.neighbors = 0;  // from the data, as skillid
        const Regression reg = BuildRegression(t, ic.regression);
        Model m = Identify(reg, ic);
        m.initial_position = reg.position[0];
        SimulationInput in;
        in.t = reg.t;
        in.velocity = reg.velocity;
        const double forward = (Simulate(m, in).force - reg.y).array().abs().mean();
        EXPECT_LE(forward, 3.0 * m.mean_abs_error) << "identification " << m.mean_abs_error;
      }
    }
  }
}

}  // namespace
}  // namespace hvt::identification
