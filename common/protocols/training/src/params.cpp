// Strategy parameters by name, with ranges (SetParameter, ValidateParameter, ParameterNames),
// and the cue phrases.
#include <cmath>
#include <iterator>
#include <string>

#include "hvt/core/error.hpp"
#include "hvt/training/strategy.hpp"

namespace hvt::training {
namespace {

struct ParamSpec {
  const char* name;
  double lo, hi;
  const char* unit;
  double StrategyParams::*d;  // exactly one of d, b is set
  bool StrategyParams::*b;
};

// One line per parameter: name, accepted range, unit.
constexpr ParamSpec kParams[] = {
    {"visual", 0, 1, "bool", nullptr, &StrategyParams::visual},
    {"acoustic", 0, 1, "bool", nullptr, &StrategyParams::acoustic},
    {"haptic", 0, 1, "bool", nullptr, &StrategyParams::haptic},
    {"v_prime_mps", 0.0, 0.5, "m/s", &StrategyParams::v_prime_mps, nullptr},
    {"f0_N", 0.0, 150.0, "N", &StrategyParams::f0_N, nullptr},
    {"beta_N_per_m", -5000.0, 5000.0, "N/m", &StrategyParams::beta_N_per_m, nullptr},
    {"gamma_per_s", -10.0, 10.0, "1/s", &StrategyParams::gamma_per_s, nullptr},
    {"gamma_f_N_per_m", -5000.0, 5000.0, "N/m", &StrategyParams::gamma_f_N_per_m, nullptr},
    {"trainer_feels_student", 0, 1, "bool", nullptr, &StrategyParams::trainer_feels_student},
    {"hvo_cues", 0, 1, "bool", nullptr, &StrategyParams::hvo_cues},
    {"cue_repeat_ms", 0.0, 60000.0, "ms", &StrategyParams::cue_repeat_ms, nullptr},
    {"fd_force_gain", 0.0, 1.0, "-", &StrategyParams::fd_force_gain, nullptr},
    {"cue_threshold_N", 0.1, 100.0, "N", &StrategyParams::cue_threshold_N, nullptr},
    {"cue_min_interval_ms", 0.0, 10000.0, "ms", &StrategyParams::cue_min_interval_ms, nullptr},
    {"cue_spec_sign", 0, 1, "bool", nullptr, &StrategyParams::cue_spec_sign},
    {"f_tol_N", 0.1, 100.0, "N", &StrategyParams::f_tol_N, nullptr},
    {"pause_dwell_ms", 0.0, 5000.0, "ms", &StrategyParams::pause_dwell_ms, nullptr},
    {"play_hysteresis_N", 0.0, 50.0, "N", &StrategyParams::play_hysteresis_N, nullptr},
    {"f_engage_N", 0.0, 100.0, "N", &StrategyParams::f_engage_N, nullptr},
    {"max_pause_s", 0.0, 600.0, "s", &StrategyParams::max_pause_s, nullptr},
    {"resume_s", 0.0, 60.0, "s", &StrategyParams::resume_s, nullptr},
    {"gamma1", 0.0, 10.0, "-", &StrategyParams::gamma1, nullptr},
    {"gamma2_mps_per_N", 0.0, 0.05, "m/(s*N)", &StrategyParams::gamma2_mps_per_N, nullptr},
    {"kp_ref", 0.01, 100.0, "-", &StrategyParams::kp_ref, nullptr},
    {"much_factor", 1.0, 10.0, "-", &StrategyParams::much_factor, nullptr},
    {"recovery_ref_s", 0.05, 60.0, "s", &StrategyParams::recovery_ref_s, nullptr},
    {"adapt_max", 1.0, 20.0, "-", &StrategyParams::adapt_max, nullptr},
    {"blend_ms", 0.0, 5000.0, "ms", &StrategyParams::blend_ms, nullptr},
};

const ParamSpec* Find(std::string_view name) noexcept {
  for (const ParamSpec& s : kParams) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

bool InRange(const ParamSpec& s, double v) noexcept {
  if (!std::isfinite(v)) return false;
  if (s.b) return v == 0.0 || v == 1.0;
  return v >= s.lo && v <= s.hi;
}

std::string Describe(const ParamSpec& s) {
  if (s.b) return std::string(s.name) + " {0, 1} (bool)";
  return std::string(s.name) + " [" + core::FormatNumber(s.lo) + ", " + core::FormatNumber(s.hi) +
         "] " + s.unit;
}

}  // namespace

bool SetParameter(StrategyParams& p, std::string_view name, double value) noexcept {
  const ParamSpec* s = Find(name);
  if (!s || !InRange(*s, value)) return false;
  if (s->b) {
    p.*(s->b) = value != 0.0;
  } else {
    p.*(s->d) = value;
  }
  return true;
}

const std::vector<std::string>& ParameterNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const ParamSpec& s : kParams) v.push_back(Describe(s));
    return v;
  }();
  return names;
}

void ValidateParameter(const std::string& name, double value) {
  const ParamSpec* s = Find(name);
  if (!s) {
    std::string list;
    for (const ParamSpec& q : kParams) list += (list.empty() ? "" : ", ") + std::string(q.name);
    throw core::InputError("training parameter '" + name + "' is unknown (accepted: " + list + ")");
  }
  if (!InRange(*s, value)) {
    throw core::InputError("training parameter " + name + " = " + core::FormatNumber(value) +
                           " is out of range: " + Describe(*s));
  }
}

double ParameterDefault(const std::string& name) {
  const ParamSpec* s = Find(name);
  if (!s) ValidateParameter(name, 0.0);  // throws, listing the accepted names
  static const StrategyParams defaults;
  if (s->b) return defaults.*(s->b) ? 1.0 : 0.0;
  return defaults.*(s->d);
}

namespace {
// One row per verbal cue: wire code (Cue.code), the console's word, the phrase.
constexpr CueInfo kCues[] = {
    {kCueApplyLarger, "larger", "apply larger force"},
    {kCueApplyLess, "less", "apply less force"},
    {kCueApplyMuchLarger, "much_larger", "apply much larger force"},
    {kCueApplyMuchLess, "much_less", "apply much less force"},
    {kCueCorrect, "correct", "correct, keep it"},
};
}  // namespace

const std::vector<CueInfo>& Cues() {
  static const std::vector<CueInfo> rows(std::begin(kCues), std::end(kCues));
  return rows;
}

const char* CueText(uint32_t code) noexcept {
  for (const CueInfo& c : kCues) {
    if (c.code == code) return c.text;
  }
  return "";
}

}  // namespace hvt::training
