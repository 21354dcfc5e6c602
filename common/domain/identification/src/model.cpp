#include "hvt/identification/model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "hvt/core/input_file.hpp"
#include "hvt/identification/simulate.hpp"

namespace hvt::identification {
namespace {

using core::InputError;
constexpr const char* kFormat = "hvt.skill_model/1";

double Coef(const std::vector<std::string>& names, const Eigen::VectorXd& theta, const char* name,
            bool* present) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      *present = true;
      return theta[static_cast<Eigen::Index>(i)];
    }
  }
  *present = false;
  return 0.0;
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

// White-noise level of a sampled signal from its second differences, robust to the signal's
// own motion and to a few outliers: for white noise var(Δ²v) = 6σ², and the MAD's 1.4826
// turns a median of |·| into a standard deviation.
double NoiseSigma(const Eigen::VectorXd& v) {
  if (v.size() < 3) return 0.0;
  std::vector<double> d(static_cast<std::size_t>(v.size() - 2));
  for (Eigen::Index k = 1; k + 1 < v.size(); ++k) {
    d[static_cast<std::size_t>(k - 1)] = std::abs(v[k + 1] - 2.0 * v[k] + v[k - 1]);
  }
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return 1.4826 * *mid / std::sqrt(6.0);
}

// Would a condition (armed as in StateTracker) fire inside the segment's samples [from, to] of
// `signal`? Then the signal cannot tell the segment's state from its own motion: the replay
// would leave the state early, or chatter across the threshold.
int FiresInside(const SwitchCondition& c, const Eigen::VectorXd& signal, int from, int to) {
  if (to <= from) return 0;
  double lo = signal[from], hi = signal[from];
  int fired = 0;
  for (int i = from + 1; i <= to; ++i) {
    const bool armed =
        c.rising ? lo <= c.threshold - c.hysteresis : hi >= c.threshold + c.hysteresis;
    if (armed && Crosses(c, signal[i - 1], signal[i])) {
      ++fired;
      lo = hi = signal[i];  // as if re-entered
    }
    lo = std::min(lo, signal[i]);
    hi = std::max(hi, signal[i]);
  }
  return fired;
}

// FiresInside over every visit of `state` (a later boundary's threshold may lie inside an
// earlier visit's motion: a wipe's approach bounced up through the height the retraction left
// at), each visit but its last `span` samples (where it may leave for this very condition).
int FiresInsideState(const SwitchCondition& c, const Eigen::VectorXd& signal,
                     const std::vector<Segment>& segments, int state, int span) {
  int fired = 0;
  for (const Segment& sg : segments) {
    if (sg.state == state) fired += FiresInside(c, signal, sg.start, sg.end - span);
  }
  return fired;
}

}  // namespace

int PhaseGrid::Cell(double x, double v) const noexcept {
  // The row/column whose inner edges lie below the value (outside the range: the edge cell).
  auto index = [](const double* e, double value) {
    if (std::isnan(value)) return 0;
    return static_cast<int>(std::upper_bound(e + 1, e + kSize, value) - (e + 1));
  };
  return index(x_edges, x) * kSize + index(v_edges, v);
}

int PhaseGrid::Near(const std::vector<int>& cells, int cell) const noexcept {
  if (cells.size() != static_cast<std::size_t>(kSize * kSize) || cell < 0) return 0;
  const int i = cell / kSize, j = cell % kSize;
  int n = 0;
  for (int a = std::max(0, i - 1); a <= std::min(kSize - 1, i + 1); ++a) {
    for (int b = std::max(0, j - 1); b <= std::min(kSize - 1, j + 1); ++b) {
      n += cells[static_cast<std::size_t>(a * kSize + b)];
    }
  }
  return n;
}

int PhaseGrid::NearX(const std::vector<int>& cells, int cell, int rows) const noexcept {
  if (cells.size() != static_cast<std::size_t>(kSize * kSize) || cell < 0) return 0;
  const int i = cell / kSize;
  int n = 0;
  for (int a = std::max(0, i - rows); a <= std::min(kSize - 1, i + rows); ++a) {
    for (int b = 0; b < kSize; ++b) n += cells[static_cast<std::size_t>(a * kSize + b)];
  }
  return n;
}

double Model::Predict(int state, const double* x) const {
  const Eigen::VectorXd& th = states[static_cast<std::size_t>(state)].theta;
  double f = 0.0;
  for (Eigen::Index i = 0; i < th.size(); ++i) f += th[i] * x[i];
  return f;
}

void JudgeStability(const std::vector<std::string>& regressors, StateModel* state) {
  bool has_m = false, has_d = false, has_k = false;
  const double m = Coef(regressors, state->theta, kAcceleration, &has_m);
  const double d = Coef(regressors, state->theta, kVelocity, &has_d);
  const double k = Coef(regressors, state->theta, kPosition, &has_k);
  // Highest present power of s decides the degree of m s² + d s + k (3.63).
  std::string why;
  if (has_m && m != 0.0) {
    state->stable = m > 0.0 && d > 0.0 && k > 0.0;
    why = "G(s) = 1/(" + Num(m) + " s^2 + " + Num(d) + " s + " + Num(k) + ")";
  } else if (has_d && d != 0.0) {
    state->stable = d > 0.0 && k > 0.0;
    why = "G(s) = 1/(" + Num(d) + " s + " + Num(k) + ")";
  } else if (has_k && k != 0.0) {
    state->stable = k > 0.0;
    why = "G(s) = 1/" + Num(k);
  } else {
    state->stable = false;
    why = "no dynamic coefficient (xdd, xd, x) in the model";
  }
  state->passive = (has_m || has_d || has_k) && m >= 0.0 && d >= 0.0 && k >= 0.0;
  state->note = why + (state->stable ? ": stable" : ": not stable") +
                (state->passive ? ", passive (m, d, k >= 0)" : ", not passive");
}

std::vector<Segment> ToSegments(const std::vector<int>& labels) {
  std::vector<Segment> segs;
  for (std::size_t k = 0; k < labels.size(); ++k) {
    if (segs.empty() || segs.back().state != labels[k]) {
      segs.push_back({static_cast<int>(k), static_cast<int>(k), labels[k]});
    } else {
      segs.back().end = static_cast<int>(k);
    }
  }
  return segs;
}

std::vector<int> FromSegments(const std::vector<Segment>& segments, int n) {
  std::vector<int> labels(static_cast<std::size_t>(std::max(n, 0)), 0);
  int next = 0;
  for (const Segment& s : segments) {
    if (s.start != next || s.end < s.start || s.end >= n) {
      throw InputError("segments: segment [" + std::to_string(s.start) + ", " +
                       std::to_string(s.end) + "] does not continue at sample " +
                       std::to_string(next) + " within 0.." + std::to_string(n - 1));
    }
    for (int k = s.start; k <= s.end; ++k) labels[static_cast<std::size_t>(k)] = s.state;
    next = s.end + 1;
  }
  if (next != n)
    throw InputError("segments: cover " + std::to_string(next) + " of " + std::to_string(n) +
                     " samples");
  return labels;
}

std::vector<int> OrderByFirstAppearance(const std::vector<int>& labels, int s) {
  std::vector<int> perm(static_cast<std::size_t>(s), -1);
  int next = 0;
  for (int l : labels) {
    if (l >= 0 && l < s && perm[static_cast<std::size_t>(l)] < 0) {
      perm[static_cast<std::size_t>(l)] = next++;
    }
  }
  for (auto& p : perm) {
    if (p < 0) p = next++;
  }
  return perm;
}

std::vector<StateModel> FitStates(const Regression& reg, const std::vector<int>& labels, int s) {
  const Eigen::Index p = reg.cols();
  std::vector<std::vector<Eigen::Index>> members(static_cast<std::size_t>(s));
  for (std::size_t k = 0; k < labels.size(); ++k) {
    members[static_cast<std::size_t>(labels[k])].push_back(static_cast<Eigen::Index>(k));
  }
  std::vector<StateModel> states(static_cast<std::size_t>(s));
  for (int i = 0; i < s; ++i) {
    const auto& idx = members[static_cast<std::size_t>(i)];
    const auto ni = static_cast<Eigen::Index>(idx.size());
    if (ni < p) {
      throw InputError(reg.source + ": cluster " + std::to_string(i) + " has only " +
                       std::to_string(ni) + " samples for " + std::to_string(p) +
                       " regressors; use fewer --states");
    }
    Eigen::MatrixXd xi(ni, p);
    Eigen::VectorXd yi(ni);
    for (Eigen::Index r = 0; r < ni; ++r) {
      xi.row(r) = reg.X.row(idx[static_cast<std::size_t>(r)]);
      yi[r] = reg.y[idx[static_cast<std::size_t>(r)]];
    }
    StateModel& st = states[static_cast<std::size_t>(i)];
    st.theta = SolveLeastSquares(xi, yi, reg.names,
                                 reg.source + ": cluster " + std::to_string(i) + " (first row " +
                                     std::to_string(idx.front() + 1) + ")");
    const double sse = (yi - xi * st.theta).squaredNorm();
    st.sigma2 = sse / static_cast<double>(std::max<Eigen::Index>(1, ni - p));
    st.n_samples = static_cast<int>(ni);
  }
  return states;
}

bool EveryStateFittable(const std::vector<int>& labels, int s, int p) {
  std::vector<int> count(static_cast<std::size_t>(s), 0);
  for (int l : labels) ++count[static_cast<std::size_t>(l)];
  return std::all_of(count.begin(), count.end(), [&](int c) { return c >= p; });
}

namespace {

// Dissolves the segments shorter than `min_length` samples into a neighbour: the one whose state
// fits the segment's samples better (r2 = squared residual of every state on every sample); runs
// of one state are then merged by ToSegments. A segment is kept if dissolving it would
// leave its state with fewer than p samples. Returns true if a segment was dissolved.
bool DissolveShortSegments(std::vector<Segment>* segs, const Eigen::MatrixXd& r2, int min_length,
                           int s, int p) {
  std::vector<int> count(static_cast<std::size_t>(s), 0);
  for (const Segment& g : *segs) count[static_cast<std::size_t>(g.state)] += g.end - g.start + 1;
  bool dissolved = false;
  for (std::size_t g = 0; g < segs->size() && segs->size() > 1;) {
    Segment& seg = (*segs)[g];
    const int len = seg.end - seg.start + 1;
    if (len >= min_length || count[static_cast<std::size_t>(seg.state)] - len < p) {
      ++g;
      continue;
    }
    auto cost = [&](std::size_t h) { return r2.block(seg.start, (*segs)[h].state, len, 1).sum(); };
    const bool to_left = g > 0 && (g + 1 == segs->size() || cost(g - 1) <= cost(g + 1));
    const int into = (*segs)[to_left ? g - 1 : g + 1].state;
    count[static_cast<std::size_t>(seg.state)] -= len;
    count[static_cast<std::size_t>(into)] += len;
    seg.state = into;
    // Runs of one state are one segment (the neighbours may now be the same state).
    *segs = ToSegments(FromSegments(*segs, segs->back().end + 1));
    dissolved = true;
    g = 0;  // lengths changed: scan again from the start
  }
  return dissolved;
}

}  // namespace

std::vector<int> RefineBoundaries(const Regression& reg, std::vector<int> labels, int s,
                                  int max_rounds, std::vector<StateModel>* states, int min_length) {
  const Eigen::Index n = reg.rows();
  *states = FitStates(reg, labels, s);
  Eigen::VectorXd ra(n), rb(n);
  for (int round = 0; round < max_rounds; ++round) {
    std::vector<Segment> segs = ToSegments(labels);
    if (segs.size() < 2) break;
    // Residuals² of every state on every sample.
    Eigen::MatrixXd r2(n, s);
    for (int i = 0; i < s; ++i) {
      r2.col(i) = (reg.y - reg.X * (*states)[static_cast<std::size_t>(i)].theta).array().square();
    }
    bool moved = false;
    for (std::size_t g = 1; g < segs.size(); ++g) {
      Segment& a = segs[g - 1];
      Segment& b = segs[g];
      // Boundary k = first sample of b, k in [a.start + 1, b.end]; cost(k) = Σ_{a.start..k−1}
      // r_a² + Σ_{k..b.end} r_b². Only the samples a.start..b.end matter.
      double right = 0.0;
      for (int k = a.start + 1; k <= b.end; ++k) right += r2(k, b.state);
      double left = r2(a.start, a.state);
      int best_k = a.start + 1;
      double best = left + right;
      for (int k = a.start + 2; k <= b.end; ++k) {
        left += r2(k - 1, a.state);
        right -= r2(k - 1, b.state);
        const double c = left + right;
        // Ties go to the boundary closest to the current one.
        if (c < best - 1e-12 * std::abs(best) ||
            (std::abs(c - best) <= 1e-12 * std::abs(best) &&
             std::abs(k - b.start) < std::abs(best_k - b.start))) {
          best = c;
          best_k = k;
        }
      }
      if (best_k != b.start) {
        moved = true;
        a.end = best_k - 1;
        b.start = best_k;
      }
    }
    if (DissolveShortSegments(&segs, r2, min_length, s, static_cast<int>(reg.cols()))) {
      moved = true;
    }
    if (!moved) break;
    std::vector<int> next = FromSegments(segs, static_cast<int>(n));
    try {
      *states = FitStates(reg, next, s);
    } catch (const core::InputError&) {
      *states = FitStates(reg, labels, s);
      break;
    }
    labels = std::move(next);
  }
  return labels;
}

int MinSegment(int min_segment, const RegressionConfig& config, const Regression& reg) {
  if (min_segment > 0) return min_segment;
  if (reg.t.size() < 2) return std::max(1, config.derivative.half_window);
  std::vector<double> dt(static_cast<std::size_t>(reg.t.size() - 1));
  for (Eigen::Index k = 1; k < reg.t.size(); ++k) {
    dt[static_cast<std::size_t>(k - 1)] = reg.t[k] - reg.t[k - 1];
  }
  auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  constexpr double kShortestPhase = 2.5e-3;  // [s]
  return *mid > 0.0 ? std::max(2, static_cast<int>(std::lround(kShortestPhase / *mid))) : 2;
}

double MeanAbsError(const Model& model, const Regression& reg, const std::vector<int>& labels) {
  const Eigen::Index n = reg.rows();
  if (n == 0) return 0.0;
  double sum = 0.0;
  Eigen::VectorXd row(reg.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    row = reg.X.row(k).transpose();
    sum += std::abs(reg.y[k] - model.Predict(labels[static_cast<std::size_t>(k)], row.data()));
  }
  return sum / static_cast<double>(n);
}

namespace {

// The states renumbered by their first appearance (perm[old] = new), and the HMM's
// transition matrix and initial distribution with them (empty for the clustering methods).
void PermuteStates(const std::vector<int>& perm, std::vector<StateModel> states,
                   const Eigen::MatrixXd& transition, const Eigen::VectorXd& initial_distribution,
                   Model* m) {
  const int s = static_cast<int>(states.size());
  m->states.resize(static_cast<std::size_t>(s));
  for (int i = 0; i < s; ++i) {
    m->states[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])] =
        std::move(states[static_cast<std::size_t>(i)]);
  }
  if (transition.size() > 0) {
    m->transition.resize(s, s);
    m->initial_distribution.resize(s);
    for (int i = 0; i < s; ++i) {
      m->initial_distribution[perm[static_cast<std::size_t>(i)]] = initial_distribution[i];
      for (int j = 0; j < s; ++j) {
        m->transition(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(j)]) =
            transition(i, j);
      }
    }
  }
}

std::vector<int> Relabel(const std::vector<int>& perm, const std::vector<int>& labels) {
  std::vector<int> out(labels.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = perm[static_cast<std::size_t>(labels[k])];
  return out;
}

// Validity regions: where each state's regressors lay (the constant is unbounded). A state
// never labelled has none, and then no state has one. Returns true if the regions were dropped.
[[nodiscard]] bool SetValidityRegions(const Regression& reg, const std::vector<int>& fit,
                                      Model* m) {
  const Eigen::Index p = reg.cols();
  for (auto& st : m->states) {
    st.region_lo = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::infinity());
    st.region_hi = Eigen::VectorXd::Constant(p, -std::numeric_limits<double>::infinity());
  }
  for (Eigen::Index k = 0; k < reg.rows(); ++k) {
    auto& st = m->states[static_cast<std::size_t>(fit[static_cast<std::size_t>(k)])];
    for (Eigen::Index c = 0; c < p; ++c) {
      st.region_lo[c] = std::min(st.region_lo[c], reg.X(k, c));
      st.region_hi[c] = std::max(st.region_hi[c], reg.X(k, c));
    }
  }
  const int ic = reg.ConstantIndex();
  for (auto& st : m->states) {
    if (ic >= 0) {  // unbounded: lo > hi
      st.region_lo[ic] = 1.0;
      st.region_hi[ic] = -1.0;
    }
    if (st.n_samples == 0) {  // never labelled: no region, never chosen by one
      st.region_lo.resize(0);
      st.region_hi.resize(0);
    }
  }
  bool any_region_missing = false;
  for (const auto& st : m->states) any_region_missing |= !st.has_region();
  if (any_region_missing) {
    for (auto& st : m->states) {
      st.region_lo.resize(0);
      st.region_hi.resize(0);
    }
  }
  return any_region_missing;
}

// The kSize + 1 quantiles of a signal (its grid edges).
void QuantileEdges(const Eigen::VectorXd& signal, double* edges) {
  std::vector<double> sorted(signal.data(), signal.data() + signal.size());
  std::sort(sorted.begin(), sorted.end());
  for (int q = 0; q <= PhaseGrid::kSize; ++q) {
    const auto at = static_cast<std::size_t>(
        std::llround(static_cast<double>(q) / PhaseGrid::kSize * (sorted.size() - 1)));
    edges[q] = sorted[at];
  }
}

// The phase plane (x, ẋ): which state was seen where.
void FillPhaseGrid(const Regression& reg, const std::vector<int>& fit, Model* m) {
  const bool v = reg.velocity.size() == reg.rows();
  m->grid.valid = true;
  QuantileEdges(reg.position, m->grid.x_edges);
  if (v) {
    QuantileEdges(reg.velocity, m->grid.v_edges);
  } else {
    std::fill(std::begin(m->grid.v_edges), std::end(m->grid.v_edges), 0.0);
  }
  for (auto& st : m->states) st.cells.assign(PhaseGrid::kSize * PhaseGrid::kSize, 0);
  for (Eigen::Index k = 0; k < reg.rows(); ++k) {
    auto& st = m->states[static_cast<std::size_t>(fit[static_cast<std::size_t>(k)])];
    ++st.cells[static_cast<std::size_t>(m->grid.Cell(reg.position[k], v ? reg.velocity[k] : 0.0))];
  }
}

// What the model may command as a trainer: its recording's force plus a margin, its force
// rate and its acceleration.
void SetLimits(const Regression& reg, Model* m) {
  double sigma_max = 0.0;
  for (const auto& st : m->states) sigma_max = std::max(sigma_max, std::sqrt(st.sigma2));
  m->limits.recorded_max_abs_force_N = reg.rows() > 0 ? reg.y.cwiseAbs().maxCoeff() : 0.0;
  m->limits.force_N = m->limits.recorded_max_abs_force_N + 3.0 * sigma_max;
  if (reg.t.size() != reg.rows()) return;
  for (Eigen::Index k = 1; k < reg.rows(); ++k) {
    const double dt = reg.t[k] - reg.t[k - 1];
    if (!(dt > 0.0)) continue;
    m->limits.force_rate_N_s =
        std::max(m->limits.force_rate_N_s, std::abs(reg.y[k] - reg.y[k - 1]) / dt);
    if (reg.velocity.size() == reg.rows()) {
      m->limits.accel_mps2 =
          std::max(m->limits.accel_mps2, std::abs(reg.velocity[k] - reg.velocity[k - 1]) / dt);
    }
  }
}

// The position threshold between segments a and b (b starts at k), its hysteresis h_x and its
// direction, from the motion across the boundary over `span` samples on each side.
void SetPositionThreshold(const Regression& reg, const Segment& a, const Segment& b, int span,
                          double h_x, SwitchCondition* c) {
  const int k = b.start;
  c->threshold = 0.5 * (reg.position[k - 1] + reg.position[k]);
  c->hysteresis = h_x;
  // The direction is the motion across the boundary, not where the segment began: a
  // contact entered at the wall and left at the wall has its entry and exit at the same
  // height, and only the motion there says whether the tool was going in or coming out.
  // If x did not move, the mean velocity at the boundary decides.
  const double step =
      reg.position[std::min(b.end, k - 1 + span)] - reg.position[std::max(a.start, k - span)];
  c->rising = step != 0.0 ? step > 0.0 : c->velocity >= 0.0;
  // But where the two segments lie on opposite sides of the threshold on average, that
  // decides: a replay crosses from the one side to the other, while the motion right at
  // the boundary may be a bounce the replay does not repeat (a trainer's drill touching
  // the bone moved back 0.6 mm/s at the switch; "falling" there left the model in free
  // space for the whole replayed trial — found by the Chain test).
  const double mean_a = reg.position.segment(a.start, k - a.start).mean();
  const double mean_b = reg.position.segment(k, b.end - k + 1).mean();
  constexpr double kApart = 1e-9;  // [m] rounding, not a side
  const double da = mean_a - c->threshold, db = mean_b - c->threshold;
  if (std::abs(da) > kApart && std::abs(db) > kApart && (da < 0.0) != (db < 0.0)) {
    c->rising = db > 0.0;
  }
}

// The velocity instead of the position `c` at the boundary k leaving a: how often it fires
// inside a's visits (INT_MAX without a recorded velocity).
int VelocityAlternative(const Regression& reg, const std::vector<Segment>& segments,
                        const Segment& a, int k, int span, double h_v, SwitchCondition* v) {
  if (reg.velocity.size() != reg.rows()) return std::numeric_limits<int>::max();
  v->variable = "velocity";
  v->threshold = v->velocity;
  v->hysteresis = h_v;
  // The velocity is the differentiator's (smooth): its own step at the boundary is its
  // direction there (over a window it may already have turned, as at a bounce).
  v->rising = reg.velocity[k] >= reg.velocity[k - 1];
  return FiresInsideState(*v, reg.velocity, segments, a.state, span);
}

// The time in the state instead: how often it fires inside a's other visits (every longer one
// fires early; INT_MAX without a time column).
int TimeAlternative(const Regression& reg, const std::vector<Segment>& segments, const Segment& a,
                    int k, SwitchCondition* tc) {
  if (reg.t.size() != reg.rows()) return std::numeric_limits<int>::max();
  tc->variable = "time";
  tc->rising = true;
  tc->hysteresis = 0.0;
  tc->threshold = reg.t[k] - reg.t[a.start];
  int t_inside = 0;
  for (const Segment& sg : segments) {
    if (sg.state == a.state && sg.start != a.start &&
        reg.t[sg.end] - reg.t[sg.start] > tc->threshold) {
      ++t_inside;
    }
  }
  return t_inside;
}

// A threshold the state's own motion crosses inside its visits (a wipe entered and left
// inside its own band) cannot tell the state from its motion: the replay would leave it
// early or chatter. Then velocity, or the time in the state (which fires inside every
// longer visit), if that one fires nowhere inside the visits. Returns the switching note.
std::string SwitchOffInsideThreshold(const Regression& reg, const std::vector<Segment>& segments,
                                     const Segment& a, const Segment& b, int span, double h_v,
                                     int inside, SwitchCondition* c) {
  const int k = b.start;
  const bool has_velocity = reg.velocity.size() == reg.rows();
  std::string why = "state " + std::to_string(a.state) + " -> " + std::to_string(b.state) +
                    " at t = " + Num(reg.t.size() == reg.rows() ? reg.t[k] : k) + ": position " +
                    Num(c->threshold) + " m lies inside state " + std::to_string(a.state) +
                    "'s own motion (fires " + std::to_string(inside) + "x inside its visits); ";
  SwitchCondition v = *c;
  const int v_inside = VelocityAlternative(reg, segments, a, k, span, h_v, &v);
  SwitchCondition tc = *c;
  const int t_inside = TimeAlternative(reg, segments, a, k, &tc);
  // Another variable only where it tells the state from its motion (fires nowhere inside
  // its visits); else the position stays (the thesis's), and the replay's phase-plane
  // fallback (StateTracker) takes it back where a visit's own motion fired it.
  if (v_inside == 0) {
    *c = v;
    why += "switching on velocity (" + Num(c->threshold) + " m/s, " +
           (c->rising ? "rising" : "falling") + ", fires " + std::to_string(v_inside) + "x)";
  } else if (t_inside == 0) {
    *c = tc;
    why += "switching on the time in the state (" + Num(c->threshold) + " s, fires " +
           std::to_string(t_inside) + "x; velocity " +
           (has_velocity ? std::to_string(v_inside) + "x" : std::string("not recorded")) + ")";
  } else {
    why += "kept: velocity fires " +
           (has_velocity ? std::to_string(v_inside) + "x" : std::string("(not recorded)")) +
           ", time in the state " + std::to_string(t_inside) + "x";
  }
  return why;
}

// The switching condition at the boundary between consecutive segments a and b; a note on
// m->switching_notes where the position could not tell a's state from its motion.
SwitchCondition BoundaryCondition(const Regression& reg, const RegressionConfig& config,
                                  const Segment& a, const Segment& b, double h_x, double h_v,
                                  Model* m) {
  const bool has_velocity = reg.velocity.size() == reg.rows();
  const int k = b.start;
  SwitchCondition c;
  c.to_state = b.state;
  c.count = 1;
  c.force = 0.5 * (reg.y[k - 1] + reg.y[k]);
  if (has_velocity) c.velocity = 0.5 * (reg.velocity[k - 1] + reg.velocity[k]);
  if (!m->has_position) {
    c.variable = "none";
    return c;
  }
  // x after − x before, over up to `half_window` samples on each side (noise would flip the
  // sign of a single step at low speed) but at most half of each adjacent segment (a short
  // segment's far end may already be on the way back).
  const int span = std::max(
      1, std::min({config.derivative.half_window, (k - a.start) / 2, (b.end - k + 1) / 2}));
  SetPositionThreshold(reg, a, b, span, h_x, &c);
  const int inside = FiresInsideState(c, reg.position, m->segments, a.state, span);
  if (inside > 0) {
    m->switching_notes.push_back(
        SwitchOffInsideThreshold(reg, m->segments, a, b, span, h_v, inside, &c));
  }
  return c;
}

// Repeated boundaries (a wall touched again and again) are one condition, their mean —
// but only where they are at the same place: a state left for the same target at 21.5 mm
// and again at 43.1 mm deep averaged to 32.3 mm, where the trial never switched, and the
// forward run stayed in the wrong state for a third of the trial (found by the Chain test).
void MergeCondition(const SwitchCondition& c, std::vector<SwitchCondition>* list) {
  constexpr double kSamePlace = 2e-3;  // [m]
  auto it = std::find_if(list->begin(), list->end(), [&](const SwitchCondition& e) {
    return e.to_state == c.to_state && e.rising == c.rising && e.variable == c.variable &&
           (c.variable != "position" || std::abs(e.threshold - c.threshold) <= kSamePlace);
  });
  if (it == list->end()) {
    list->push_back(c);
  } else {  // running mean over repeated boundaries
    const double w = 1.0 / (it->count + 1);
    it->threshold += w * (c.threshold - it->threshold);
    it->velocity += w * (c.velocity - it->velocity);
    it->force += w * (c.force - it->force);
    ++it->count;
  }
}

double LogLikelihood(const Model& m, const Regression& reg, const std::vector<int>& fit) {
  double ll = 0.0;
  Eigen::VectorXd row(reg.cols());
  for (Eigen::Index k = 0; k < reg.rows(); ++k) {
    const int l = fit[static_cast<std::size_t>(k)];
    row = reg.X.row(k).transpose();
    const double e = reg.y[k] - m.Predict(l, row.data());
    const double s2 = std::max(m.states[static_cast<std::size_t>(l)].sigma2, 1e-300);
    ll += -0.5 * std::log(2.0 * M_PI * s2) - 0.5 * e * e / s2;
  }
  return ll;
}

}  // namespace

Model AssembleModel(const Regression& reg, const std::string& method,
                    std::vector<StateModel> states, const std::vector<int>& fit_labels,
                    const std::vector<int>& segment_labels, const RegressionConfig& config,
                    Eigen::MatrixXd transition, Eigen::VectorXd initial_distribution) {
  const int s = static_cast<int>(states.size());
  const std::vector<int> perm = OrderByFirstAppearance(segment_labels, s);
  Model m;
  m.method = method;
  m.output = config.output_column;
  m.regressors = reg.names;
  m.derivative = config.derivative;
  PermuteStates(perm, std::move(states), transition, initial_distribution, &m);
  const std::vector<int> fit = Relabel(perm, fit_labels);
  const std::vector<int> seg = Relabel(perm, segment_labels);
  for (auto& st : m.states) {
    st.n_samples = 0;
    st.switch_to.clear();
    JudgeStability(m.regressors, &st);
  }
  for (int l : fit) ++m.states[static_cast<std::size_t>(l)].n_samples;
  m.segments = ToSegments(seg);
  m.initial_state = seg.empty() ? 0 : seg.front();
  m.has_position = reg.position.size() == reg.rows() && reg.rows() > 0;
  m.initial_position = m.has_position ? reg.position[0] : 0.0;

  const bool any_region_missing = SetValidityRegions(reg, fit, &m);
  if (m.has_position && !any_region_missing) FillPhaseGrid(reg, fit, &m);
  SetLimits(reg, &m);
  const bool has_velocity = reg.velocity.size() == reg.rows();
  const double h_x = m.has_position ? 3.0 * NoiseSigma(reg.position) : 0.0;
  const double h_v = has_velocity ? 3.0 * NoiseSigma(reg.velocity) : 0.0;
  // Switching conditions from the boundaries between consecutive segments.
  for (std::size_t g = 1; g < m.segments.size(); ++g) {
    const Segment& a = m.segments[g - 1];
    const SwitchCondition c = BoundaryCondition(reg, config, a, m.segments[g], h_x, h_v, &m);
    MergeCondition(c, &m.states[static_cast<std::size_t>(a.state)].switch_to);
  }
  m.mean_abs_error = MeanAbsError(m, reg, fit);
  m.loglik = LogLikelihood(m, reg, fit);
  return m;
}

namespace {

Json StateToJson(const std::vector<std::string>& regressors, const StateModel& st) {
  Json s;
  Json theta = Json::object();
  for (std::size_t i = 0; i < regressors.size(); ++i) {
    theta[regressors[i]] = st.theta[static_cast<Eigen::Index>(i)];
  }
  s["theta"] = theta;
  s["sigma2"] = st.sigma2;
  s["n_samples"] = st.n_samples;
  s["stable"] = st.stable;
  s["passive"] = st.passive;
  s["note"] = st.note;
  Json sw = Json::array();
  for (const auto& c : st.switch_to) {
    sw.push_back({{"state", c.to_state},
                  {"variable", c.variable},
                  {"threshold", c.threshold},
                  {"direction", c.rising ? "rising" : "falling"},
                  {"hysteresis", c.hysteresis},
                  {"velocity", c.velocity},
                  {"force", c.force},
                  {"count", c.count}});
  }
  s["switch_to"] = sw;
  if (st.has_region()) {
    Json region = Json::object();
    for (std::size_t i = 0; i < regressors.size(); ++i) {
      const auto c = static_cast<Eigen::Index>(i);
      if (st.region_hi[c] >= st.region_lo[c]) {
        region[regressors[i]] = {st.region_lo[c], st.region_hi[c]};
      }
    }
    s["region"] = region;
  }
  if (!st.cells.empty()) s["cells"] = st.cells;
  return s;
}

}  // namespace

Json ToJson(const Model& m) {
  Json j;
  j["format"] = kFormat;
  j["method"] = m.method;
  j["output"] = m.output;
  j["regressors"] = m.regressors;
  Json states = Json::array();
  for (const auto& st : m.states) states.push_back(StateToJson(m.regressors, st));
  j["states"] = states;
  j["initial_state"] = m.initial_state;
  j["has_position"] = m.has_position;
  j["initial_position"] = m.initial_position;
  if (m.transition.size() > 0) {
    Json a = Json::array();
    for (Eigen::Index i = 0; i < m.transition.rows(); ++i) {
      Json row = Json::array();
      for (Eigen::Index k = 0; k < m.transition.cols(); ++k) row.push_back(m.transition(i, k));
      a.push_back(row);
    }
    j["transition_matrix"] = a;
    j["initial_distribution"] =
        std::vector<double>(m.initial_distribution.data(),
                            m.initial_distribution.data() + m.initial_distribution.size());
  }
  Json segs = Json::array();
  for (const auto& s : m.segments) {
    segs.push_back({{"start", s.start}, {"end", s.end}, {"state", s.state}});
  }
  j["segments"] = segs;
  j["mean_abs_error"] = m.mean_abs_error;
  j["loglik"] = m.loglik;
  j["derivative"] = {{"half_window", m.derivative.half_window}};
  j["limits"] = {{"recorded_max_abs_force_N", m.limits.recorded_max_abs_force_N},
                 {"force_N", m.limits.force_N},
                 {"force_rate_N_s", m.limits.force_rate_N_s},
                 {"accel_mps2", m.limits.accel_mps2}};
  if (!m.switching_notes.empty()) j["switching_notes"] = m.switching_notes;
  if (m.grid.valid) {
    j["phase_grid"] = {
        {"size", PhaseGrid::kSize},
        {"x_edges", std::vector<double>(std::begin(m.grid.x_edges), std::end(m.grid.x_edges))},
        {"xd_edges", std::vector<double>(std::begin(m.grid.v_edges), std::end(m.grid.v_edges))}};
  }
  j["details"] = m.details;
  return j;
}

namespace {

const Json& Field(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(where + ": missing field '" + key + "'");
  }
  return j.at(key);
}
double Number(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_number()) throw InputError(where + ": field '" + key + "' must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(where + ": field '" + key + "' is not finite");
  return d;
}
int Integer(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_number_integer()) throw InputError(where + ": field '" + key + "' must be an integer");
  return v.get<int>();
}
bool Bool(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_boolean()) throw InputError(where + ": field '" + key + "' must be true or false");
  return v.get<bool>();
}
std::string String(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_string()) throw InputError(where + ": field '" + key + "' must be a string");
  return v.get<std::string>();
}

// Every top-level key is one the format knows, and the format is this one.
void CheckFormat(const Json& j, const std::string& source) {
  static const char* kKeys[] = {"format",
                                "method",
                                "output",
                                "regressors",
                                "states",
                                "initial_state",
                                "has_position",
                                "initial_position",
                                "transition_matrix",
                                "initial_distribution",
                                "segments",
                                "mean_abs_error",
                                "loglik",
                                "derivative",
                                "limits",
                                "switching_notes",
                                "phase_grid",
                                "details"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(std::begin(kKeys), std::end(kKeys), it.key()) == std::end(kKeys)) {
      throw InputError(source + ": unknown field '" + it.key() + "'");
    }
  }
  if (String(j, "format", source) != kFormat) {
    throw InputError(source + ": field 'format' must be \"" + std::string(kFormat) + "\"");
  }
}

std::vector<std::string> RegressorsFromJson(const Json& j, const std::string& source) {
  const Json& regs = Field(j, "regressors", source);
  if (!regs.is_array() || regs.empty() || regs.size() > kMaxRegressors) {
    throw InputError(source + ": field 'regressors' must be an array of 1.." +
                     std::to_string(kMaxRegressors) + " names");
  }
  std::vector<std::string> out;
  for (const auto& r : regs) {
    if (!r.is_string()) throw InputError(source + ": field 'regressors' must hold strings");
    out.push_back(r.get<std::string>());
  }
  return out;
}

SwitchCondition SwitchFromJson(const Json& js, int s, const std::string& w2) {
  SwitchCondition cond;
  cond.to_state = Integer(js, "state", w2);
  if (cond.to_state < 0 || cond.to_state >= s) {
    throw InputError(w2 + ": field 'state' must be in 0.." + std::to_string(s - 1));
  }
  cond.variable = String(js, "variable", w2);
  if (cond.variable != "position" && cond.variable != "velocity" && cond.variable != "time" &&
      cond.variable != "none") {
    throw InputError(w2 +
                     ": field 'variable' must be \"position\", \"velocity\", \"time\" or "
                     "\"none\"");
  }
  cond.threshold = Number(js, "threshold", w2);
  const std::string dir = String(js, "direction", w2);
  if (dir != "rising" && dir != "falling") {
    throw InputError(w2 + ": field 'direction' must be \"rising\" or \"falling\"");
  }
  cond.rising = dir == "rising";
  cond.velocity = Number(js, "velocity", w2);
  cond.force = Number(js, "force", w2);
  cond.count = Integer(js, "count", w2);
  if (js.contains("hysteresis")) {
    cond.hysteresis = Number(js, "hysteresis", w2);
    if (cond.hysteresis < 0.0) throw InputError(w2 + ": field 'hysteresis' must be >= 0");
  }
  return cond;
}

void CellsFromJson(const Json& cells, const std::string& where, StateModel* st) {
  const std::size_t want = PhaseGrid::kSize * PhaseGrid::kSize;
  if (!cells.is_array() || cells.size() != want) {
    throw InputError(where + ": field 'cells' must be an array of " + std::to_string(want) +
                     " counts");
  }
  for (const auto& c : cells) {
    if (!c.is_number_integer() || c.get<long long>() < 0 || c.get<long long>() > 1e9) {
      throw InputError(where + ": field 'cells' must hold counts >= 0");
    }
    st->cells.push_back(c.get<int>());
  }
}

void RegionFromJson(const Json& region, const std::vector<std::string>& regressors,
                    const std::string& where, StateModel* st) {
  if (!region.is_object()) throw InputError(where + ": field 'region' must be an object");
  const auto p = static_cast<Eigen::Index>(regressors.size());
  st->region_lo = Eigen::VectorXd::Constant(p, 1.0);  // lo > hi: unbounded
  st->region_hi = Eigen::VectorXd::Constant(p, -1.0);
  for (auto it = region.begin(); it != region.end(); ++it) {
    const auto r = std::find(regressors.begin(), regressors.end(), it.key());
    const std::string w2 = where + ".region." + it.key();
    if (r == regressors.end()) throw InputError(w2 + ": not a regressor of the model");
    const Json& b = it.value();
    if (!b.is_array() || b.size() != 2 || !b[0].is_number() || !b[1].is_number() ||
        !(b[0].get<double>() <= b[1].get<double>()) || !std::isfinite(b[0].get<double>()) ||
        !std::isfinite(b[1].get<double>())) {
      throw InputError(w2 + ": must be [lo, hi] with finite lo <= hi");
    }
    const auto c = static_cast<Eigen::Index>(r - regressors.begin());
    st->region_lo[c] = b[0].get<double>();
    st->region_hi[c] = b[1].get<double>();
  }
}

// states[i] of a model with s states and these regressors.
StateModel StateFromJson(const Json& js, const std::vector<std::string>& regressors, int s,
                         const std::string& where) {
  StateModel st;
  const Json& theta = Field(js, "theta", where);
  if (!theta.is_object()) throw InputError(where + ": field 'theta' must be an object");
  st.theta.resize(static_cast<Eigen::Index>(regressors.size()));
  for (std::size_t r = 0; r < regressors.size(); ++r) {
    st.theta[static_cast<Eigen::Index>(r)] = Number(theta, regressors[r].c_str(), where + ".theta");
  }
  if (theta.size() != regressors.size()) {
    throw InputError(where + ": field 'theta' has keys that are not regressors");
  }
  st.sigma2 = Number(js, "sigma2", where);
  st.n_samples = Integer(js, "n_samples", where);
  st.stable = Bool(js, "stable", where);
  st.passive = Bool(js, "passive", where);
  if (js.contains("note") && js["note"].is_string()) st.note = js["note"].get<std::string>();
  const Json& sw = Field(js, "switch_to", where);
  if (!sw.is_array()) throw InputError(where + ": field 'switch_to' must be an array");
  for (std::size_t c = 0; c < sw.size(); ++c) {
    st.switch_to.push_back(
        SwitchFromJson(sw[c], s, where + ".switch_to[" + std::to_string(c) + "]"));
  }
  if (js.contains("cells")) CellsFromJson(js["cells"], where, &st);
  if (js.contains("region")) RegionFromJson(js["region"], regressors, where, &st);
  return st;
}

// The HMM's transition matrix and initial distribution (SS-Imp models only), s x s and s.
void TransitionFromJson(const Json& j, int s, const std::string& source, Model* m) {
  const Json& a = j["transition_matrix"];
  if (!a.is_array() || static_cast<int>(a.size()) != s) {
    throw InputError(source + ": field 'transition_matrix' must be " + std::to_string(s) + "x" +
                     std::to_string(s));
  }
  m->transition.resize(s, s);
  for (int r = 0; r < s; ++r) {
    const Json& row = a[static_cast<std::size_t>(r)];
    if (!row.is_array() || static_cast<int>(row.size()) != s) {
      throw InputError(source + ": field 'transition_matrix' row " + std::to_string(r) +
                       " must have " + std::to_string(s) + " numbers");
    }
    for (int c = 0; c < s; ++c) {
      if (!row[static_cast<std::size_t>(c)].is_number()) {
        throw InputError(source + ": field 'transition_matrix' must hold numbers");
      }
      m->transition(r, c) = row[static_cast<std::size_t>(c)].get<double>();
    }
  }
  const Json& pi = Field(j, "initial_distribution", source);
  if (!pi.is_array() || static_cast<int>(pi.size()) != s) {
    throw InputError(source + ": field 'initial_distribution' must have " + std::to_string(s) +
                     " numbers");
  }
  m->initial_distribution.resize(s);
  for (int r = 0; r < s; ++r) {
    if (!pi[static_cast<std::size_t>(r)].is_number()) {
      throw InputError(source + ": field 'initial_distribution' must hold numbers");
    }
    m->initial_distribution[r] = pi[static_cast<std::size_t>(r)].get<double>();
  }
}

std::vector<Segment> SegmentsFromJson(const Json& j, int s, const std::string& source) {
  const Json& segs = Field(j, "segments", source);
  if (!segs.is_array()) throw InputError(source + ": field 'segments' must be an array");
  std::vector<Segment> out;
  for (std::size_t g = 0; g < segs.size(); ++g) {
    const std::string where = source + ": segments[" + std::to_string(g) + "]";
    Segment sg{Integer(segs[g], "start", where), Integer(segs[g], "end", where),
               Integer(segs[g], "state", where)};
    if (sg.state < 0 || sg.state >= s || sg.end < sg.start ||
        (g > 0 && sg.start != out.back().end + 1) || (g == 0 && sg.start != 0)) {
      throw InputError(where + ": must continue the previous segment with a state in 0.." +
                       std::to_string(s - 1));
    }
    out.push_back(sg);
  }
  return out;
}

ModelLimits LimitsFromJson(const Json& l, const std::string& w) {
  ModelLimits out;
  out.recorded_max_abs_force_N = Number(l, "recorded_max_abs_force_N", w);
  out.force_N = Number(l, "force_N", w);
  out.force_rate_N_s = Number(l, "force_rate_N_s", w);
  out.accel_mps2 = Number(l, "accel_mps2", w);
  if (out.force_N < 0.0 || out.force_rate_N_s < 0.0 || out.accel_mps2 < 0.0) {
    throw InputError(w + ": limits must be >= 0 (0 = none)");
  }
  return out;
}

std::vector<std::string> NotesFromJson(const Json& n, const std::string& source) {
  if (!n.is_array()) throw InputError(source + ": field 'switching_notes' must be an array");
  std::vector<std::string> out;
  for (const auto& line : n) {
    if (!line.is_string()) throw InputError(source + ": field 'switching_notes' must hold strings");
    out.push_back(line.get<std::string>());
  }
  return out;
}

// One axis' kSize + 1 edges of the phase grid: finite and non-decreasing.
void EdgesFromJson(const Json& g, const char* key, const std::string& w, double* out) {
  const Json& r = Field(g, key, w);
  if (!r.is_array() || r.size() != PhaseGrid::kSize + 1) {
    throw InputError(w + "." + key + ": must hold " + std::to_string(PhaseGrid::kSize + 1) +
                     " numbers");
  }
  for (std::size_t q = 0; q < r.size(); ++q) {
    if (!r[q].is_number() || !std::isfinite(r[q].get<double>()) ||
        (q > 0 && r[q].get<double>() < out[q - 1])) {
      throw InputError(w + "." + key + ": must be finite and non-decreasing");
    }
    out[q] = r[q].get<double>();
  }
}

void PhaseGridFromJson(const Json& g, const std::string& source, Model* m) {
  const std::string w = source + ": phase_grid";
  if (Integer(g, "size", w) != PhaseGrid::kSize) {
    throw InputError(w + ": size must be " + std::to_string(PhaseGrid::kSize));
  }
  EdgesFromJson(g, "x_edges", w, m->grid.x_edges);
  EdgesFromJson(g, "xd_edges", w, m->grid.v_edges);
  m->grid.valid = true;
  for (const auto& st : m->states) {
    if (st.cells.empty()) throw InputError(source + ": a phase_grid needs 'cells' in every state");
  }
}

}  // namespace

Model FromJson(const Json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source + ": a model file must be a JSON object");
  CheckFormat(j, source);
  Model m;
  m.method = String(j, "method", source);
  m.output = String(j, "output", source);
  m.regressors = RegressorsFromJson(j, source);
  const Json& states = Field(j, "states", source);
  if (!states.is_array() || states.empty()) {
    throw InputError(source + ": field 'states' must be a non-empty array");
  }
  const int s = static_cast<int>(states.size());
  for (int i = 0; i < s; ++i) {
    m.states.push_back(StateFromJson(states[static_cast<std::size_t>(i)], m.regressors, s,
                                     source + ": states[" + std::to_string(i) + "]"));
  }
  m.initial_state = Integer(j, "initial_state", source);
  if (m.initial_state < 0 || m.initial_state >= s) {
    throw InputError(source + ": field 'initial_state' must be in 0.." + std::to_string(s - 1));
  }
  m.has_position = Bool(j, "has_position", source);
  m.initial_position = Number(j, "initial_position", source);
  if (j.contains("transition_matrix")) TransitionFromJson(j, s, source, &m);
  m.segments = SegmentsFromJson(j, s, source);
  m.mean_abs_error = Number(j, "mean_abs_error", source);
  m.loglik = Number(j, "loglik", source);
  if (j.contains("derivative")) {
    m.derivative.half_window = Integer(j["derivative"], "half_window", source + ": derivative");
    if (m.derivative.half_window < 1) {
      throw InputError(source + ": derivative.half_window must be >= 1");
    }
  }
  if (j.contains("limits")) m.limits = LimitsFromJson(j["limits"], source + ": limits");
  if (j.contains("switching_notes"))
    m.switching_notes = NotesFromJson(j["switching_notes"], source);
  if (j.contains("phase_grid")) PhaseGridFromJson(j["phase_grid"], source, &m);
  // A region must cover the same states as the model: all or none.
  int with_region = 0;
  for (const auto& st : m.states) with_region += st.has_region() ? 1 : 0;
  if (with_region != 0 && with_region != s) {
    throw InputError(source + ": every state or none must have a 'region'");
  }
  if (j.contains("details")) m.details = j["details"];
  return m;
}

void SaveModel(const Model& model, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot open file for writing");
  out << ToJson(model).dump(2) << '\n';
  if (!out) throw InputError(path + ": write failed");
}

Model ParseModelText(std::string_view text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON (" + core::Printable(e.what(), 200) + ")");
  }
  return FromJson(j, source);
}

Model LoadModel(const std::string& path) {
  return ParseModelText(core::ReadTextFile(path, "model file"), path);
}

}  // namespace hvt::identification
