#include "hvt/evaluation/distance.hpp"

#include <cmath>
#include <limits>

#include "hvt/core/error.hpp"
#include "hvt/identification/csv.hpp"
#include "hvt/identification/ssimp.hpp"

namespace hvt::evaluation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Σ w_i g(D̄_i) over the usable features, weights renormalised over them.
template <class G>
double WeightedSum(const FeatureVector& p_t, const FeatureVector& p_s, const FeatureVector& w,
                   G g) {
  const FeatureVector d = NormalisedDistances(p_t, p_s);
  double wsum = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (std::isnan(d[i]) || !std::isfinite(w[i]) || w[i] <= 0) continue;
    wsum += w[i];
    sum += w[i] * g(d[i]);
  }
  return wsum > 0 ? sum / wsum : kNaN;
}

}  // namespace

FeatureVector NormalisedDistances(const FeatureVector& p_t, const FeatureVector& p_s) {
  FeatureVector d;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const bool usable =
        std::isfinite(p_t[i]) && std::isfinite(p_s[i]) && std::abs(p_t[i]) > kMinReference;
    d[i] = usable ? std::abs(p_t[i] - p_s[i]) / std::abs(p_t[i]) : kNaN;  // eq. 5.8
  }
  return d;
}

FeatureVector WeightsFromFirstTrials(const FeatureVector& p_t,
                                     const std::vector<FeatureVector>& first_trials) {
  if (first_trials.empty()) {
    throw core::InputError("weights (5.9): no first trials to derive them from");
  }
  FeatureVector mean{};
  std::array<int, 7> count{};
  for (const FeatureVector& p_s : first_trials) {
    const FeatureVector d = NormalisedDistances(p_t, p_s);
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (std::isnan(d[i])) continue;
      mean[i] += d[i];
      ++count[i];
    }
  }
  double total = 0.0;
  for (std::size_t i = 0; i < mean.size(); ++i) {
    mean[i] = count[i] > 0 ? mean[i] / count[i] : 0.0;
    total += mean[i];
  }
  if (!(total > 0)) {
    throw core::InputError(
        "weights (5.9): every normalised first-trial distance is zero or undefined");
  }
  FeatureVector w;
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = mean[i] / total;  // eq. 5.9
  return w;
}

double WeightedDistance(const FeatureVector& p_t, const FeatureVector& p_s,
                        const FeatureVector& w) {
  const double s = WeightedSum(p_t, p_s, w, [](double d) { return d * d; });
  return std::isnan(s) ? s : std::sqrt(s);  // eq. 5.10
}

double WeightedAbsDistance(const FeatureVector& p_t, const FeatureVector& p_s,
                           const FeatureVector& w) {
  return WeightedSum(p_t, p_s, w, [](double d) { return d; });  // eq. 5.11
}

std::vector<double> ModelParameterDistance(const identification::Model& t,
                                           const identification::Model& s) {
  if (t.num_states() != s.num_states()) {
    throw core::InputError("model distance (5.12): the trainer model has " +
                           std::to_string(t.num_states()) + " states, the student model " +
                           std::to_string(s.num_states()) + " (they must match)");
  }
  if (t.regressors != s.regressors) {
    throw core::InputError("model distance (5.12): the models have different regressors");
  }
  std::vector<int> cols;
  for (const char* name : {"xdd", "xd", "x"}) {
    for (std::size_t c = 0; c < t.regressors.size(); ++c) {
      if (t.regressors[c] == name) cols.push_back(static_cast<int>(c));
    }
  }
  std::vector<double> out;
  for (int j = 0; j < t.num_states(); ++j) {
    double sum = 0.0;
    for (int c : cols) {
      const double d = t.states[j].theta[c] - s.states[j].theta[c];
      sum += d * d;
    }
    out.push_back(std::sqrt(sum));  // eq. 5.12
  }
  return out;
}

identification::HmmParams ToHmm(const identification::Model& model) {
  const int s = model.num_states();
  if (s < 1) throw core::InputError("HMM distance: the model has no states");
  const int p = static_cast<int>(model.regressors.size());
  identification::HmmParams h;
  h.theta.resize(s, p);
  h.sigma2.resize(s);
  for (int i = 0; i < s; ++i) {
    for (int c = 0; c < p; ++c) h.theta(i, c) = model.states[i].theta[c];
    h.sigma2[i] = std::max(model.states[i].sigma2, 1e-12);
  }
  if (model.transition.rows() == s && model.transition.cols() == s &&
      model.initial_distribution.size() == s) {
    h.transition = model.transition;
    h.initial = model.initial_distribution;
    return h;
  }
  // No HMM in the model (WKM, K-means): a left-to-right chain from the mean dwell times.
  std::vector<double> samples(s, 0.0), runs(s, 0.0);
  for (const auto& seg : model.segments) {
    if (seg.state < 0 || seg.state >= s) continue;
    samples[seg.state] += seg.end - seg.start + 1;
    runs[seg.state] += 1;
  }
  h.transition = Eigen::MatrixXd::Zero(s, s);
  for (int i = 0; i < s; ++i) {
    const double dwell = runs[i] > 0 ? samples[i] / runs[i] : 1.0;
    const double stay = i + 1 < s ? 1.0 - 1.0 / std::max(dwell, 1.0) : 1.0;
    h.transition(i, i) = stay;
    if (i + 1 < s) h.transition(i, i + 1) = 1.0 - stay;
  }
  h.initial = Eigen::VectorXd::Zero(s);
  h.initial[std::clamp(model.initial_state, 0, s - 1)] = 1.0;
  return h;
}

double HmmDistance(const identification::Model& a, const identification::Model& b,
                   const identification::Regression& ob) {
  for (const auto* m : {&a, &b}) {
    if (m->regressors != ob.names) {
      throw core::InputError("HMM distance: the observations of '" + ob.source +
                             "' do not have the models' regressors");
    }
  }
  const double n = static_cast<double>(ob.rows());
  if (n < 1) throw core::InputError("HMM distance: no observations in '" + ob.source + "'");
  identification::SsImpWorkspace wa(ob, a.num_states());
  const double la = wa.ForwardBackward(ToHmm(a));
  identification::SsImpWorkspace wb(ob, b.num_states());
  const double lb = wb.ForwardBackward(ToHmm(b));
  return (la - lb) / n;  // eq. 5.1
}

double SymmetricHmmDistance(const identification::Model& t, const identification::Regression& ot,
                            const identification::Model& s, const identification::Regression& os) {
  return 0.5 * (HmmDistance(t, s, os) + HmmDistance(s, t, ot));  // eq. 5.2
}

identification::Regression TrialRegression(const std::vector<Sample>& samples, double from_s,
                                           double to_s,
                                           const identification::RegressionConfig& config) {
  identification::CsvTable table;
  table.source = "trial";
  table.header = {config.time_column, config.position_column, config.output_column};
  table.columns.assign(3, {});
  double last = -std::numeric_limits<double>::infinity();
  for (const Sample& s : samples) {
    if (s.t_s < from_s || s.t_s > to_s || s.t_s <= last) continue;
    if (!std::isfinite(s.t_s) || !std::isfinite(s.depth_m) || !std::isfinite(s.thrust_N)) continue;
    table.columns[0].push_back(s.t_s);
    table.columns[1].push_back(s.depth_m);
    table.columns[2].push_back(s.thrust_N);
    last = s.t_s;
  }
  return identification::BuildRegression(table, config);
}

}  // namespace hvt::evaluation
