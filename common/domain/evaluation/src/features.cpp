#include "hvt/evaluation/features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hvt/core/error.hpp"

namespace hvt::evaluation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Finite(const Sample& s) {
  return std::isfinite(s.t_s) && std::isfinite(s.thrust_N) && std::isfinite(s.feed_velocity_mps) &&
         std::isfinite(s.depth_m);
}

void Require(bool ok, const std::string& field, const std::string& accepted, double v) {
  if (!ok) {
    throw core::InputError("evaluation config: " + field + " = " + core::FormatNumber(v) +
                           "; accepted: " + accepted);
  }
}

// Time-weighted accumulator of one sample set.
struct Acc {
  double f = 0, v = 0, t = 0;
  void Add(double f_N, double v_mps, double dt) {
    f += f_N * dt;
    v += v_mps * dt;
    t += dt;
  }
  double MeanF() const { return t > 0 ? f / t : kNaN; }
  double MeanV() const { return t > 0 ? v / t : kNaN; }
};

}  // namespace

void Validate(const EvaluationConfig& c) {
  Require(std::isfinite(c.f_min_N) && c.f_min_N >= 0, "f_min_N", "finite, >= 0", c.f_min_N);
  Require(std::isfinite(c.f_max_N) && c.f_max_N > c.f_min_N, "f_max_N", "finite, > f_min_N",
          c.f_max_N);
  Require(std::isfinite(c.time_limit_s) && c.time_limit_s > 0, "time_limit_s", "finite, > 0",
          c.time_limit_s);
  Require(std::isfinite(c.skillful_percent) && c.skillful_percent >= 0 && c.skillful_percent <= 100,
          "skillful_percent", "[0, 100]", c.skillful_percent);
  Require(std::isfinite(c.max_sample_period_s) && c.max_sample_period_s > 0, "max_sample_period_s",
          "finite, > 0", c.max_sample_period_s);
}

TrialMetrics EvaluateTrial(std::vector<Sample> samples, const TrialMarks& marks,
                           const EvaluationConfig& config) {
  Validate(config);
  TrialMetrics m;
  Features& f = m.features;
  std::stable_sort(samples.begin(), samples.end(),
                   [](const Sample& a, const Sample& b) { return a.t_s < b.t_s; });
  std::vector<Sample> ok;
  ok.reserve(samples.size());
  bool lost = false;  // a skipped sample's lost_before passes to the next finite one
  for (const Sample& s : samples) {
    lost = lost || s.lost_before;
    if (Finite(s)) {
      ok.push_back(s);
      ok.back().lost_before = lost;
      lost = false;
    } else {
      ++f.non_finite;
    }
  }
  const auto drilling = [&](uint32_t st) {
    return std::find(config.drilling_states.begin(), config.drilling_states.end(), st) !=
           config.drilling_states.end();
  };

  // Evaluated duration [t0, t1].
  std::optional<double> t0 = marks.sim_start_s;
  if (!t0) {
    for (const Sample& s : ok) {
      if (s.scene_state != 0) {
        t0 = s.t_s;
        break;
      }
    }
  }
  f.T_simstart = t0 ? *t0 : kNaN;
  f.T_simstop = marks.sim_stop_s ? *marks.sim_stop_s : kNaN;
  f.T_drillstart = marks.drill_start_s ? *marks.drill_start_s : kNaN;
  if (!marks.drill_start_s) {
    for (const Sample& s : ok) {
      if (drilling(s.scene_state) && (!t0 || s.t_s >= *t0)) {
        f.T_drillstart = s.t_s;
        break;
      }
    }
  }
  m.overshoot = marks.overshoot;
  m.finished = marks.sim_stop_s.has_value();
  m.closed_by_time_limit = !m.finished;
  f.F_w = f.F_cor = f.F_dr = f.v_w = f.v_cor = f.v_dr = f.F_wrong = f.v_wrong = kNaN;
  if (!t0) {
    m.no_contact = true;
    return m;  // never touched the bone: nothing to evaluate, L = 0
  }
  double t1 = marks.sim_stop_s ? *marks.sim_stop_s
              : marks.closed_s ? *marks.closed_s
              : !ok.empty()    ? ok.back().t_s
                               : *t0;
  t1 = std::min(t1, config.time_limit_s);
  t1 = std::max(t1, *t0);

  Acc whole, cor, dr, wrong;
  double dr_lost = 0.0;  // lost time inside the drilling period
  for (std::size_t i = 0; i < ok.size(); ++i) {
    const Sample& s = ok[i];
    if (s.t_s < *t0 || s.t_s >= t1) continue;
    const double next = i + 1 < ok.size() ? ok[i + 1].t_s : t1;
    const double dt =
        std::max(0.0, std::min({next - s.t_s, config.max_sample_period_s, t1 - s.t_s}));
    ++f.samples;
    whole.Add(s.thrust_N, s.feed_velocity_mps, dt);
    const bool correct = s.thrust_N >= config.f_min_N && s.thrust_N <= config.f_max_N;
    (correct ? cor : wrong).Add(s.thrust_N, s.feed_velocity_mps, dt);
    if (drilling(s.scene_state)) dr.Add(s.thrust_N, s.feed_velocity_mps, dt);
    if (i + 1 < ok.size() && ok[i + 1].lost_before) {
      // Samples were lost up to the next one: that time passed (the node stamps both sides).
      const double lost = std::max(0.0, std::min(next, t1) - s.t_s - dt);
      f.T_lost += lost;
      if (drilling(s.scene_state) && drilling(ok[i + 1].scene_state)) dr_lost += lost;
    }
  }
  f.F_w = whole.MeanF();
  f.v_w = whole.MeanV();
  f.F_cor = cor.MeanF();
  f.v_cor = cor.MeanV();
  f.F_dr = dr.MeanF();
  f.v_dr = dr.MeanV();
  f.F_wrong = wrong.MeanF();
  f.v_wrong = wrong.MeanV();
  f.T_w = t1 - *t0;
  f.T_cor = cor.t;
  f.T_dr = dr.t + dr_lost;
  f.T_wrong = wrong.t;

  // eq. 5.3: share of the available time [t0, limit] with correct force.
  // Lost time is neither correct nor wrong: L is the share of the observed available time.
  const double available = config.time_limit_s - *t0 - f.T_lost;
  double L = 0.0;
  if (!m.overshoot && available > 0) {
    double correct_time = f.T_cor;
    if (m.finished && *marks.sim_stop_s < config.time_limit_s) {
      correct_time += config.time_limit_s - t1;  // finished early: the rest counts as correct
    }
    L = std::clamp(100.0 * correct_time / available, 0.0, 100.0);
  }
  m.skill_level_percent = L;
  m.skillful = L >= config.skillful_percent;
  return m;
}

FeatureVector ToVector(const Features& f, WholeMeaning meaning) {
  if (meaning == WholeMeaning::kWrong) {
    return {f.F_wrong, f.F_dr, f.v_wrong, f.v_dr, f.T_wrong, f.T_cor, f.T_dr};
  }
  return {f.F_w, f.F_dr, f.v_w, f.v_dr, f.T_w, f.T_cor, f.T_dr};
}

std::vector<std::pair<std::string, double>> Table51(const Features& f) {
  return {{"F_w", f.F_w},
          {"F_cor", f.F_cor},
          {"F_dr", f.F_dr},
          {"v_w", f.v_w},
          {"v_cor", f.v_cor},
          {"v_dr", f.v_dr},
          {"T_w", f.T_w},
          {"T_cor", f.T_cor},
          {"T_dr", f.T_dr},
          {"T_simstart", f.T_simstart},
          {"T_drillstart", f.T_drillstart},
          {"T_simstop", f.T_simstop}};
}

}  // namespace hvt::evaluation
