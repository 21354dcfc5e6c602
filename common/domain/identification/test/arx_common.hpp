#pragma once
// Shared helpers for the switching ARX reproduction (thesis §3.3.5, Tables 3.1–3.3).
#include <algorithm>
#include <vector>

#include "generators.hpp"
#include "hvt/identification/identify.hpp"

namespace hvt::identification::testing {

inline constexpr double kArxTruth[3][2] = {{5.0, 2.0}, {-2.0, 0.0}, {1.0, 7.0}};
inline constexpr int kArxSeeds = 21;

inline Regression ArxRegression(const ArxData& d) {
  RegressionConfig rc;
  rc.regressors = {"x", "1"};
  return BuildRegression(d.table, rc);
}

/// Medians over seeds of [slope, offset] per state (states in time order = mode order).
struct ArxMedians {
  double value[3][2];
};

template <typename F>
ArxMedians MedianOverSeeds(F&& identify) {
  std::vector<double> v[3][2];
  for (int seed = 1; seed <= kArxSeeds; ++seed) {
    const ArxData d = MakeArx(static_cast<unsigned>(seed));
    const Model m = identify(ArxRegression(d));
    for (int i = 0; i < 3; ++i) {
      v[i][0].push_back(m.states[static_cast<std::size_t>(i)].theta[0]);
      v[i][1].push_back(m.states[static_cast<std::size_t>(i)].theta[1]);
    }
  }
  ArxMedians out{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) {
      auto& x = v[i][j];
      std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
      out.value[i][j] = x[x.size() / 2];
    }
  }
  return out;
}

}  // namespace hvt::identification::testing
