#include "hvt/device/simulated_operator.hpp"

#include <cmath>
#include <map>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::device {
namespace {

constexpr double kPi = 3.14159265358979323846;

double ParseNumber(const std::string& spec, const std::string& key, const std::string& value) {
  try {
    std::size_t used = 0;
    const double d = std::stod(value, &used);
    if (used != value.size() || !std::isfinite(d)) throw std::invalid_argument(value);
    return d;
  } catch (const std::exception&) {
    throw core::InputError("--operator '" + spec + "': key '" + key +
                           "' needs a finite number, got '" + value + "'");
  }
}

// A person's hand pushes at most a few hundred newtons (the simulated display saturates at
// 170 N); rates and times beyond these are typing errors, not experiments.
constexpr double kMaxHandForce_N = 500.0;

void CheckPlausible(const std::string& spec, const std::string& key, double v) {
  static const char* const kForceKeys[] = {"amplitude", "tremor",   "bias",          "plan",
                                           "target",    "band_min", "band_max",      "drift",
                                           "trial_sd",  "prior_sd", "max_correction"};
  bool force = key.find("force") != std::string::npos;
  for (const char* k : kForceKeys) force = force || key == k;
  if (force && std::abs(v) > kMaxHandForce_N) {
    throw core::InputError("--operator '" + spec + "': key '" + key +
                           "' = " + core::FormatNumber(v) +
                           " N is beyond what a hand can push; accepted: " + "|" + key +
                           "| <= " + core::FormatNumber(kMaxHandForce_N) + " N");
  }
  // Negative times and rates: the operators' own checks name them.
  const bool frequency = key.find("frequency") != std::string::npos;
  if (frequency && v > 100.0) {
    throw core::InputError("--operator '" + spec + "': key '" + key +
                           "' = " + core::FormatNumber(v) + " Hz is beyond 100 Hz");
  }
  const bool time = key == "ramp" || key == "start" || key == "ts" || key == "tau" ||
                    key == "drift_time" || key == "observe_lag";
  if (time && v > 86400.0) {
    throw core::InputError("--operator '" + spec + "': key '" + key +
                           "' = " + core::FormatNumber(v) + " s is beyond a day (86400 s)");
  }
  if (key == "speed" && std::abs(v) > 10.0) {
    throw core::InputError("--operator '" + spec + "': key 'speed' = " + core::FormatNumber(v) +
                           " m/s is beyond 10 m/s");
  }
}

Eigen::Vector3d ParseAxis(const std::string& spec, const std::string& v) {
  if (v == "x") return Eigen::Vector3d::UnitX();
  if (v == "y") return Eigen::Vector3d::UnitY();
  if (v == "z") return Eigen::Vector3d::UnitZ();
  if (v == "-x") return -Eigen::Vector3d::UnitX();
  if (v == "-y") return -Eigen::Vector3d::UnitY();
  if (v == "-z") return -Eigen::Vector3d::UnitZ();
  throw core::InputError("--operator '" + spec + "': axis '" + v +
                         "' is not one of x, y, z, -x, -y, -z");
}

uint64_t ParseSeed(const std::string& spec, const std::string& key, const std::string& value) {
  try {
    std::size_t used = 0;
    if (value.empty() || value[0] == '-') throw std::invalid_argument(value);
    const unsigned long long u = std::stoull(value, &used);
    if (used != value.size()) throw std::invalid_argument(value);
    return u;
  } catch (const std::exception&) {
    throw core::InputError("--operator '" + spec + "': key '" + key +
                           "' needs a non-negative integer, got '" + value + "'");
  }
}

bool ParseBool(const std::string& spec, const std::string& key, const std::string& value) {
  if (value == "1" || value == "true") return true;
  if (value == "0" || value == "false") return false;
  throw core::InputError("--operator '" + spec + "': key '" + key +
                         "' accepts 0, 1, true, false; got '" + value + "'");
}

/// Keys of one operator: numbers, seeds, flags, axes.
struct KeyTable {
  std::map<std::string, double*> num;
  std::map<std::string, uint64_t*> seed;
  std::map<std::string, bool*> flag;
  std::map<std::string, Eigen::Vector3d*> axis;
  std::map<std::string, std::string*> word;
  std::string Accepted() const {
    std::map<std::string, int> all;
    for (const auto& [k, _] : word) all[k];
    for (const auto& [k, _] : num) all[k];
    for (const auto& [k, _] : seed) all[k];
    for (const auto& [k, _] : flag) all[k];
    for (const auto& [k, _] : axis) all[k];
    std::string out;
    for (const auto& [k, _] : all) out += (out.empty() ? "" : ", ") + k;
    return out;
  }
};

void AddArmKeys(KeyTable& t, ArmConfig& a) {
  t.axis["axis"] = &a.axis;
  t.num.insert({{"speed", &a.speed_mps},
                {"reach", &a.reach_m},
                {"stiffness", &a.stiffness_N_per_m},
                {"damping", &a.damping_Ns_per_m},
                {"max_force", &a.max_force_N},
                {"contact_force", &a.contact_force_N},
                {"ramp", &a.ramp_s}});
}

}  // namespace

OperatorConfig ParseOperator(const std::string& spec) {
  OperatorConfig c;
  const std::size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  KeyTable keys;
  bool plan_given = false;
  double plan_N = 0.0;
  uint64_t pop_seed = 1, pop_index = 0;
  std::string learner;
  if (name == "idle" || name == "sine" || name == "force" || name == "track") {
    keys.axis["axis"] = &c.axis;
    keys.num = {{"tremor", &c.tremor_N}, {"tremor_frequency", &c.tremor_frequency_hz}};
  }
  if (name == "idle") {
    c.kind = OperatorKind::kIdle;
  } else if (name == "sine") {
    c.kind = OperatorKind::kSine;
    keys.num.insert({{"amplitude", &c.amplitude_N}, {"frequency", &c.frequency_hz}});
  } else if (name == "force") {
    c.kind = OperatorKind::kForce;
    keys.num.insert({{"force", &c.force_N}, {"ramp", &c.ramp_s}, {"start", &c.start_s}});
  } else if (name == "track") {
    c.kind = OperatorKind::kTrack;
    keys.num.insert({{"to", &c.to_m},
                     {"speed", &c.speed_mps},
                     {"stiffness", &c.stiffness_N_per_m},
                     {"damping", &c.damping_Ns_per_m},
                     {"start", &c.start_s},
                     {"max_force", &c.max_force_N}});
  } else if (name == "student") {
    c.kind = OperatorKind::kStudent;
    StudentConfig& st = c.student;
    AddArmKeys(keys, st.arm);
    keys.num.insert({{"kp", &st.kp_per_s},
                     {"ts", &st.ts_s},
                     {"tau", &st.tau_s},
                     {"tremor", &st.tremor_N},
                     {"tremor_frequency", &st.tremor_frequency_hz},
                     {"bias", &st.bias_N},
                     {"plan", &plan_N},
                     {"target", &st.target_N},
                     {"band_min", &st.band_min_N},
                     {"band_max", &st.band_max_N},
                     {"max_correction", &st.max_correction_N},
                     {"prior_sd", &st.prior_sd_N},
                     {"af", &st.learning.a_fast},
                     {"bf", &st.learning.b_fast},
                     {"as", &st.learning.a_slow},
                     {"bs", &st.learning.b_slow},
                     {"emken_f", &st.emken.f},
                     {"emken_g", &st.emken.g}});
    keys.seed["seed"] = &st.seed;
    keys.word["learner"] = &learner;
  } else if (name == "trainer") {
    c.kind = OperatorKind::kTrainer;
    TrainerConfig& tr = c.trainer;
    AddArmKeys(keys, tr.arm);
    keys.num.insert({{"force", &tr.force_N},
                     {"tremor", &tr.tremor_N},
                     {"tremor_frequency", &tr.tremor_frequency_hz},
                     {"drift", &tr.drift_N},
                     {"drift_time", &tr.drift_time_s},
                     {"trial_sd", &tr.trial_sd_N},
                     {"observe_gain", &tr.observe_gain_m_per_N},
                     {"observe_max", &tr.observe_max_m},
                     {"observe_lag", &tr.observe_lag_s},
                     {"hold_force", &tr.hold_force_N}});
    keys.axis["observe"] = &tr.observe_axis;
    keys.flag["hold"] = &tr.hold;
    keys.seed["seed"] = &tr.seed;
  } else if (name == "population") {
    c.kind = OperatorKind::kStudent;
    keys.seed["seed"] = &pop_seed;
    keys.seed["index"] = &pop_index;
    keys.word["learner"] = &learner;
  } else {
    throw core::InputError("--operator: unknown operator '" + name +
                           "' (accepted: idle, sine, force, track, student, trainer, population)");
  }
  if (colon != std::string::npos) {
    std::stringstream ss(spec.substr(colon + 1));
    std::string item;
    while (std::getline(ss, item, ',')) {
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos) {
        throw core::InputError("--operator '" + spec + "': '" + item + "' is not key=value");
      }
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      if (auto iw = keys.word.find(key); iw != keys.word.end()) {
        *iw->second = value;
      } else if (auto it = keys.axis.find(key); it != keys.axis.end()) {
        *it->second = ParseAxis(spec, value);
      } else if (auto is = keys.seed.find(key); is != keys.seed.end()) {
        *is->second = ParseSeed(spec, key, value);
      } else if (auto ib = keys.flag.find(key); ib != keys.flag.end()) {
        *ib->second = ParseBool(spec, key, value);
      } else if (auto in = keys.num.find(key); in != keys.num.end()) {
        *in->second = ParseNumber(spec, key, value);
        if (in->second == &plan_N) plan_given = true;
        CheckPlausible(spec, key, *in->second);
      } else {
        throw core::InputError("--operator '" + spec + "': unknown key '" + key + "' for " + name +
                               " (accepted: " + keys.Accepted() + ")");
      }
    }
  }
  LearnerKind learner_kind = LearnerKind::kTwoRate;
  if (!learner.empty()) {
    try {
      learner_kind = ParseLearner(learner);
    } catch (const core::InputError& e) {
      throw core::InputError("--operator '" + spec + "': key 'learner': " + e.what());
    }
    c.student.learner = learner_kind;
  }
  if (name == "population") {
    if (pop_index > 0xFFFFFFFFull) {
      throw core::InputError("--operator '" + spec + "': key 'index' must be < 2^32");
    }
    c.student = DrawStudent(pop_seed, static_cast<uint32_t>(pop_index));
    c.student.learner = learner_kind;
    c.axis = c.student.arm.axis;
    return c;
  }
  if (c.kind == OperatorKind::kStudent || c.kind == OperatorKind::kTrainer) {
    if (c.kind == OperatorKind::kStudent) {
      c.student.plan_N = plan_given ? plan_N : c.student.target_N + c.student.bias_N;
      c.axis = c.student.arm.axis;
    } else {
      c.axis = c.trainer.arm.axis;
    }
    try {
      SimulatedOperator check(c);  // the constructors validate every value
    } catch (const core::InputError& e) {
      throw core::InputError("--operator '" + spec + "': " + e.what());
    }
    return c;
  }
  if (c.frequency_hz < 0 || c.ramp_s < 0 || c.speed_mps < 0 || c.stiffness_N_per_m < 0 ||
      c.damping_Ns_per_m < 0 || c.max_force_N <= 0 || c.tremor_N < 0) {
    throw core::InputError("--operator '" + spec +
                           "': frequency, ramp, speed, stiffness, damping and tremor must be ≥ 0 "
                           "and max_force > 0");
  }
  return c;
}

SimulatedOperator::SimulatedOperator(const OperatorConfig& c)
    : c_(c),
      student_(c.kind == OperatorKind::kStudent ? c.student : StudentConfig{}),
      trainer_(c.kind == OperatorKind::kTrainer ? c.trainer : TrainerConfig{}) {}

const SimulatedStudent* SimulatedOperator::student() const noexcept {
  return c_.kind == OperatorKind::kStudent ? &student_ : nullptr;
}

const SimulatedTrainer* SimulatedOperator::trainer() const noexcept {
  return c_.kind == OperatorKind::kTrainer ? &trainer_ : nullptr;
}

Eigen::Vector3d SimulatedOperator::Step(const Sensation& s) noexcept {
  switch (c_.kind) {
    case OperatorKind::kStudent:
      f_last_ = student_.Step(s);
      return f_last_;
    case OperatorKind::kTrainer:
      f_last_ = trainer_.Step(s);
      return f_last_;
    default:
      return Force(s.t_s, s.p_W, s.v_W, s.p0_W);
  }
}

Eigen::Vector3d SimulatedOperator::Force(double t, const Eigen::Vector3d& p,
                                         const Eigen::Vector3d& v,
                                         const Eigen::Vector3d& p0) const noexcept {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  switch (c_.kind) {
    case OperatorKind::kIdle:
      break;
    case OperatorKind::kSine:
      f = c_.axis * (c_.amplitude_N * std::sin(2.0 * kPi * c_.frequency_hz * t));
      break;
    case OperatorKind::kForce: {
      const double tau = t - c_.start_s;
      if (tau > 0) {
        const double ramp = c_.ramp_s > 0 ? std::min(1.0, tau / c_.ramp_s) : 1.0;
        f = c_.axis * (c_.force_N * ramp);
      }
      break;
    }
    case OperatorKind::kStudent:
    case OperatorKind::kTrainer:
      return f_last_;  // stateful: the force of the last Step()
    case OperatorKind::kTrack: {
      // The hand's target moves along the axis from the start position at constant speed;
      // the arm behaves as a spring-damper around it (off-axis: holds the start line).
      const double s0 = c_.axis.dot(p0);
      const double tau = std::max(0.0, t - c_.start_s);
      const double dir = c_.to_m >= s0 ? 1.0 : -1.0;
      double s_target = s0 + dir * c_.speed_mps * tau;
      const bool arrived = dir > 0 ? s_target >= c_.to_m : s_target <= c_.to_m;
      if (arrived) s_target = c_.to_m;
      const double v_target = (t > c_.start_s && !arrived) ? dir * c_.speed_mps : 0.0;
      const Eigen::Vector3d x_target = p0 + c_.axis * (s_target - s0);
      const Eigen::Vector3d v_target_W = c_.axis * v_target;
      f = c_.stiffness_N_per_m * (x_target - p) + c_.damping_Ns_per_m * (v_target_W - v);
      const double n = f.norm();
      if (n > c_.max_force_N) f *= c_.max_force_N / n;
      break;
    }
  }
  if (c_.tremor_N > 0) {
    f += c_.axis * (c_.tremor_N * std::sin(2.0 * kPi * c_.tremor_frequency_hz * t));
  }
  return f;
}

}  // namespace hvt::device
