#include "hvt/identification/identify.hpp"

#include <map>

namespace hvt::identification {
namespace {

std::map<std::string, MethodFn>& Registry() {
  static std::map<std::string, MethodFn> methods = {
      {"kmeans",
       [](const Regression& r, const IdentifyConfig& c, int s, const ProgressFn& p) {
         return IdentifyKMeans(r, c.regression, s, c.kmeans, p);
       }},
      {"wkm", [](const Regression& r, const IdentifyConfig& c, int s,
                 const ProgressFn& p) { return IdentifyWkm(r, c.regression, s, c.wkm, p); }},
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
