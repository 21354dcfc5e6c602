// Prints the thesis-vs-ours tables of common/domain/identification/README.md (markdown):
//   identification_tables
// ARX example (thesis §3.3.5, Tables 3.1–3.3): medians over seeds 1..21 of the generator in
// common/domain/identification/test/generators.hpp; push-button (Tables 3.6–3.7): simulated expert
// trials on button 1 (seeds 1..3), and the button-1 WKM model predicting button 2.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../../../common/domain/identification/test/generators.hpp"
#include "hvt/identification/identify.hpp"
#include "hvt/identification/simulate.hpp"

namespace {

using namespace hvt::identification;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void ArxRow(const char* name, const IdentifyConfig& ic) {
  std::vector<double> p[3][2];
  int border_wrong = 0;
  for (unsigned seed = 1; seed <= 21; ++seed) {
    const testing::ArxData d = testing::MakeArx(seed);
    const Regression r = BuildRegression(d.table, ic.regression);
    const Model m = Identify(r, ic);
    const std::vector<int> labels = FromSegments(m.segments, static_cast<int>(r.rows()));
    for (std::size_t k = 0; k < labels.size(); ++k) border_wrong += labels[k] != d.mode[k];
    for (int i = 0; i < 3; ++i) {
      p[i][0].push_back(m.states[static_cast<std::size_t>(i)].theta[0]);
      p[i][1].push_back(m.states[static_cast<std::size_t>(i)].theta[1]);
    }
  }
  std::printf("| %s |", name);
  for (int i = 0; i < 3; ++i) std::printf(" %.2fx%+.2f |", Median(p[i][0]), Median(p[i][1]));
  std::printf(" %.1f |\n", border_wrong / 21.0);
}

}  // namespace

int main() {
  std::printf("ARX example, n = 50, sigma = 0.5, medians over 21 seeds\n\n");
  std::printf(
      "| method | model 1 (5x+2) | model 2 (-2x) | model 3 (x+7) | misassigned points / trial |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf("| thesis K-means (Table 3.1) | 4.90x+1.77 | -0.85x-1.19 | 1.01x+6.96 | 2 |\n");
  std::printf("| thesis WKM c=10 (Table 3.2) | 4.94x+1.88 | -1.97x+0.02 | 1.01x+6.96 | 0 |\n");
  std::printf("| thesis SS-ARX (Table 3.3) | 4.94x+1.92 | -1.96x+0.04 | 1.05x+6.86 | 0 |\n");
  IdentifyConfig ic;
  ic.states = 3;
  ic.regression.regressors = {"x", "1"};
  ic.kmeans.intensity_window = ic.wkm.intensity_window = ic.ssimp.intensity_window = 1;
  ic.wkm.neighbors = 10;
  ic.method = "kmeans";
  ArxRow("ours K-means", ic);
  ic.method = "wkm";
  ic.wkm.refine_boundaries = false;
  ArxRow("ours WKM c=10, plain Step 3 (--no-refine)", ic);
  ic.wkm.refine_boundaries = true;
  ArxRow("ours WKM c=10 (default)", ic);
  ic.method = "ssimp";
  ArxRow("ours SS-ARX (left-right, Viterbi)", ic);

  std::printf(
      "\nPush-button, button 1, regressors xd, x, 1, 3 states (k [N/m], d [Ns/m], f0 [N], "
      "switch x [m])\n\n");
  std::printf(
      "| method / trial | free space k, d, f0 | layer 1 k, d, f0 | layer 2 k, d, f0 | "
      "sw12 | sw23 | mean abs e [N] | button 2 rms [N] |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::printf(
      "| scene law (thesis Table 2.5) | 0, 0, 0 | 500, 50, -20 | 1000, 100, -55 | 0.040 | 0.070 | "
      "noise 0.16 | noise 0.20 |\n");
  std::printf(
      "| thesis WKM (Table 3.6) | -32, 22, 0 | 498, 61, -20 | 1012, 121, -55 | 0.037 | "
      "0.070 | - | - |\n");
  std::printf(
      "| thesis SS-Imp (Table 3.7) | 189, -100, 2 | 406, 190, -18 | 979, 203, -53 | - | - "
      "| within 2.5 | - |\n");
  RegressionConfig rc;
  rc.regressors = {"xd", "x", "1"};
  rc.derivative.half_window = 50;
  for (const char* variant : {"wkm", "ssimp", "ssimp min-error"}) {
    const std::string method = std::string(variant).substr(0, std::string(variant).find(' '));
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const testing::Trial tr = testing::MakeButtonTrial(testing::Button1(), seed);
      IdentifyConfig c;
      c.method = method;
      if (std::string(variant) == "ssimp min-error") {  // the thesis' SS-Imp: (3.53)–(3.55)
        c.ssimp.switching = Switching::kMinimumError;
        c.ssimp.stop_on_model_error = true;
        c.ssimp.epsilon = 3.0;
      }
      c.states = 3;
      c.regression = rc;
      c.wkm.neighbors = 250;
      c.ssimp.restarts = 5;
      const Model m = Identify(BuildRegression(tr.table, rc), c);
      std::printf("| ours %s, trial %u (T = %.2f s) |", variant, seed, tr.duration_s);
      for (const auto& s : m.states) {
        std::printf(" %.0f, %.0f, %.1f |", s.theta[1], s.theta[0], s.theta[2]);
      }
      for (int i = 0; i < 2; ++i) {
        const auto& sw = m.states[static_cast<std::size_t>(i)].switch_to;
        std::printf(" %s |",
                    sw.empty() ? "-" : std::to_string(sw[0].threshold).substr(0, 6).c_str());
      }
      std::printf(" %.2f |", m.mean_abs_error);
      double rms = NAN;
      if (method == "wkm") {
        const Model m2 = ReorderStates(m, {0, 2, 1});
        const testing::Trial t2 = testing::MakeButtonTrial(testing::Button2(), seed + 100);
        const Regression r2 = BuildRegression(t2.table, rc);
        SimulationInput in;
        in.t = r2.t;
        in.velocity = r2.velocity;
        in.position = r2.position;
        const Eigen::VectorXd e = Simulate(m2, in).force - r2.y;
        rms = std::sqrt(e.squaredNorm() / static_cast<double>(e.size()));
      }
      if (std::isnan(rms)) {
        std::printf(" - |\n");
      } else {
        std::printf(" %.3f |\n", rms);
      }
    }
  }
  return 0;
}
