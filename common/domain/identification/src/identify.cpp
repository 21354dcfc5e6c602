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

std::map<std::string, MethodFn>& Registry() {
  static std::map<std::string, MethodFn> methods = {
      {"kmeans",
       [](const Regression& r, const IdentifyConfig& c, int s, const ProgressFn& p) {
         return IdentifyKMeans(r, c.regression, s, c.kmeans, p);
       }},
      {"wkm", [](const Regression& r, const IdentifyConfig& c, int s,
                 const ProgressFn& p) { return IdentifyWkmChoosingC(r, c, s, p); }},
      {"ssimp", [](const Regression& r, const IdentifyConfig& c, int s,
                   const ProgressFn& p) { return IdentifySsImp(r, c.regression, s, c.ssimp, p); }},
  };
  return methods;
}

std::string Accepted() {
  std::string s;
  for (const auto& n : MethodNames()) s += (s.empty() ? "" : "|") + n;
  return s;
}

}  // namespace

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const auto& kv : Registry()) names.push_back(kv.first);
  return names;
}

void RegisterMethod(const std::string& name, MethodFn fn) { Registry()[name] = std::move(fn); }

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
    return it->second(reg, config, config.states, progress);
  }
  // Error analysis (3.22–3.23) and intensity analysis (3.24–3.25) over s = 1..max_states.
  std::vector<StateCandidate> candidates;
  std::vector<Model> models;
  for (int s = 1; s <= config.selection.max_states && n >= p * s; ++s) {
    if (progress) progress("state selection", s - 1, config.selection.max_states);
    Model m;
    try {
      m = it->second(reg, config, s, {});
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
