#pragma once
/// Identification methods by name (plug-ins: "kmeans", "wkm", "ssimp") and the choice of the
/// number of states by error and intensity analysis when it is "auto".

#include <functional>
#include <string>
#include <vector>

#include "hvt/identification/analysis.hpp"
#include "hvt/identification/kmeans.hpp"
#include "hvt/identification/model.hpp"
#include "hvt/identification/regression.hpp"
#include "hvt/identification/ssimp.hpp"
#include "hvt/identification/wkm.hpp"

namespace hvt::identification {

struct IdentifyConfig {
  std::string method = "wkm";  ///< a name from MethodNames()
  int states = 3;              ///< s; 0 = auto (SelectNumberOfStates over 1..max_states)
  RegressionConfig regression;
  KMeansConfig kmeans;
  WkmConfig wkm;
  SsImpConfig ssimp;
  StateSelectionConfig selection;
};

/// A method: identify with s states.
using MethodFn =
    std::function<Model(const Regression&, const IdentifyConfig&, int s, const ProgressFn&)>;

/// Registered method names, sorted.
std::vector<std::string> MethodNames();
/// Registers (or replaces) a method under `name`. Not thread safe; call at start-up.
void RegisterMethod(const std::string& name, MethodFn fn);

/// Runs the configured method. Throws core::InputError for an unknown method (naming the
/// accepted ones), fewer samples than regressors × states, and whatever the method reports.
/// With states = 0 the model's details get "state_selection": [{s, mean_abs_error, forms_runs}].
Model Identify(const Regression& reg, const IdentifyConfig& config,
               const ProgressFn& progress = {});

}  // namespace hvt::identification
