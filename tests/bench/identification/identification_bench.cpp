// Benchmark of the identification methods on a BD-MTS sized trial (n = 14 000 samples at 1 kHz,
// regressors xdd, xd, x, 1, four switching impedances; thesis §3.5.1).
//   identification_bench [--json FILE] [--threads N]
// Prints a table and writes JSON with wkm_14000_s (c = 1000, s = 4, 50 restarts),
// ssimp_14000_s (s = 4, 100 iterations, one start), kmeans_14000_s (s = 4, 20 restarts),
// and peak_rss_mb. Wall times are the best of 3 runs.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>

#include "bench_common.hpp"
#include "hvt/identification/identify.hpp"

namespace {

using namespace hvt::identification;

// Four phases (free space, approach, drilling A, drilling B) with a smooth position profile and
// a small hand tremor so that every local dataset excites all regressors.
CsvTable MakeDrillingTrial(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.5);
  const double dt = 1e-3;
  const double theta[4][4] = {// m, d, k, f0 (positive, Table 3.4-like magnitudes)
                              {1.9, 20.0, 449.1, -33.5},
                              {17.8, 3528.3, 154.5, -13.1},
                              {1.2, 251.5, 31.3, 32.3},
                              {0.5, 108.1, 72.1, 26.1}};
  CsvTable t;
  t.source = "bench";
  t.header = {"t", "xdd", "xd", "x", "f"};
  t.columns.assign(5, {});
  for (int k = 0; k < n; ++k) {
    const double tt = k * dt;
    const double frac = static_cast<double>(k) / n;
    const int phase = frac < 0.093 ? 0 : (frac < 0.58 ? 1 : (frac < 0.64 ? 2 : 3));
    // Base motion: approach at 4 cm/s, then slow feed; tremor 1 mm at 1.3 Hz and 0.3 mm at 7 Hz.
    const double w1 = 2 * M_PI * 1.3, w2 = 2 * M_PI * 7.0;
    const double base_v = phase == 0 ? 0.04 : 0.004;
    double x = 0.07 + base_v * tt + 1e-3 * std::sin(w1 * tt) + 3e-4 * std::sin(w2 * tt);
    double v = base_v + 1e-3 * w1 * std::cos(w1 * tt) + 3e-4 * w2 * std::cos(w2 * tt);
    double a = -1e-3 * w1 * w1 * std::sin(w1 * tt) - 3e-4 * w2 * w2 * std::sin(w2 * tt);
    const double* th = theta[phase];
    const double f = th[0] * a + th[1] * v + th[2] * x + th[3] + noise(rng);
    t.columns[0].push_back(tt);
    t.columns[1].push_back(a);
    t.columns[2].push_back(v);
    t.columns[3].push_back(x);
    t.columns[4].push_back(f);
  }
  return t;
}

template <typename F>
double BestOf(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--threads" && i + 1 < argc) {
      hvt::bench::TakeThreads(argv, i);
    } else {
      std::cerr << "usage: identification_bench [--json FILE] [--threads N]\n";
      return 2;
    }
  }
  const int n = 14000;
  const CsvTable table = MakeDrillingTrial(n, 42);
  RegressionConfig rc;
  rc.regressors = {"xdd", "xd", "x", "1"};
  const Regression reg = BuildRegression(table, rc);

  IdentifyConfig wkm;
  wkm.method = "wkm";
  wkm.states = 4;
  wkm.regression = rc;
  wkm.wkm.neighbors = 1000;
  wkm.wkm.restarts = 50;
  wkm.wkm.seed = 1;
  Model wkm_model;
  const double t_wkm = BestOf(3, [&] { wkm_model = Identify(reg, wkm); });

  WkmConfig local_cfg = wkm.wkm;
  LocalModels local;
  const double t_local = BestOf(3, [&] { local = BuildLocalModels(reg, local_cfg); });
  WkmConfig time_cfg = wkm.wkm;
  time_cfg.neighborhood = Neighborhood::kTimeWindow;
  const double t_local_time = BestOf(3, [&] { local = BuildLocalModels(reg, time_cfg); });

  IdentifyConfig ss;
  ss.method = "ssimp";
  ss.states = 4;
  ss.regression = rc;
  ss.ssimp.max_iterations = 100;
  ss.ssimp.tolerance = 0.0;  // exactly 100 iterations
  ss.ssimp.restarts = 1;
  Model ss_model;
  const double t_ss = BestOf(3, [&] { ss_model = Identify(reg, ss); });

  IdentifyConfig km;
  km.method = "kmeans";
  km.states = 4;
  km.regression = rc;
  km.kmeans.restarts = 20;
  Model km_model;
  const double t_km = BestOf(3, [&] { km_model = Identify(reg, km); });

  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif

  std::printf("identification benchmark, n = %d, regressors xdd,xd,x,1, s = 4, %d threads, %s\n", n,
              threads, CpuModel().c_str());
  std::printf(
      "  wkm   (c = 1000, 50 restarts)      %8.3f s  (local models knn %.3f s, time %.3f s;"
      " restarts at minimum %d/50)\n",
      t_wkm, t_local, t_local_time, wkm_model.details.value("restarts_at_minimum", 0));
  std::printf("  ssimp (100 iterations, 1 start)    %8.3f s  (loglik %.1f)\n", t_ss,
              ss_model.loglik);
  std::printf("  kmeans (20 restarts)               %8.3f s\n", t_km);
  std::printf("  peak RSS                           %8.1f MB\n", rss_mb);
  std::printf("  wkm mean |e| %.3f N, ssimp mean |e| %.3f N\n", wkm_model.mean_abs_error,
              ss_model.mean_abs_error);

  if (!json_path.empty()) {
    nlohmann::ordered_json j;
    j["wkm_14000_s"] = t_wkm;
    j["ssimp_14000_s"] = t_ss;
    j["kmeans_14000_s"] = t_km;
    j["wkm_local_models_knn_s"] = t_local;
    j["wkm_local_models_time_window_s"] = t_local_time;
    j["wkm_restarts_at_minimum"] = wkm_model.details.value("restarts_at_minimum", 0);
    j["wkm_mean_abs_error_N"] = wkm_model.mean_abs_error;
    j["ssimp_mean_abs_error_N"] = ss_model.mean_abs_error;
    j["peak_rss_mb"] = rss_mb;
    j["threads"] = threads;
    j["hardware_concurrency"] = std::thread::hardware_concurrency();
    j["cpu"] = CpuModel();
    if (!hvt::bench::WriteJson(j, json_path)) return 2;
  }
  return 0;
}
