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
    throw core::InputError("--operator '" + spec + "': key '" + key + "' needs a finite number, got '" +
                           value + "'");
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

}  // namespace

OperatorConfig ParseOperator(const std::string& spec) {
  OperatorConfig c;
  const std::size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  std::map<std::string, double*> keys = {
      {"tremor", &c.tremor_N}, {"tremor_frequency", &c.tremor_frequency_hz}};
  if (name == "idle") {
    c.kind = OperatorKind::kIdle;
  } else if (name == "sine") {
    c.kind = OperatorKind::kSine;
    keys.insert({{"amplitude", &c.amplitude_N}, {"frequency", &c.frequency_hz}});
  } else if (name == "force") {
    c.kind = OperatorKind::kForce;
    keys.insert({{"force", &c.force_N}, {"ramp", &c.ramp_s}, {"start", &c.start_s}});
  } else if (name == "track") {
    c.kind = OperatorKind::kTrack;
    keys.insert({{"to", &c.to_m}, {"speed", &c.speed_mps}, {"stiffness", &c.stiffness_N_per_m},
                 {"damping", &c.damping_Ns_per_m}, {"start", &c.start_s},
                 {"max_force", &c.max_force_N}});
  } else {
    throw core::InputError("--operator: unknown operator '" + name +
                           "' (accepted: idle, sine, force, track)");
  }
  if (colon == std::string::npos) return c;
  std::stringstream ss(spec.substr(colon + 1));
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) {
      throw core::InputError("--operator '" + spec + "': '" + item + "' is not key=value");
    }
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "axis") {
      c.axis = ParseAxis(spec, value);
      continue;
    }
    auto it = keys.find(key);
    if (it == keys.end()) {
      std::string accepted = "axis";
      for (const auto& [k, _] : keys) accepted += ", " + k;
      throw core::InputError("--operator '" + spec + "': unknown key '" + key + "' for " + name +
                             " (accepted: " + accepted + ")");
    }
    *it->second = ParseNumber(spec, key, value);
  }
  if (c.frequency_hz < 0 || c.ramp_s < 0 || c.speed_mps < 0 || c.stiffness_N_per_m < 0 ||
      c.damping_Ns_per_m < 0 || c.max_force_N <= 0 || c.tremor_N < 0) {
    throw core::InputError("--operator '" + spec +
                           "': frequency, ramp, speed, stiffness, damping and tremor must be ≥ 0 "
                           "and max_force > 0");
  }
  return c;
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
