#include "hvt/identification/kmeans.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hvt/identification/analysis.hpp"
#include "hvt/identification/internal/random.hpp"

namespace hvt::identification {
namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Run {
  std::vector<int> labels;
  RowMat centres;
  double cost = std::numeric_limits<double>::infinity();
  int iterations = 0;
};

double Dist2(const double* a, const double* b, Eigen::Index d) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < d; ++i) {
    const double e = a[i] - b[i];
    s += e * e;
  }
  return s;
}

Run OneStart(const RowMat& f, int s, int max_iter, internal::Rng rng) {
  const Eigen::Index n = f.rows(), d = f.cols();
  Run run;
  run.centres.resize(s, d);
  // k-means++ seeding: next centre drawn with probability ∝ D².
  std::vector<double> d2(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  Eigen::Index first = static_cast<Eigen::Index>(rng.Below(static_cast<uint64_t>(n)));
  run.centres.row(0) = f.row(first);
  for (int c = 1; c < s; ++c) {
    double total = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      d2[static_cast<std::size_t>(j)] =
          std::min(d2[static_cast<std::size_t>(j)],
                   Dist2(f.row(j).data(), run.centres.row(c - 1).data(), d));
      total += d2[static_cast<std::size_t>(j)];
    }
    Eigen::Index pick = n - 1;
    if (total > 0.0) {
      double u = rng.Uniform() * total;
      for (Eigen::Index j = 0; j < n; ++j) {
        u -= d2[static_cast<std::size_t>(j)];
        if (u < 0.0) {
          pick = j;
          break;
        }
      }
    } else {
      pick = static_cast<Eigen::Index>(rng.Below(static_cast<uint64_t>(n)));
    }
    run.centres.row(c) = f.row(pick);
  }
  run.labels.assign(static_cast<std::size_t>(n), -1);
  std::vector<double> best(static_cast<std::size_t>(n));
  Eigen::VectorXd count(s);
  for (int it = 0; it < max_iter; ++it) {
    bool changed = false;
    for (Eigen::Index j = 0; j < n; ++j) {
      int arg = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int c = 0; c < s; ++c) {
        const double dd = Dist2(f.row(j).data(), run.centres.row(c).data(), d);
        if (dd < bd) {
          bd = dd;
          arg = c;
        }
      }
      best[static_cast<std::size_t>(j)] = bd;
      if (run.labels[static_cast<std::size_t>(j)] != arg) {
        run.labels[static_cast<std::size_t>(j)] = arg;
        changed = true;
      }
    }
    run.iterations = it + 1;
    if (!changed && it > 0) break;
    // (3.2) centres are the cluster means; an empty cluster takes the farthest point.
    run.centres.setZero();
    count.setZero();
    for (Eigen::Index j = 0; j < n; ++j) {
      run.centres.row(run.labels[static_cast<std::size_t>(j)]) += f.row(j);
      count[run.labels[static_cast<std::size_t>(j)]] += 1.0;
    }
    for (int c = 0; c < s; ++c) {
      if (count[c] > 0.0) {
        run.centres.row(c) /= count[c];
      } else {
        const auto far = std::max_element(best.begin(), best.end()) - best.begin();
        run.centres.row(c) = f.row(far);
        best[static_cast<std::size_t>(far)] = 0.0;
      }
    }
  }
  run.cost = 0.0;
  for (double b : best) run.cost += b;
  return run;
}

}  // namespace

KMeansResult KMeans(const Eigen::MatrixXd& features, int s, const KMeansConfig& config) {
  const Eigen::Index n = features.rows();
  if (s < 1 || s > n) {
    throw core::InputError("k-means: number of states " + std::to_string(s) + " must be in 1.." +
                           std::to_string(n));
  }
  if (config.restarts < 1) throw core::InputError("k-means: restarts must be >= 1");
  RowMat f = features;
  if (config.standardize) {
    for (Eigen::Index c = 0; c < f.cols(); ++c) {
      const double mean = f.col(c).mean();
      const double sd = std::sqrt((f.col(c).array() - mean).square().mean());
      f.col(c) = (f.col(c).array() - mean) / (sd > 0.0 ? sd : 1.0);
    }
  }
  std::vector<Run> runs(static_cast<std::size_t>(config.restarts));
#pragma omp parallel for schedule(dynamic, 1)
  for (int r = 0; r < config.restarts; ++r) {
    runs[static_cast<std::size_t>(r)] =
        OneStart(f, s, std::max(1, config.max_iterations), internal::Rng::Stream(config.seed, r));
  }
  std::size_t best = 0;
  for (std::size_t r = 1; r < runs.size(); ++r) {
    if (runs[r].cost < runs[best].cost) best = r;
  }
  KMeansResult res;
  const double tol = 1e-9 * std::max(1.0, std::abs(runs[best].cost));
  for (const auto& r : runs) res.restarts_at_minimum += std::abs(r.cost - runs[best].cost) <= tol;
  res.labels = std::move(runs[best].labels);
  res.centres = runs[best].centres;
  res.cost = runs[best].cost;
  res.iterations = runs[best].iterations;
  return res;
}

Model IdentifyKMeans(const Regression& reg, const RegressionConfig& rc, int s,
                     const KMeansConfig& config, const ProgressFn& progress) {
  const int c1 = reg.ConstantIndex();
  const Eigen::Index d = reg.cols() - (c1 >= 0 ? 1 : 0) + 1;
  Eigen::MatrixXd f(reg.rows(), d);
  Eigen::Index col = 0;
  for (Eigen::Index c = 0; c < reg.cols(); ++c) {
    if (c != c1) f.col(col++) = reg.X.col(c);
  }
  f.col(col) = reg.y;
  if (progress) progress("kmeans", 0, 1);
  KMeansResult km = KMeans(f, s, config);
  if (progress) progress("kmeans", 1, 1);
  const int h = config.intensity_window == 0 ? AutoIntensityWindow(static_cast<int>(reg.rows()))
                                             : config.intensity_window;
  std::vector<int> seg = IntensityFilter(km.labels, s, h);
  std::vector<StateModel> states;
  std::vector<int> fit = km.labels;
  if (!EveryStateFittable(seg, s, static_cast<int>(reg.cols()))) {
    seg = km.labels;  // a state won no intensity window: keep the unfiltered labels
  }
  if (config.refine_boundaries) {
    seg = RefineBoundaries(reg, seg, s, config.refine_rounds, &states,
                           MinSegment(config.min_segment, rc, reg));
    fit = seg;
  } else {
    states = FitStates(reg, km.labels, s);
  }
  Model m = AssembleModel(reg, "kmeans", std::move(states), fit, seg, rc);
  m.details = {{"cost", km.cost},
               {"restarts", config.restarts},
               {"restarts_at_minimum", km.restarts_at_minimum},
               {"intensity_window", h},
               {"seed", config.seed}};
  return m;
}

}  // namespace hvt::identification
