#pragma once
// Test data generators: the switching ARX example of thesis §3.3.5 and simulated
// expert trials on the push-buttons of thesis §2.5 (Table 2.5).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hvt/identification/csv.hpp"

namespace hvt::identification::testing {

/// (3.56)–(3.58): n = 50, x uniform in [−4, 4], sorted; mode labels 0, 1, 2.
struct ArxData {
  CsvTable table;         // columns t (= sample index), x, f
  std::vector<int> mode;  // true mode per sample
};

inline ArxData MakeArx(unsigned seed, int n = 50, double sigma = 0.5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-4.0, 4.0);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (auto& v : x) v = ux(rng);
  std::sort(x.begin(), x.end());
  ArxData d;
  d.table.source = "arx";
  d.table.header = {"t", "x", "f"};
  d.table.columns.resize(3);
  for (int k = 0; k < n; ++k) {
    const double xv = x[static_cast<std::size_t>(k)];
    int m;
    double y;
    if (xv <= -1.0) {
      m = 0;
      y = 5.0 * xv + 2.0;
    } else if (xv < 2.0) {
      m = 1;
      y = -2.0 * xv;
    } else {
      m = 2;
      y = xv + 7.0;
    }
    d.table.columns[0].push_back(k);
    d.table.columns[1].push_back(xv);
    d.table.columns[2].push_back(y + noise(rng));
    d.mode.push_back(m);
  }
  return d;
}

/// Button law of thesis Table 2.5: layers with (k, d) starting at x = 0.04 and 0.07 m, free space
/// before; each layer's spring force continues from the previous layer's.
struct Button {
  double k1, d1, k2, d2;
  double x1 = 0.04, x2 = 0.07;
  double Force(double x, double v) const {
    if (x < x1) return 0.0;
    if (x < x2) return k1 * (x - x1) + d1 * v;
    return k1 * (x2 - x1) + k2 * (x - x2) + d2 * v;
  }
};
inline Button Button1() { return {500.0, 50.0, 1000.0, 100.0}; }
inline Button Button2() { return {1000.0, 100.0, 500.0, 50.0}; }

/// A simulated expert trial: pushed from x = 0 to 0.10 m in T ∈ [4.5, 6] s at a nominally
/// constant speed (a human's constant speed: ±15 % slow modulation at 0.6–1 Hz), sampled at
/// 1 kHz, with sensor noise on position (σ_x) and force (σ_f).
struct Trial {
  CsvTable table;  // t, x, f (measured)
  Eigen::VectorXd x_true, v_true, f_true;
  double duration_s = 0.0;
};

inline Trial MakeButtonTrial(const Button& b, unsigned seed, double sigma_x = 1e-5,
                             double sigma_f = 0.2) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double T = 4.5 + 1.5 * u01(rng);
  const double fm = 0.6 + 0.4 * u01(rng);
  const double phase = 2.0 * M_PI * u01(rng);
  const double dt = 1e-3;
  const int n = static_cast<int>(std::lround(T / dt)) + 1;
  // Shape s(t) = 1 + 0.15 sin(2π fm t + φ); scale so that x(T) = 0.10 m.
  Eigen::VectorXd shape(n), x(n);
  for (int k = 0; k < n; ++k) shape[k] = 1.0 + 0.15 * std::sin(2.0 * M_PI * fm * k * dt + phase);
  x[0] = 0.0;
  for (int k = 1; k < n; ++k) x[k] = x[k - 1] + 0.5 * (shape[k - 1] + shape[k]) * dt;
  const double scale = 0.10 / x[n - 1];
  Trial tr;
  tr.duration_s = T;
  tr.x_true = x * scale;
  tr.v_true = shape * scale;
  tr.f_true.resize(n);
  tr.table.source = "button";
  tr.table.header = {"t", "x", "f"};
  tr.table.columns.assign(3, {});
  for (int k = 0; k < n; ++k) {
    tr.f_true[k] = b.Force(tr.x_true[k], tr.v_true[k]);
    tr.table.columns[0].push_back(k * dt);
    tr.table.columns[1].push_back(tr.x_true[k] + sigma_x * n01(rng));
    tr.table.columns[2].push_back(tr.f_true[k] + sigma_f * n01(rng));
  }
  return tr;
}

}  // namespace hvt::identification::testing
