#pragma once
/// Identification methods by name (plug-ins: "kmeans", "wkm", "ssimp") and the choice of the
/// number of states by error and intensity analysis when it is "auto".

#include <cstdint>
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

/// A value of a method option as the command line gave it (or its default).
struct OptionValue {
  bool given = false;   ///< false: the option's default
  int integer = 0;      ///< kPositiveInt, kNonNegativeInt
  uint64_t seed = 0;    ///< kSeed
  double number = 0.0;  ///< kNumber
  bool flag = false;    ///< kFlag
  std::string text;     ///< kChoice
};

/// A command-line option of a method (skillid identify). A flag in several rows is one option:
/// its help and default from the first row, its value applied by every row that has it.
struct MethodOption {
  enum class Kind { kPositiveInt, kNonNegativeInt, kSeed, kNumber, kChoice, kFlag };
  std::string flag;  ///< "--neighbors"
  std::string help;  ///< one line, with the unit
  Kind kind = Kind::kNumber;
  OptionValue default_value;         ///< applied when not given (`given` false)
  bool show_default = true;          ///< false: the help says what the default is
  std::vector<std::string> choices;  ///< kChoice: the accepted values
  /// Puts the value into the method's part of the configuration.
  std::function<void(const OptionValue&, IdentifyConfig*)> apply;
};

/// A registered method: one row of the registry.
struct MethodInfo {
  std::string name;         ///< --method NAME
  std::string description;  ///< one line for --help
  std::vector<MethodOption> options;
  MethodFn fn;
};

/// The registered methods, sorted by name.
[[nodiscard]] std::vector<MethodInfo> Methods();
/// Registered method names, sorted.
[[nodiscard]] std::vector<std::string> MethodNames();
/// Registers (or replaces) a method. Not thread safe; call at start-up.
void RegisterMethod(MethodInfo info);
/// Registers (or replaces) a method without options or description.
void RegisterMethod(const std::string& name, MethodFn fn);

/// Runs the configured method. Throws core::InputError for an unknown method (naming the
/// accepted ones), fewer samples than regressors × states, and whatever the method reports.
/// With states = 0 the model's details get "state_selection": [{s, mean_abs_error, forms_runs}].
[[nodiscard]] Model Identify(const Regression& reg, const IdentifyConfig& config,
                             const ProgressFn& progress = {});

}  // namespace hvt::identification
