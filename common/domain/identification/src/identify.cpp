#include "hvt/identification/identify.hpp"

#include <algorithm>
#include <map>

#include "hvt/identification/wkm.hpp"

namespace hvt::identification {
namespace {

// WKM with c from the data when config.wkm.neighbors ≤ 0: c = max(10, n/14) (the thesis' own
// proportions: c = 1000 for 14 000 samples; 10 for its 50-sample example), doubled while the
// local datasets are singular (a quantised encoder velocity is exactly 0 in whole
// neighbourhoods of a lever at rest), up to n/2; then the singular-data error, naming the flag.
Model IdentifyWkmChoosingC(const Regression& r, const IdentifyConfig& config, int s,
                           const ProgressFn& p) {
  if (config.wkm.neighbors > 0) return IdentifyWkm(r, config.regression, s, config.wkm, p);
  const int n = static_cast<int>(r.rows());
  WkmConfig w = config.wkm;
  w.neighbors = std::min(n, std::max(10, (n + 13) / 14));
  for (;;) {
    try {
      Model m = IdentifyWkm(r, config.regression, s, w, p);
      m.details["neighbors"] = w.neighbors;
      m.details["neighbors_rule"] = "auto: max(10, n/14), doubled while singular";
      return m;
    } catch (const SingularDataError& e) {
      if (2 * w.neighbors > n / 2) {
        throw SingularDataError(std::string(e.what()) + " (--neighbors auto tried up to c = " +
                                std::to_string(w.neighbors) +
                                "; give --neighbors or --neighborhood time)");
      }
      if (p) p("local datasets singular at c = " + std::to_string(w.neighbors), 0, 1);
      w.neighbors *= 2;
    }
  }
}

using Kind = MethodOption::Kind;

OptionValue Integer(int v) {
  OptionValue o;
  o.integer = v;
  return o;
}
OptionValue Seed(uint64_t v) {
  OptionValue o;
  o.seed = v;
  return o;
}
OptionValue Number(double v) {
  OptionValue o;
  o.number = v;
  return o;
}
OptionValue Text(const std::string& v) {
  OptionValue o;
  o.text = v;
  return o;
}

// The options every method has, each into the method's own part of the configuration
// (`part` selects it: c.kmeans, c.wkm or c.ssimp).
template <class Part>
std::vector<MethodOption> CommonOptions(Part IdentifyConfig::*part) {
  return {
      {"--seed",
       "random seed (results are deterministic)",
       Kind::kSeed,
       Seed(1),
       true,
       {},
       [part](const OptionValue& v, IdentifyConfig* c) { (c->*part).seed = v.seed; }},
      {"--window",
       "intensity analysis window h in samples (0: auto n/140, 1: off)",
       Kind::kNonNegativeInt,
       Integer(0),
       true,
       {},
       [part](const OptionValue& v, IdentifyConfig* c) {
         (c->*part).intensity_window = v.integer;
       }},
      {"--restarts",
       "random restarts (default: the method's own, in its --method line)",
       Kind::kPositiveInt,
       Integer(0),
       false,
       {},
       [part](const OptionValue& v, IdentifyConfig* c) {
         if (v.given) (c->*part).restarts = v.integer;
       }},
  };
}

template <class Part>
MethodOption MinSegmentOption(Part IdentifyConfig::*part) {
  return {"--min-segment",
          "boundary refinement dissolves a state's visit shorter than this [samples] into its "
          "neighbour (0 = from the data: the samples in 2.5 ms, at least 2)",
          Kind::kNonNegativeInt,
          Integer(0),
          true,
          {},
          [part](const OptionValue& v, IdentifyConfig* c) { (c->*part).min_segment = v.integer; }};
}

MethodInfo KMeansRow() {
  MethodInfo m{"kmeans",
               "K-means on the rows [regressors, force], LS per cluster: the baseline (thesis "
               "Sec. 3.2.1; " +
                   std::to_string(KMeansConfig{}.restarts) + " restarts)",
               CommonOptions(&IdentifyConfig::kmeans),
               [](const Regression& r, const IdentifyConfig& c, int s, const ProgressFn& p) {
                 return IdentifyKMeans(r, c.regression, s, c.kmeans, p);
               }};
  m.options.push_back(MinSegmentOption(&IdentifyConfig::kmeans));
  return m;
}

MethodInfo WkmRow() {
  MethodInfo m{"wkm",
               "weighted K-means in parameter space (thesis Sec. 3.2.2, 3.3.3; " +
                   std::to_string(WkmConfig{}.restarts) + " restarts)",
               CommonOptions(&IdentifyConfig::wkm),
               [](const Regression& r, const IdentifyConfig& c, int s, const ProgressFn& p) {
                 return IdentifyWkmChoosingC(r, c, s, p);
               }};
  m.options.push_back(MinSegmentOption(&IdentifyConfig::wkm));
  m.options.push_back(
      {"--neighbors",
       "local dataset size c (default: from the data, max(10, n/14), doubled while the "
       "local datasets are singular)",
       Kind::kPositiveInt,
       Integer(0),
       false,
       {},
       [](const OptionValue& v, IdentifyConfig* c) {
         c->wkm.neighbors = v.given ? v.integer : 0;  // 0: chosen from the data
       }});
  m.options.push_back({"--neighborhood",
                       "local datasets: knn (nearest in regressor space) or time (window)",
                       Kind::kChoice,
                       Text("knn"),
                       true,
                       {"knn", "time"},
                       [](const OptionValue& v, IdentifyConfig* c) {
                         c->wkm.neighborhood = v.text == "time" ? Neighborhood::kTimeWindow
                                                                : Neighborhood::kRegressorSpace;
                       }});
  m.options.push_back(
      {"--no-refine",
       "plain thesis Step 3 (no boundary refinement)",
       Kind::kFlag,
       OptionValue{},
       false,
       {},
       [](const OptionValue& v, IdentifyConfig* c) { c->wkm.refine_boundaries = !v.flag; }});
  return m;
}

MethodInfo SsImpRow() {
  MethodInfo m{"ssimp",
               "stochastically switching impedances, an HMM (thesis Sec. 3.3.4; " +
                   std::to_string(SsImpConfig{}.restarts) + " restarts)",
               CommonOptions(&IdentifyConfig::ssimp),
               [](const Regression& r, const IdentifyConfig& c, int s, const ProgressFn& p) {
                 return IdentifySsImp(r, c.regression, s, c.ssimp, p);
               }};
  m.options.push_back({"--topology",
                       "HMM topology",
                       Kind::kChoice,
                       Text("left-right"),
                       true,
                       {"left-right", "ergodic"},
                       [](const OptionValue& v, IdentifyConfig* c) {
                         c->ssimp.topology =
                             v.text == "ergodic" ? Topology::kErgodic : Topology::kLeftRight;
                       }});
  m.options.push_back({"--switching",
                       "switching: viterbi, or min-error (3.53-3.55, stops at --epsilon)",
                       Kind::kChoice,
                       Text("viterbi"),
                       true,
                       {"viterbi", "min-error"},
                       [](const OptionValue& v, IdentifyConfig* c) {
                         c->ssimp.switching =
                             v.text == "min-error" ? Switching::kMinimumError : Switching::kViterbi;
                         c->ssimp.stop_on_model_error = v.text == "min-error";
                       }});
  m.options.push_back(
      {"--iterations",
       "Baum-Welch iterations (max)",
       Kind::kPositiveInt,
       Integer(100),
       true,
       {},
       [](const OptionValue& v, IdentifyConfig* c) { c->ssimp.max_iterations = v.integer; }});
  m.options.push_back(
      {"--epsilon",
       "min-error threshold [N]",
       Kind::kNumber,
       Number(3.0),
       true,
       {},
       [](const OptionValue& v, IdentifyConfig* c) { c->ssimp.epsilon = v.number; }});
  return m;
}

// The registry: one row per method (name, description, options, the method).
std::map<std::string, MethodInfo>& Registry() {
  static std::map<std::string, MethodInfo> methods = [] {
    std::map<std::string, MethodInfo> m;
    for (MethodInfo row : {KMeansRow(), WkmRow(), SsImpRow()}) m[row.name] = std::move(row);
    return m;
  }();
  return methods;
}

std::string Accepted() {
  std::string s;
  for (const auto& n : MethodNames()) s += (s.empty() ? "" : "|") + n;
  return s;
}

}  // namespace

std::vector<MethodInfo> Methods() {
  std::vector<MethodInfo> rows;
  for (const auto& kv : Registry()) rows.push_back(kv.second);
  return rows;
}

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const auto& kv : Registry()) names.push_back(kv.first);
  return names;
}

void RegisterMethod(MethodInfo info) {
  std::string name = info.name;
  Registry()[name] = std::move(info);
}

void RegisterMethod(const std::string& name, MethodFn fn) {
  RegisterMethod(MethodInfo{name, "", {}, std::move(fn)});
}

Model Identify(const Regression& reg, const IdentifyConfig& config, const ProgressFn& progress) {
  const auto it = Registry().find(config.method);
  if (it == Registry().end()) {
    throw core::InputError("--method: unknown method '" + config.method +
                           "' (accepted: " + Accepted() + ")");
  }
  const int n = static_cast<int>(reg.rows());
  const int p = static_cast<int>(reg.cols());
  if (config.states < 0) {
    throw core::InputError("--states must be a positive number or 'auto', got " +
                           std::to_string(config.states));
  }
  if (config.states > 0) {
    if (n < p * config.states) {
      throw core::InputError(reg.source + ": " + std::to_string(n) + " samples are fewer than " +
                             std::to_string(p) + " regressors x " + std::to_string(config.states) +
                             " states");
    }
    return it->second.fn(reg, config, config.states, progress);
  }
  // Error analysis (3.22–3.23) and intensity analysis (3.24–3.25) over s = 1..max_states.
  std::vector<StateCandidate> candidates;
  std::vector<Model> models;
  for (int s = 1; s <= config.selection.max_states && n >= p * s; ++s) {
    if (progress) progress("state selection", s - 1, config.selection.max_states);
    Model m;
    try {
      m = it->second.fn(reg, config, s, {});
    } catch (const core::InputError&) {
      if (s == 1) throw;
      break;  // s states cannot be identified from these data: stop the search here
    }
    const std::vector<int> labels = FromSegments(m.segments, n);
    const int h = AutoIntensityWindow(n);
    StateCandidate c;
    c.s = s;
    c.mean_abs_error = m.mean_abs_error;
    c.forms_runs =
        AllClustersFormRuns(IntensityFilter(labels, s, h), s, h, config.selection.min_run_windows);
    candidates.push_back(c);
    models.push_back(std::move(m));
  }
  if (candidates.empty()) {
    throw core::InputError(reg.source + ": " + std::to_string(n) + " samples are fewer than the " +
                           std::to_string(p) + " regressors");
  }
  const int chosen = SelectNumberOfStates(candidates, config.selection);
  Model m = std::move(models[static_cast<std::size_t>(chosen - 1)]);
  Json table = Json::array();
  for (const auto& c : candidates) {
    table.push_back(
        {{"s", c.s}, {"mean_abs_error", c.mean_abs_error}, {"forms_runs", c.forms_runs}});
  }
  m.details["state_selection"] = table;
  m.details["epsilon_err"] = config.selection.epsilon_err;
  return m;
}

}  // namespace hvt::identification
