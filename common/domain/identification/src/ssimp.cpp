#include "hvt/identification/ssimp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hvt/identification/analysis.hpp"
#include "hvt/identification/internal/random.hpp"

namespace hvt::identification {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

double Predict(const Eigen::MatrixXd& theta, int i, const Regression& reg, Eigen::Index k) {
  double f = 0.0;
  for (Eigen::Index c = 0; c < reg.cols(); ++c) f += theta(i, c) * reg.X(k, c);
  return f;
}

}  // namespace

SsImpWorkspace::SsImpWorkspace(const Regression& reg, int s)
    : reg_(&reg),
      n_(static_cast<int>(reg.rows())),
      s_(s),
      p_(static_cast<int>(reg.cols())),
      width_(p_ * (p_ + 1) / 2 + p_ + 1) {
  HVT_DEMAND(s >= 1 && s <= 16, "ssimp workspace: 1..16 states");
  moments_.resize(n_, width_);
  for (int k = 0; k < n_; ++k) {
    double* m = moments_.row(k).data();
    int t = 0;
    for (int i = 0; i < p_; ++i) {
      for (int j = i; j < p_; ++j) m[t++] = reg.X(k, i) * reg.X(k, j);
    }
    for (int i = 0; i < p_; ++i) m[t++] = reg.X(k, i) * reg.y[k];
    m[t] = reg.y[k] * reg.y[k];
  }
  resid_.resize(n_, s_);
  emis_.resize(n_, s_);
  alpha_.resize(n_, s_);
  beta_.resize(n_, s_);
  gamma_.resize(n_, s_);
  xi_sum_.resize(s_, s_);
  stats_.resize(s_, width_);
  offset_.resize(n_);
  scale_.resize(n_);
}

double SsImpWorkspace::ForwardBackward(const HmmParams& hp) noexcept {
  Emissions(hp);
  const double loglik = Forward(hp);
  Backward(hp);
  Posteriors(hp);
  return loglik;
}

// Emissions (3.28), offset per sample by the largest log b so that none underflows.
void SsImpWorkspace::Emissions(const HmmParams& hp) noexcept {
  const int n = n_, s = s_;
  const Regression& reg = *reg_;
  double log_norm[16];
  double inv2s2[16];
  for (int i = 0; i < s; ++i) {
    log_norm[i] = -0.5 * (kLog2Pi + std::log(hp.sigma2[i]));
    inv2s2[i] = 0.5 / hp.sigma2[i];
  }
  for (int k = 0; k < n; ++k) {
    double mx = -std::numeric_limits<double>::infinity();
    double* lb = emis_.row(k).data();
    for (int i = 0; i < s; ++i) {
      const double e = reg.y[k] - Predict(hp.theta, i, reg, k);
      resid_(k, i) = e;
      lb[i] = log_norm[i] - e * e * inv2s2[i];
      mx = std::max(mx, lb[i]);
    }
    offset_[k] = mx;
    for (int i = 0; i < s; ++i) {
      const double z = lb[i] - mx;
      lb[i] = z < -700.0 ? 0.0 : std::exp(z);  // e^-700 ≈ 1e-304: skip libm's slow underflow path
    }
  }
}

// Forward (3.37–3.41).
double SsImpWorkspace::Forward(const HmmParams& hp) noexcept {
  const int n = n_, s = s_;
  const double* A = hp.transition.data();  // column-major: a_ij = A[i + j*s]
  // log P = Σ offset_k − Σ log c_k (3.44). Every c_k ≥ 1 (the scaled α sums to 1 and each
  // b̃ ≤ 1), so the c_k are multiplied in runs and their log taken once per run.
  double loglik = 0.0;
  double c_run = 1.0;
  for (int k = 0; k < n; ++k) {
    double* al = alpha_.row(k).data();
    const double* b = emis_.row(k).data();
    double sum = 0.0;
    if (k == 0) {
      for (int j = 0; j < s; ++j) {
        al[j] = hp.initial[j] * b[j];
        sum += al[j];
      }
    } else {
      const double* prev = alpha_.row(k - 1).data();
      for (int j = 0; j < s; ++j) {
        double acc = 0.0;
        for (int i = 0; i < s; ++i) acc += prev[i] * A[i + j * s];
        al[j] = acc * b[j];
        sum += al[j];
      }
    }
    if (!(sum > 0.0)) sum = std::numeric_limits<double>::min();  // impossible observation
    const double c = 1.0 / sum;
    scale_[k] = c;
    for (int j = 0; j < s; ++j) al[j] *= c;
    loglik += offset_[k];
    if (c > 1e100) {
      loglik -= std::log(c);
    } else {
      if (c_run > 1e100) {
        loglik -= std::log(c_run);
        c_run = 1.0;
      }
      c_run *= c;  // stays below 1e200
    }
  }
  loglik -= std::log(c_run);
  return loglik;
}

// Backward with the same scale factors (3.42).
void SsImpWorkspace::Backward(const HmmParams& hp) noexcept {
  const int n = n_, s = s_;
  const double* A = hp.transition.data();
  for (int i = 0; i < s; ++i) beta_(n - 1, i) = scale_[n - 1];
  for (int k = n - 2; k >= 0; --k) {
    const double* bn = emis_.row(k + 1).data();
    const double* betan = beta_.row(k + 1).data();
    double* be = beta_.row(k).data();
    for (int i = 0; i < s; ++i) {
      double acc = 0.0;
      for (int j = 0; j < s; ++j) acc += A[i + j * s] * bn[j] * betan[j];
      be[i] = acc * scale_[k];
    }
  }
}

// γ(i,k) = α̂β̂ / c(k) (normalised posteriors) and Σ_k ξ_ij(k).
void SsImpWorkspace::Posteriors(const HmmParams& hp) noexcept {
  const int n = n_, s = s_;
  const double* A = hp.transition.data();
  xi_sum_.setZero();
  for (int k = 0; k < n; ++k) {
    double* g = gamma_.row(k).data();
    const double* al = alpha_.row(k).data();
    const double* be = beta_.row(k).data();
    double sum = 0.0;
    for (int i = 0; i < s; ++i) {
      g[i] = al[i] * be[i];
      sum += g[i];
    }
    const double inv = sum > 0.0 ? 1.0 / sum : 0.0;
    for (int i = 0; i < s; ++i) g[i] *= inv;
    if (k + 1 < n) {
      const double* bn = emis_.row(k + 1).data();
      const double* betan = beta_.row(k + 1).data();
      for (int i = 0; i < s; ++i) {
        for (int j = 0; j < s; ++j) xi_sum_(i, j) += al[i] * A[i + j * s] * bn[j] * betan[j];
      }
    }
  }
}

void SsImpWorkspace::Reestimate(HmmParams* hp, double sigma2_floor) noexcept {
  const int n = n_, s = s_, p = p_, w = width_;
  // (3.31) π̄ and (3.32) ā_ij; structural zeros of A stay zero.
  for (int i = 0; i < s; ++i) hp->initial[i] = gamma_(0, i);
  for (int i = 0; i < s; ++i) {
    double row = 0.0;
    for (int j = 0; j < s; ++j) row += xi_sum_(i, j);
    if (row > 0.0) {
      for (int j = 0; j < s; ++j) hp->transition(i, j) = xi_sum_(i, j) / row;
    }
  }
  // (3.33)–(3.34): weighted sufficient statistics Σ_k γ_i(k)·[x xᵀ, x y, y²].
  stats_.setZero();
  for (int k = 0; k < n; ++k) {
    const double* m = moments_.row(k).data();
    const double* g = gamma_.row(k).data();
    for (int i = 0; i < s; ++i) {
      const double gi = g[i];
      if (gi == 0.0) continue;
      double* st = stats_.row(i).data();
      for (int t = 0; t < w; ++t) st[t] += gi * m[t];
    }
  }
  for (int i = 0; i < s; ++i) {
    NormalEquations ne(p);
    const double* st = stats_.row(i).data();
    int t = 0;
    for (int a = 0; a < p; ++a) {
      for (int b = a; b < p; ++b) ne.xtx(a, b) = ne.xtx(b, a) = st[t++];
    }
    for (int a = 0; a < p; ++a) ne.xty[a] = st[t++];
    ne.yty = st[t];
    double weight = 0.0;
    for (int k = 0; k < n; ++k) weight += gamma_(k, i);
    if (!(weight > 1e-9 * n)) continue;  // an unused state keeps its parameters
    const LsSolution sol = SolveNormalEquations(ne);
    if (!sol.ok) continue;
    for (int a = 0; a < p; ++a) hp->theta(i, a) = sol.theta[a];
    hp->sigma2[i] = std::max(sol.sse / weight, sigma2_floor);
  }
}

double SsImpWorkspace::MaxMinimumError(const HmmParams& hp) noexcept {
  double worst = 0.0;
  for (int k = 0; k < n_; ++k) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < s_; ++i) {
      best = std::min(best, std::abs(reg_->y[k] - Predict(hp.theta, i, *reg_, k)));
    }
    worst = std::max(worst, best);
  }
  return worst;
}

std::vector<int> Viterbi(const Regression& reg, const HmmParams& hp) {
  const int n = static_cast<int>(reg.rows());
  const int s = hp.states();
  const double ninf = -std::numeric_limits<double>::infinity();
  auto safe_log = [&](double v) { return v > 0.0 ? std::log(v) : ninf; };
  Eigen::MatrixXd log_a(s, s);
  for (int i = 0; i < s; ++i) {
    for (int j = 0; j < s; ++j) log_a(i, j) = safe_log(hp.transition(i, j));
  }
  auto log_b = [&](int i, Eigen::Index k) {
    const double e = reg.y[k] - Predict(hp.theta, i, reg, k);
    return -0.5 * (kLog2Pi + std::log(hp.sigma2[i])) - 0.5 * e * e / hp.sigma2[i];
  };
  std::vector<double> phi(static_cast<std::size_t>(s)), next(static_cast<std::size_t>(s));
  std::vector<int> psi(static_cast<std::size_t>(n) * static_cast<std::size_t>(s), 0);
  for (int i = 0; i < s; ++i)
    phi[static_cast<std::size_t>(i)] = safe_log(hp.initial[i]) + log_b(i, 0);  // (3.47)
  for (int k = 1; k < n; ++k) {
    for (int j = 0; j < s; ++j) {
      double best = ninf;
      int arg = 0;
      for (int i = 0; i < s; ++i) {
        const double v = phi[static_cast<std::size_t>(i)] + log_a(i, j);
        if (v > best) {
          best = v;
          arg = i;
        }
      }
      next[static_cast<std::size_t>(j)] = best + log_b(j, k);  // (3.49)
      psi[static_cast<std::size_t>(k) * static_cast<std::size_t>(s) + static_cast<std::size_t>(j)] =
          arg;  // (3.50)
    }
    phi.swap(next);
  }
  std::vector<int> path(static_cast<std::size_t>(n));
  path.back() = static_cast<int>(std::max_element(phi.begin(), phi.end()) - phi.begin());  // (3.51)
  for (int k = n - 2; k >= 0; --k) {                                                       // (3.52)
    path[static_cast<std::size_t>(k)] =
        psi[static_cast<std::size_t>(k + 1) * static_cast<std::size_t>(s) +
            static_cast<std::size_t>(path[static_cast<std::size_t>(k + 1)])];
  }
  return path;
}

std::vector<int> MinimumErrorStates(const Regression& reg, const HmmParams& hp) {
  std::vector<int> out(static_cast<std::size_t>(reg.rows()));
  for (Eigen::Index k = 0; k < reg.rows(); ++k) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < hp.states(); ++i) {
      const double e = std::abs(reg.y[k] - Predict(hp.theta, i, reg, k));
      if (e < best) {
        best = e;
        out[static_cast<std::size_t>(k)] = i;
      }
    }
  }
  return out;
}

namespace {

// Random initialisation: s random contiguous segments, θ_i and σ_i² by LS on each.
HmmParams RandomInit(const Regression& reg, int s, Topology topo, double floor, internal::Rng rng) {
  const int n = static_cast<int>(reg.rows());
  const int p = static_cast<int>(reg.cols());
  std::vector<double> len(static_cast<std::size_t>(s));
  double total = 0.0;
  for (auto& l : len) {
    l = 0.3 + rng.Uniform();
    total += l;
  }
  HmmParams hp;
  hp.theta.resize(s, p);
  hp.sigma2.resize(s);
  hp.transition = Eigen::MatrixXd::Zero(s, s);
  hp.initial = Eigen::VectorXd::Zero(s);
  int start = 0;
  double acc = 0.0;
  for (int i = 0; i < s; ++i) {
    acc += len[static_cast<std::size_t>(i)];
    int end = i + 1 == s ? n : static_cast<int>(std::lround(acc / total * n));
    end = std::clamp(end, std::min(n, start + p + 1), n);
    NormalEquations ne(p);
    for (int k = start; k < end; ++k) {
      double x[kMaxRegressors];
      for (int c = 0; c < p; ++c) x[c] = reg.X(k, c);
      ne.Add(x, reg.y[k]);
    }
    LsSolution sol = SolveNormalEquations(ne);
    if (!sol.ok) {  // a degenerate segment: small ridge so that the start is still defined
      for (int c = 0; c < p; ++c) ne.xtx(c, c) += 1e-6 * (ne.xtx(c, c) + 1.0);
      sol = SolveNormalEquations(ne, 0.0);
    }
    for (int c = 0; c < p; ++c) hp.theta(i, c) = sol.ok ? sol.theta[c] : 0.0;
    const double cnt = std::max(1.0, ne.weight);
    hp.sigma2[i] = std::max(sol.ok ? sol.sse / cnt : ne.yty / cnt, floor);
    const double stay = 1.0 - 1.0 / std::max(2.0, cnt);
    if (topo == Topology::kLeftRight) {
      hp.transition(i, i) = i + 1 == s ? 1.0 : stay;
      if (i + 1 < s) hp.transition(i, i + 1) = 1.0 - stay;
    } else {
      for (int j = 0; j < s; ++j) hp.transition(i, j) = s == 1 ? 1.0 : (1.0 - stay) / (s - 1);
      hp.transition(i, i) = s == 1 ? 1.0 : stay;
    }
    start = std::min(end, n);
  }
  if (topo == Topology::kLeftRight) {
    hp.initial[0] = 1.0;
  } else {
    hp.initial.setConstant(1.0 / s);
  }
  return hp;
}

}  // namespace

SsImpFit FitSsImp(const Regression& reg, int s, const SsImpConfig& config,
                  const ProgressFn& progress) {
  const int n = static_cast<int>(reg.rows());
  const int p = static_cast<int>(reg.cols());
  if (s < 1 || s > 16)
    throw core::InputError("ssimp: --states must be in 1..16, got " + std::to_string(s));
  if (n < p * s) {
    throw core::InputError(reg.source + ": " + std::to_string(n) + " samples are fewer than " +
                           std::to_string(p) + " regressors x " + std::to_string(s) + " states");
  }
  if (config.restarts < 1) throw core::InputError("ssimp: --restarts must be >= 1");
  const double mean = reg.y.mean();
  const double var = std::max((reg.y.array() - mean).square().mean(), 1e-300);
  const double floor = config.sigma2_floor_relative * var;
  std::vector<SsImpFit> fits(static_cast<std::size_t>(config.restarts));
  int done = 0;
#pragma omp parallel
  {
    SsImpWorkspace ws(reg, s);
#pragma omp for schedule(dynamic, 1)
    for (int r = 0; r < config.restarts; ++r) {
      SsImpFit& f = fits[static_cast<std::size_t>(r)];
      f.params = RandomInit(reg, s, config.topology, floor, internal::Rng::Stream(config.seed, r));
      double ll = ws.ForwardBackward(f.params);
      int it = 0;
      for (; it < config.max_iterations; ++it) {
        ws.Reestimate(&f.params, floor);
        const double next = ws.ForwardBackward(f.params);
        const double change = next - ll;
        ll = next;
        if (config.stop_on_model_error && ws.MaxMinimumError(f.params) <= config.epsilon) {
          ++it;
          break;
        }
        if (config.tolerance > 0.0 && std::abs(change) <= config.tolerance * std::abs(ll)) {
          ++it;
          break;
        }
      }
      f.loglik = ll;
      f.iterations = it;
      f.met_epsilon = ws.MaxMinimumError(f.params) <= config.epsilon;
      if (progress) {
#pragma omp critical(ssimp_progress)
        progress("ssimp restarts", ++done, config.restarts);
      }
    }
  }
  std::size_t best = 0;
  auto better = [&](const SsImpFit& a, const SsImpFit& b) {
    if (config.stop_on_model_error && a.met_epsilon != b.met_epsilon) return a.met_epsilon;
    return a.loglik > b.loglik;
  };
  for (std::size_t r = 1; r < fits.size(); ++r) {
    if (better(fits[r], fits[best])) best = r;
  }
  SsImpFit out = fits[best];
  out.best_restart = static_cast<int>(best);
  for (const auto& f : fits) out.restart_logliks.push_back(f.loglik);
  return out;
}

Model IdentifySsImp(const Regression& reg, const RegressionConfig& rc, int s,
                    const SsImpConfig& config, const ProgressFn& progress) {
  const SsImpFit fit = FitSsImp(reg, s, config, progress);
  std::vector<int> fit_labels, seg_labels;
  int h = 1;
  if (config.switching == Switching::kViterbi) {
    fit_labels = Viterbi(reg, fit.params);
    seg_labels = fit_labels;
  } else {
    fit_labels = MinimumErrorStates(reg, fit.params);
    h = config.intensity_window == 0 ? AutoIntensityWindow(static_cast<int>(reg.rows()))
                                     : config.intensity_window;
    seg_labels = IntensityFilter(fit_labels, s, h);
  }
  std::vector<StateModel> states(static_cast<std::size_t>(s));
  for (int i = 0; i < s; ++i) {
    states[static_cast<std::size_t>(i)].theta = fit.params.theta.row(i).transpose();
    states[static_cast<std::size_t>(i)].sigma2 = fit.params.sigma2[i];
  }
  Model m = AssembleModel(reg, "ssimp", std::move(states), fit_labels, seg_labels, rc,
                          fit.params.transition, fit.params.initial);
  m.loglik = fit.loglik;
  m.details = {{"iterations", fit.iterations},
               {"restarts", config.restarts},
               {"best_restart", fit.best_restart},
               {"topology", config.topology == Topology::kLeftRight ? "left-right" : "ergodic"},
               {"switching", config.switching == Switching::kViterbi ? "viterbi" : "min-error"},
               {"met_epsilon", fit.met_epsilon},
               {"epsilon", config.epsilon},
               {"intensity_window", h},
               {"seed", config.seed}};
  return m;
}

}  // namespace hvt::identification
